// cathlab demo — the main job: the trainer on its built-in simulated rig and default scene,
// headless (every 2nd frame as PNG, summary.json and session.log in out/demo). It is
// `cathlab run --headless --every 2 --out out/demo` with the caller's options after those, so any
// of run's options (a later --out, --frames, --scene ...) applies.
#include <cstring>
#include <string>
#include <vector>

#include "command.hpp"

namespace cathlab::app {

int run_main(int argc, char** argv);

int demo_main(int argc, char** argv) {
  std::vector<std::string> args = {"--headless", "--every", "2", "--out", "out/demo"};
  for (int i = 0; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  return run_main(static_cast<int>(av.size()), av.data());
}

}  // namespace cathlab::app
