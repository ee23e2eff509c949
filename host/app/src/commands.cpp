// the subcommand table: one line per subcommand, each implemented in its own *_cmd.cpp
// (this file and host/app/CMakeLists.txt merge with git's union driver: keep one item per line)
#include "command.hpp"

namespace cathlab::app {

int demo_main(int argc, char** argv);
int wire_check_main(int argc, char** argv);
int render_demo_main(int argc, char** argv);
int scene_main(int argc, char** argv);
int rig_main(int argc, char** argv);
int run_main(int argc, char** argv);
int rod_main(int argc, char** argv);
int sim_main(int argc, char** argv);
int bench_nav_main(int argc, char** argv);
int soak_main(int argc, char** argv);
int compare_main(int argc, char** argv);

const Command* commands() {
  static const Command table[] = {
      {"demo", "the main job: the trainer on the built-in simulated rig, headless, frames in out/demo", demo_main},
      {"wire-check", "the wire protocol in a loopback with injected faults (no port)", wire_check_main},
      {"render-demo", "render a synthetic fluoroscopy session to PNG frames + JSON", render_demo_main},
      {"scene", "load and validate a vessel scene (file or builtin:NAME), print a summary", scene_main},
      {"rig", "rig tools: list, simulate, monitor, calibrate, record, replay, emulate", rig_main},
      {"run", "the trainer: rig (or simulated rig) -> navigation -> fluoroscope (window or headless)", run_main},
      {"rod", "solve a static rod problem from JSON (docs/rod.md)", rod_main},
      {"sim", "run a move script on a catheter in a scene, report every step", sim_main},
      {"bench-nav", "navigation stability map and speed/accuracy sweep (CSV + PNG)", bench_nav_main},
      {"soak", "soaks: the app against the simulated rig with faults, unplug/replug cycles, the wire flood (--wire)", soak_main},
      {"compare", "one move script for every catheter on every scene: a table for device designers", compare_main},
      {nullptr, nullptr, nullptr},
  };
  return table;
}

}  // namespace cathlab::app
