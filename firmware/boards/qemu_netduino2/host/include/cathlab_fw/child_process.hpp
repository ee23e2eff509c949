// child_process — a program run beside the caller with its stdout and stderr on one pipe, in its
// own process group (a Ctrl-C on the terminal reaches the caller only, which then stops the
// child). Used to run qemu (qemu_bench.hpp) and, in tests, the cathlab program.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace cathlab::fw {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // argv[0] without '/' is looked up on PATH; false with `error` set
  bool start(const std::vector<std::string>& argv, std::string& error);
  // reads the output until `marker` appears and is followed by `end`; `value` gets the text in
  // between, and what follows `end` is left for the next read. false after timeout_ms or when
  // the output ends; `seen` holds what was read (up to `end`)
  bool read_until(const std::string& marker, char end, int timeout_ms, std::string& value, std::string& seen);
  // what the child wrote since the last read (never blocks)
  std::string take_output();
  // exit status once the child has ended (128 + signal if killed), -1 while it runs
  int exited();
  pid_t pid() const { return pid_; }
  void signal(int sig);
  // waits up to timeout_ms for the child to end; its status, or -1 if it still runs
  int wait_exit(int timeout_ms);
  // SIGTERM and wait; idempotent
  void stop();

 private:
  pid_t pid_{-1};
  int out_{-1};
  int status_{-1};
  std::string pending_;  // read past a marker, returned by take_output
};

}  // namespace cathlab::fw
