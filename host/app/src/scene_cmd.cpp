// cathlab scene — load a scene (file or builtin:NAME), validate it and print a summary:
// vessels with lengths and radii, the access point, C-arm defaults and any warnings.
#include <cstdio>
#include <cstring>
#include <string>

#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/error.hpp"
#include "cathlab/vesselio/scene_json.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

void usage() {
  std::printf(
      "usage: cathlab scene SCENE.json|builtin:NAME [--json]\n"
      "       cathlab scene --list\n"
      "  validates the scene and prints its vessels, access point and display defaults;\n"
      "  --json prints the scene in the file format instead (e.g. to start a new scene from a builtin)\n");
}

}  // namespace

int scene_main(int argc, char** argv) {
  const char* spec = nullptr;
  bool json = false;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      usage();
      return 0;
    } else if (std::strcmp(argv[i], "--list") == 0) {
      for (const auto& n : vessel::builtin_scene_names()) std::printf("builtin:%s\n", n.c_str());
      std::printf("builtin:synthetic_<n>   (n = 1..10000 vessels)\n");
      return 0;
    } else if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "scene: unknown option %s\n", argv[i]);
      return 2;
    } else if (!spec) {
      spec = argv[i];
    } else {
      std::fprintf(stderr, "scene: one scene at a time\n");
      return 2;
    }
  }
  if (!spec) {
    usage();
    return 2;
  }
  try {
    const vessel::SceneDef def = vesselio::load_scene(spec);
    const vessel::Scene sc = vessel::build_scene(def);
    if (json) {
      std::fputs(vesselio::scene_to_json(def).c_str(), stdout);
      return 0;
    }
    std::printf("scene %s: %s\n", sc.name.c_str(), sc.description.c_str());
    std::printf("%d vessels, %d index pieces; bounds [%.1f %.1f %.1f] .. [%.1f %.1f %.1f] mm\n", sc.tree.size(),
                sc.tree.piece_count(), sc.tree.bounds_min().x() * 1e3, sc.tree.bounds_min().y() * 1e3,
                sc.tree.bounds_min().z() * 1e3, sc.tree.bounds_max().x() * 1e3, sc.tree.bounds_max().y() * 1e3,
                sc.tree.bounds_max().z() * 1e3);
    std::printf("  %-3s %-24s %-24s %-9s %10s %9s %9s %6s\n", "#", "vessel", "parent", "flow", "length_mm", "rmin_mm",
                "rmax_mm", "r*k");
    double total = 0;
    for (int i = 0; i < sc.tree.size(); ++i) {
      const vessel::Vessel& v = sc.tree.vessel(i);
      total += v.length_m;
      std::printf("  %-3d %-24s %-24s %-9s %10.1f %9.2f %9.2f %6.2f\n", i, v.name.c_str(),
                  v.parent >= 0 ? sc.tree.vessel(v.parent).name.c_str() : "-",
                  v.flow == vessel::Flow::along_s ? "along_s" : "against_s", v.length_m * 1e3, v.r_min_m * 1e3,
                  v.r_max_m * 1e3, v.max_r_kappa);
    }
    std::printf("total centreline length %.1f mm\n", total * 1e3);
    std::printf("access: in '%s' at s = %.1f mm, position [%.1f %.1f %.1f] mm, direction [%.3f %.3f %.3f]\n",
                sc.tree.vessel(sc.access.vessel).name.c_str(), sc.access.s_m * 1e3, sc.access.p_W.x() * 1e3,
                sc.access.p_W.y() * 1e3, sc.access.p_W.z() * 1e3, sc.access.dir_W.x(), sc.access.dir_W.y(),
                sc.access.dir_W.z());
    if (sc.catheter_length_m) std::printf("suggested catheter length %.0f mm\n", *sc.catheter_length_m * 1e3);
    std::printf("c-arm: LAO %+.0f deg, cranial %+.0f deg, SID %.0f mm, SOD %.0f mm, detector %.0f mm, isocentre [%.1f %.1f %.1f] mm\n",
                sc.c_arm.lao_deg, sc.c_arm.cranial_deg, sc.c_arm.sid_m * 1e3, sc.c_arm.sod_m * 1e3,
                sc.c_arm.detector_m * 1e3, sc.c_arm.isocentre_W->x() * 1e3, sc.c_arm.isocentre_W->y() * 1e3,
                sc.c_arm.isocentre_W->z() * 1e3);
    std::printf("display: %dx%d px, %.1f Hz\n", sc.display.width_px, sc.display.height_px, sc.display.frame_rate_hz);
    for (const auto& w : sc.warnings) std::printf("warning: %s\n", w.c_str());
    std::printf("%s\n", sc.warnings.empty() ? "ok" : "ok (with warnings)");
    return 0;
  } catch (const vessel::Error& e) {
    std::fprintf(stderr, "scene: %s\n", e.what());
    return 1;
  }
}

}  // namespace cathlab::app
