// cathlab sim — run a move script on a catheter in a scene and report every step: tip position,
// the vessel the tip is in, max wall penetration, wall contact forces, Newton iterations and
// solve time (the same engine the interactive app drives).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "cathlab/navio/script.hpp"
#include "cathlab/vessel/error.hpp"
#include "cathlab/vesselio/scene_json.hpp"
#include "cli.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

void usage() {
  std::printf(
      "usage: cathlab sim SCENE.json|builtin:NAME --catheter NAME|FILE.json --script MOVES|- [options]\n"
      "  runs the move script (push 2.5 mm | pull 1 mm | twist 0.5 rad | hold | CMD x N |\n"
      "  ramp push 20 mm in 8 | repeat N ... end | reset 40 mm [3.6 rad]; see docs/nav.md)\n"
      "options:\n"
      "  --json                 one JSON document instead of the table\n"
      "  --start MM             inserted length before the script (default 20)\n"
      "  --roll RAD             twist before the script: the head's roll (default 0)\n"
      "  --alpha N/m^2          wall stiffness (default from the engine settings)\n"
      "  --head-element-mm X, --head-region-mm X, --shaft-element-mm X, --tolerance-n X\n"
      "  --placement tangential|rigid|none, --relaxation newton|semi_implicit\n"
      "  --friction MU          catheter-wall Coulomb friction (default 0: frictionless, as the paper)\n"
      "  --friction-slip-mm X   slip at which friction reaches MU N (default 0.05)\n"
      "  --list                 the catheter library\n");
}

}  // namespace

