// the subcommand table: one line per subcommand, each implemented in its own *_cmd.cpp
// (this file and host/app/CMakeLists.txt merge with git's union driver: keep one item per line)
#include "command.hpp"

namespace cathlab::app {

int demo_main(int argc, char** argv);
int render_demo_main(int argc, char** argv);
int scene_main(int argc, char** argv);
int rod_main(int argc, char** argv);
int rig_main(int argc, char** argv);
int soak_main(int argc, char** argv);

const Command* commands() {
  static const Command table[] = {
      {"demo", "run the main job on the built-in simulated rig (headless)", demo_main},
      {"render-demo", "render a synthetic fluoroscopy session to PNG frames + JSON", render_demo_main},
      {"scene", "load and validate a vessel scene (file or builtin:NAME), print a summary", scene_main},
      {"rod", "solve a static rod problem from JSON (docs/rod.md)", rod_main},
      {"rig", "rig tools: list, simulate, monitor, calibrate, record, replay, soak", rig_main},
      {"soak", "the host path against the simulated rig for a long time, with faults; unplug/replug cycles", soak_main},
      {nullptr, nullptr, nullptr},
  };
  return table;
}

}  // namespace cathlab::app
