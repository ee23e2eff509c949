// command — the subcommand table of the cathlab program.
#pragma once

namespace cathlab::app {

// a subcommand gets argv after its own name; returns the process exit code
using CommandFn = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* summary;
  CommandFn run;
};

// all subcommands, terminated by {nullptr, nullptr, nullptr}
const Command* commands();

}  // namespace cathlab::app