int sim_main(int argc, char** argv) {
  const char* scene_spec = nullptr;
  std::string catheter, script;
  bool json = false;
  double start_mm = 20.0, roll = 0.0;
  nav::Settings settings;
  try {
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      auto val = [&] { return cli_value("sim", argc, argv, i); };
      auto num = [](const char* flag, const char* v) { return cli_number("sim", flag, v); };
      if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else if (a == "--list") {
        for (const auto& n : navio::catheter_names()) {
          const nav::CatheterDef c = navio::load_catheter(n);
          std::printf("%-18s %s\n", n.c_str(), c.description.c_str());
        }
        return 0;
      } else if (a == "--json") {
        json = true;
      } else if (a == "--catheter") {
        catheter = val();
      } else if (a == "--script") {
        script = val();
      } else if (a == "--start") {
        start_mm = num("--start", val());
      } else if (a == "--roll") {
        roll = num("--roll", val());
      } else if (a == "--alpha") {
        settings.wall_alpha = num("--alpha", val());
      } else if (a == "--head-element-mm") {
        settings.head_element_m = num("--head-element-mm", val()) * 1e-3;
      } else if (a == "--head-region-mm") {
        settings.head_region_m = num("--head-region-mm", val()) * 1e-3;
      } else if (a == "--shaft-element-mm") {
        settings.shaft_element_m = num("--shaft-element-mm", val()) * 1e-3;
      } else if (a == "--friction") {
        settings.wall_friction = num("--friction", val());
      } else if (a == "--friction-slip-mm") {
        settings.friction_slip_m = num("--friction-slip-mm", val()) * 1e-3;
      } else if (a == "--tolerance-n") {
        settings.force_tolerance_n = num("--tolerance-n", val());
      } else if (a == "--placement") {
        const std::string p = val();
        if (p == "tangential") settings.placement = nav::Placement::tangential;
        else if (p == "rigid") settings.placement = nav::Placement::rigid;
        else if (p == "none") settings.placement = nav::Placement::none;
        else throw nav::Error("sim: --placement: '" + p + "' (tangential, rigid, none)");
      } else if (a == "--relaxation") {
        const std::string p = val();
        if (p == "newton") settings.relaxation = nav::Relaxation::newton;
        else if (p == "semi_implicit") settings.relaxation = nav::Relaxation::semi_implicit;
        else throw nav::Error("sim: --relaxation: '" + p + "' (newton, semi_implicit)");
      } else if (a[0] == '-' && a != "-") {
        std::fprintf(stderr, "sim: unknown option %s\n", a.c_str());
        return 2;
      } else if (!scene_spec) {
        scene_spec = argv[i];
      } else {
        std::fprintf(stderr, "sim: one scene at a time\n");
        return 2;
      }
    }
    if (!scene_spec || catheter.empty() || script.empty()) {
      usage();
      return 2;
    }
    auto scene = std::make_shared<const vessel::Scene>(vessel::build_scene(vesselio::load_scene(scene_spec)));
    const nav::CatheterDef cdef = navio::load_catheter(catheter);
    const std::vector<navio::Move> moves = navio::parse_script(cli_read_text("sim", "--script", script), script);
    nav::Engine eng(scene, cdef, settings);
    eng.reset(start_mm * 1e-3, roll);
    auto vname = [&](int v) { return v >= 0 ? scene->tree.vessel(v).name : std::string("-"); };
    if (json) {
      std::printf("{\n  \"scene\": \"%s\",\n  \"catheter\": \"%s\",\n  \"nodes\": %d,\n  \"steps\": [", scene->name.c_str(),
                  cdef.name.c_str(), eng.node_count());
    } else {
      std::printf("# scene %s, catheter %s (%d nodes), start %.1f mm, roll %.3f rad\n", scene->name.c_str(),
                  cdef.name.c_str(), eng.node_count(), start_mm, roll);
      std::printf("%5s %4s %9s %8s %9s %9s %9s %-24s %8s %8s %8s %4s %5s %4s %4s %2s %8s %8s %9s\n", "step", "line", "ins_mm",
                  "twist", "tip_x_mm", "tip_y_mm", "tip_z_mm", "tip_vessel", "pen_mm", "fmax_N", "fsum_N", "cont", "iter",
                  "sub", "halv", "ok", "ms", "push_N", "twist_mNm");
    }
    int failed = 0;
    double worst_pen = -1e300, total_ms = 0.0;
    for (size_t k = 0; k < moves.size(); ++k) {
      const navio::Move& mv = moves[k];
      const nav::StepReport& r =
          mv.kind == navio::Move::Kind::reset ? eng.reset(mv.push_m, mv.twist_rad) : eng.step(mv.push_m, mv.twist_rad);
      failed += !r.ok;
      worst_pen = std::max(worst_pen, r.max_penetration_m);
      total_ms += r.solve_time_s * 1e3;
      if (json) {
        std::printf(
            "%s\n    {\"step\": %zu, \"line\": %d, \"inserted_mm\": %.4f, \"twist_rad\": %.5f, \"tip_mm\": [%.4f, %.4f, %.4f], "
            "\"tip_vessel\": \"%s\", \"max_penetration_mm\": %.5f, \"max_wall_force_n\": %.6g, \"total_wall_force_n\": %.6g, "
            "\"contact_nodes\": %d, \"newton_iterations\": %d, \"substeps\": %d, \"halvings\": %d, \"ok\": %s, "
            "\"reached\": %s, \"solve_ms\": %.4f, \"insertion_force_n\": %.6g, \"insertion_torque_nm\": %.6g}",
            k ? "," : "", k + 1, mv.line, r.inserted_m * 1e3, r.twist_rad, r.tip_W.x() * 1e3, r.tip_W.y() * 1e3,
            r.tip_W.z() * 1e3, vname(r.tip_vessel).c_str(), r.max_penetration_m * 1e3, r.max_wall_force_n,
            r.total_wall_force_n, r.contact_nodes, r.newton_iterations, r.substeps, r.halvings, r.ok ? "true" : "false",
            r.reached ? "true" : "false", r.solve_time_s * 1e3, r.insertion_force_n, r.insertion_torque_nm);
      } else {
        std::printf("%5zu %4d %9.3f %8.4f %9.3f %9.3f %9.3f %-24s %8.4f %8.4f %8.4f %4d %5d %4d %4d %2d %8.3f %8.4f %9.4f\n", k + 1,
                    mv.line, r.inserted_m * 1e3, r.twist_rad, r.tip_W.x() * 1e3, r.tip_W.y() * 1e3, r.tip_W.z() * 1e3,
                    vname(r.tip_vessel).c_str(), r.max_penetration_m * 1e3, r.max_wall_force_n, r.total_wall_force_n,
                    r.contact_nodes, r.newton_iterations, r.substeps, r.halvings, r.ok ? 1 : 0, r.solve_time_s * 1e3,
                    r.insertion_force_n, r.insertion_torque_nm * 1e3);
      }
    }
    if (json) {
      std::printf("\n  ],\n  \"failed_steps\": %d,\n  \"worst_penetration_mm\": %.5f,\n  \"total_solve_ms\": %.3f\n}\n", failed,
                  worst_pen * 1e3, total_ms);
    } else {
      std::printf("# %zu steps, %d not ok, worst penetration %.4f mm, total solve %.1f ms\n", moves.size(), failed,
                  worst_pen * 1e3, total_ms);
    }
    return failed ? 1 : 0;
  } catch (const vessel::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

}  // namespace cathlab::app
