// cathlab compare — the device designer's table (the paper's third use): one move script run
// for every catheter on every anatomy, one row per pair: where the tip ended, the deepest vessel
// it reached, the wall and hand loads on the way, failed steps and solve time. Same engine and
// script grammar as `cathlab sim` (docs/nav.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "cathlab/navio/script.hpp"
#include "cathlab/vesselio/scene_json.hpp"
#include "cli.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

void usage() {
  std::printf(
      "usage: cathlab compare --catheters A,B,... --scenes S1,S2,... --script MOVES [options]\n"
      "  runs the move script (as cathlab sim) for every catheter on every scene and prints one row\n"
      "  per pair: final tip vessel, vessels the tip visited, max wall force, max push force and\n"
      "  twist torque at the hub, steps not ok, solve time\n"
      "  catheters: library names or files (cathlab sim --list); scenes: files or builtin:NAME\n"
      "options:\n"
      "  --start MM      inserted length before the script (default 20)\n"
      "  --friction MU   catheter-wall friction for catheters whose zones give none (default 0)\n"
      "  --json          one JSON document instead of the table\n");
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

struct Row {
  std::string catheter, scene;
  std::string tip_vessel;
  std::vector<std::string> visited;
  double final_inserted_mm = 0.0, max_wall_force_n = 0.0, max_push_n = 0.0, max_torque_mnm = 0.0;
  double worst_penetration_mm = -1e300, solve_ms = 0.0;
  int steps = 0, not_ok = 0;
  std::string error;  // the pair could not run (bad catheter for this scene's sheath, ...)
};

Row run_pair(const std::shared_ptr<const vessel::Scene>& scene, const std::string& scene_name,
             const nav::CatheterDef& cdef, const std::vector<navio::Move>& moves, const nav::Settings& settings,
             double start_m) {
  Row r;
  r.catheter = cdef.name;
  r.scene = scene_name;
  try {
    nav::Engine eng(scene, cdef, settings);
    eng.reset(start_m, 0.0);
    auto note = [&](const nav::StepReport& rep) {
      r.max_wall_force_n = std::max(r.max_wall_force_n, rep.max_wall_force_n);
      r.max_push_n = std::max(r.max_push_n, std::abs(rep.insertion_force_n));
      r.max_torque_mnm = std::max(r.max_torque_mnm, std::abs(rep.insertion_torque_nm) * 1e3);
      r.worst_penetration_mm = std::max(r.worst_penetration_mm, rep.max_penetration_m * 1e3);
      r.solve_ms += rep.solve_time_s * 1e3;
      if (rep.tip_vessel >= 0) {
        const std::string& v = scene->tree.vessel(rep.tip_vessel).name;
        if (std::find(r.visited.begin(), r.visited.end(), v) == r.visited.end()) r.visited.push_back(v);
      }
    };
    note(eng.report());
    for (const navio::Move& mv : moves) {
      const nav::StepReport& rep =
          mv.kind == navio::Move::Kind::reset ? eng.reset(mv.push_m, mv.twist_rad) : eng.step(mv.push_m, mv.twist_rad);
      ++r.steps;
      r.not_ok += rep.ok ? 0 : 1;
      note(rep);
    }
    r.final_inserted_mm = eng.inserted_m() * 1e3;
    const int tv = eng.tip_vessel();
    r.tip_vessel = tv >= 0 ? scene->tree.vessel(tv).name : "-";
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o + "\"";
}

}  // namespace

int compare_main(int argc, char** argv) {
  std::vector<std::string> catheters, scenes;
  std::string script;
  bool json = false;
  double start_mm = 20.0;
  nav::Settings settings;
  auto num = [](const std::string& flag, const char* v) { return cli_number("compare", flag, v); };
  try {
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      auto val = [&] { return cli_value("compare", argc, argv, i); };
      if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else if (a == "--catheters") {
        catheters = split(val());
      } else if (a == "--scenes") {
        scenes = split(val());
      } else if (a == "--script") {
        script = val();
      } else if (a == "--start") {
        start_mm = num(a, val());
      } else if (a == "--friction") {
        settings.wall_friction = num(a, val());
      } else if (a == "--json") {
        json = true;
      } else {
        std::fprintf(stderr, "compare: unknown argument %s\n", a.c_str());
        return 2;
      }
    }
    if (catheters.empty() || scenes.empty() || script.empty()) {
      usage();
      return 2;
    }
    if (const std::string e = nav::validate_settings(settings); !e.empty()) throw nav::Error("compare: " + e);
    const std::vector<navio::Move> moves = navio::parse_script(cli_read_text("compare", "--script", script), script);
    std::vector<nav::CatheterDef> defs;
    for (const auto& c : catheters) defs.push_back(navio::load_catheter(c));
    std::vector<Row> rows;
    for (const auto& s : scenes) {
      auto scene = std::make_shared<const vessel::Scene>(vessel::build_scene(vesselio::load_scene(s)));
      for (const auto& d : defs) rows.push_back(run_pair(scene, s, d, moves, settings, start_mm * 1e-3));
    }
    int failed = 0;
    if (json) {
      std::printf("{\n  \"script\": %s,\n  \"friction\": %.6g,\n  \"rows\": [", json_string(script).c_str(),
                  settings.wall_friction);
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const Row& r = rows[k];
        failed += (!r.error.empty() || r.not_ok > 0) ? 1 : 0;
        std::string visited = "[";
        for (std::size_t i = 0; i < r.visited.size(); ++i) visited += (i ? ", " : "") + json_string(r.visited[i]);
        visited += "]";
        std::printf(
            "%s\n    {\"catheter\": %s, \"scene\": %s, \"error\": %s, \"steps\": %d, \"not_ok\": %d, "
            "\"final_inserted_mm\": %.3f, \"tip_vessel\": %s, \"visited\": %s, \"max_wall_force_n\": %.6g, "
            "\"max_push_force_n\": %.6g, \"max_twist_torque_mnm\": %.6g, \"worst_penetration_mm\": %.5f, "
            "\"solve_ms\": %.3f}",
            k ? "," : "", json_string(r.catheter).c_str(), json_string(r.scene).c_str(),
            r.error.empty() ? "null" : json_string(r.error).c_str(), r.steps, r.not_ok, r.final_inserted_mm,
            json_string(r.tip_vessel).c_str(), visited.c_str(), r.max_wall_force_n, r.max_push_n, r.max_torque_mnm,
            r.error.empty() ? r.worst_penetration_mm : 0.0, r.solve_ms);
      }
      std::printf("\n  ],\n  \"failed_pairs\": %d\n}\n", failed);
    } else {
      std::printf("# script %s, %zu moves, friction %.3g\n", script.c_str(), moves.size(), settings.wall_friction);
      std::printf("%-18s %-22s %9s %-22s %8s %8s %9s %6s %9s  %s\n", "catheter", "scene", "ins_mm", "tip_vessel",
                  "fwall_N", "push_N", "twist_mNm", "not_ok", "solve_ms", "visited");
      for (const Row& r : rows) {
        if (!r.error.empty()) {
          ++failed;
          std::printf("%-18s %-22s  error: %s\n", r.catheter.c_str(), r.scene.c_str(), r.error.c_str());
          continue;
        }
        failed += r.not_ok > 0 ? 1 : 0;
        std::string visited;
        for (const auto& v : r.visited) visited += (visited.empty() ? "" : " ") + v;
        std::printf("%-18s %-22s %9.1f %-22s %8.4f %8.4f %9.4f %6d %9.1f  %s\n", r.catheter.c_str(), r.scene.c_str(),
                    r.final_inserted_mm, r.tip_vessel.c_str(), r.max_wall_force_n, r.max_push_n, r.max_torque_mnm,
                    r.not_ok, r.solve_ms, visited.c_str());
      }
      std::printf("# %zu pairs, %d with an error or a step not ok\n", rows.size(), failed);
    }
    return failed ? 1 : 0;
  } catch (const std::exception& e) {  // bad arguments, files, scenes (vessel::Error is one)
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}

}  // namespace cathlab::app
