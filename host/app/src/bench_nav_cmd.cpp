// cathlab bench-nav — the navigation engine's figures (docs/nav.md):
//   --stability  the stability map: insertion step x wall alpha x element length for
//                (a) Newton + tangential placement, (b) Newton without placement, (c) the
//                semi-implicit force-penalty relaxation; each cell: converge / diverge / escape,
//                raw (no subdivision) and, where that fails, with the engine's guards
//   --accuracy   speed vs accuracy on the arch: element length, head length, alpha, tolerance
//                against a fine converged reference; tip error [mm] vs time per step [ms]
// Writes CSV into --out DIR (default .) and, if /usr/bin/python3 is there, PNG charts through
// tools/nav/plot_nav.py. The raw stability runs never subdivide a substep (max_halvings = 0).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "cathlab/vessel/builtin.hpp"
#include "command.hpp"

#ifndef CATHLAB_SOURCE_DIR
#define CATHLAB_SOURCE_DIR "."
#endif

namespace cathlab::app {

namespace {

using Clock = std::chrono::steady_clock;

nav::CatheterDef straight5f(double len) { return nav::straight_5f("straight_5f", len); }

struct Method {
  const char* name;
  nav::Placement placement;
  nav::Relaxation relaxation;
};
const Method kMethods[] = {{"newton_tangential", nav::Placement::tangential, nav::Relaxation::newton},
                           {"newton_no_placement", nav::Placement::none, nav::Relaxation::newton},
                           {"semi_implicit_penalty", nav::Placement::none, nav::Relaxation::semi_implicit}};

// the stability map on the torus tube (bend radius 50 mm, lumen 5 mm): a straight 5 F catheter
// pushed 128 mm must ride the outer wall round the bend. Each cell runs twice:
//  * raw: max_halvings = 0, no alpha raise, no penetration limit: the method as it is. converge =
//    every substep reached equilibrium and stayed <= 0.1 mm out; escape = converged but > 0.1 mm
//    out; diverge = a substep did not reach equilibrium in the budget or went non-finite.
//  * engine: the engine's own safeguards (halve a failed substep up to 8 times, alpha x10 up to
//    twice, refuse > 0.1 mm out): same outcomes, plus how many halvings it took. A cell that is
//    diverge/escape raw and converge here is one the halving (or the alpha raise) rescued.
// The steps run to 32 mm and the elements to 16 mm so that the map reaches where method (a)
// fails as well (Newton moves a node at most max_newton_move_m = 2 mm per iteration, 60 iterations).
struct CellResult {
  const char* outcome = "converge";
  double worst_mm = 0.0;
  int failed = 0, iterations = 0, substeps = 0, halvings = 0, alpha_raises = 0;
  double ms_per_substep = 0.0;
};

CellResult stability_cell(const std::shared_ptr<const vessel::Scene>& sc, const Method& me, double step_mm, double alpha,
                          double elem_mm, bool engine_guards) {
  constexpr double kPushTo = 0.138;  // [m] 10 mm start + 128 mm pushed (a third of the way round)
  nav::Settings s;
  s.placement = me.placement;
  s.relaxation = me.relaxation;
  s.wall_alpha = alpha;
  s.head_element_m = elem_mm * 1e-3;
  s.shaft_element_m = elem_mm * 1e-3;
  s.head_region_m = 0.0;
  s.max_push_substep_m = step_mm * 1e-3;
  if (!engine_guards) {
    s.max_halvings = 0;
    s.max_alpha_raises = 0;
    s.max_penetration_m = 1e9;  // record, do not refuse
  }
  nav::Engine eng(sc, straight5f(0.3), s);
  eng.reset(0.01, 0.0);
  CellResult c;
  double worst = -1e300;
  bool finite = true;
  const auto t0 = Clock::now();
  while (eng.inserted_m() < kPushTo - 1e-9) {
    const nav::StepReport& r = eng.step(step_mm * 1e-3, 0.0);
    worst = std::max(worst, r.max_penetration_m);
    c.failed += !r.ok;
    c.iterations += r.newton_iterations;
    c.substeps += std::max(1, r.substeps);
    c.halvings += r.halvings;
    c.alpha_raises += r.alpha_raises;
    for (int i = eng.first_node(); i < eng.node_count(); ++i) finite = finite && eng.positions()[i].allFinite();
    if (!r.reached || !finite) break;
  }
  c.ms_per_substep = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / std::max(1, c.substeps);
  const bool reached = eng.inserted_m() >= kPushTo - 1e-9;
  c.outcome = !finite || !reached || c.failed > 0 ? "diverge" : worst > 0.1e-3 ? "escape" : "converge";
  c.worst_mm = worst * 1e3;
  return c;
}

int stability(const std::filesystem::path& out) {
  auto sc = std::make_shared<const vessel::Scene>(vessel::build_scene(vessel::torus_tube_scene(0.05, 0.005, 270.0)));
  std::ofstream csv(out / "nav_stability.csv");
  csv << "method,step_mm,alpha,element_mm,outcome,worst_penetration_mm,failed_substeps,newton_iterations,"
         "ms_per_substep,engine_outcome,engine_halvings,engine_alpha_raises,engine_worst_penetration_mm\n";
  const double steps_mm[] = {0.5, 2.0, 8.0, 32.0, 64.0, 128.0};
  const double alphas[] = {1e6, 1e7, 1e8, 1e9};
  const double elems_mm[] = {1.0, 4.0, 16.0, 32.0, 64.0};
  const auto t_all = Clock::now();
  for (const Method& me : kMethods)
    for (double el : elems_mm)
      for (double a : alphas)
        for (double st : steps_mm) {
          const CellResult raw = stability_cell(sc, me, st, a, el, false);
          // the engine's guards only change anything where the raw method failed
          CellResult eng = raw;
          if (std::string(raw.outcome) != "converge") eng = stability_cell(sc, me, st, a, el, true);
          csv << me.name << ',' << st << ',' << a << ',' << el << ',' << raw.outcome << ',' << raw.worst_mm << ','
              << raw.failed << ',' << raw.iterations << ',' << raw.ms_per_substep << ',' << eng.outcome << ','
              << eng.halvings << ',' << eng.alpha_raises << ',' << eng.worst_mm << '\n';
          csv.flush();
          std::printf("%-22s step %4.1f mm alpha %7.0e elem %4.1f mm: %-8s worst %9.4f mm its %5d %.2f ms/substep | "
                      "engine %-8s halvings %3d alpha raises %2d worst %8.4f mm\n",
                      me.name, st, a, el, raw.outcome, raw.worst_mm, raw.iterations, raw.ms_per_substep, eng.outcome,
                      eng.halvings, eng.alpha_raises, eng.worst_mm);
          std::fflush(stdout);
        }
  std::printf("stability map: %.1f s\n", std::chrono::duration<double>(Clock::now() - t_all).count());
  return 0;
}

struct Run {
  rod::Vec3 tip;
  double ms_per_step;
  int not_ok;
};

// push the Cobra from the femoral access to `depth` in 2 mm steps
Run arch_run(const nav::Settings& s, double depth) {
  static auto sc = std::make_shared<const vessel::Scene>(vessel::build_scene(vessel::aortic_arch_scene(vessel::ArchType::I)));
  nav::Engine eng(sc, navio::load_catheter("cobra_c2"), s);
  eng.reset(0.02, 0.0);
  int steps = 0, bad = 0;
  const auto t0 = Clock::now();
  while (eng.inserted_m() < depth - 1e-9) {
    bad += !eng.step(2e-3, 0.0).ok;
    ++steps;
    if (steps > 2000) break;
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / std::max(1, steps);
  return {eng.report().tip_W, ms, bad};
}

int accuracy(const std::filesystem::path& out, double depth) {
  std::ofstream csv(out / "nav_accuracy.csv");
  csv << "sweep,value,head_element_mm,shaft_element_mm,head_region_mm,alpha,tolerance_n,tip_error_mm,ms_per_step,not_ok\n";
  nav::Settings ref;
  ref.head_element_m = 0.75e-3;
  ref.shaft_element_m = 1.5e-3;
  ref.head_region_m = 0.2;
  ref.gauss_points = 4;
  ref.force_tolerance_n = 1e-7;
  ref.max_iterations = 100;
  const Run r0 = arch_run(ref, depth);
  std::printf("reference: tip %.3f %.3f %.3f mm, %.2f ms/step, %d not ok\n", r0.tip.x() * 1e3, r0.tip.y() * 1e3,
              r0.tip.z() * 1e3, r0.ms_per_step, r0.not_ok);
  auto one = [&](const char* sweep, double value, const nav::Settings& s) {
    const Run r = arch_run(s, depth);
    const double err = (r.tip - r0.tip).norm() * 1e3;
    csv << sweep << ',' << value << ',' << s.head_element_m * 1e3 << ',' << s.shaft_element_m * 1e3 << ','
        << s.head_region_m * 1e3 << ',' << s.wall_alpha << ',' << s.force_tolerance_n << ',' << err << ','
        << r.ms_per_step << ',' << r.not_ok << '\n';
    csv.flush();
    std::printf("%-14s %8.3g: tip error %8.4f mm, %7.2f ms/step, %d not ok\n", sweep, value, err, r.ms_per_step, r.not_ok);
    std::fflush(stdout);
  };
  for (double he : {0.75, 1.0, 1.5, 2.0, 3.0}) {
    nav::Settings s;
    s.head_element_m = he * 1e-3;
    s.shaft_element_m = std::max(s.shaft_element_m, s.head_element_m);
    one("head_element", he, s);
  }
  for (double se : {1.5, 3.0, 5.0, 8.0}) {
    nav::Settings s;
    s.shaft_element_m = se * 1e-3;
    one("shaft_element", se, s);
  }
  for (double hr : {40.0, 80.0, 120.0, 200.0}) {
    nav::Settings s;
    s.head_region_m = hr * 1e-3;
    one("head_region", hr, s);
  }
  for (double a : {1e7, 1e8, 1e9}) {
    nav::Settings s;
    s.wall_alpha = a;
    one("alpha", a, s);
  }
  for (double t : {1e-6, 1e-5, 1e-4, 1e-3}) {
    nav::Settings s;
    s.force_tolerance_n = t;
    one("tolerance", t, s);
  }
  // placement: 0 = tangential (paper eqs. 26-30), 1 = predictor (last equilibrium's tangent)
  for (int p : {0, 1}) {
    nav::Settings s;
    s.placement = p == 0 ? nav::Placement::tangential : nav::Placement::predictor;
    one("placement", p, s);
  }
  // Newton iterations before the positions re-solve at each trial joins (0: from the start)
  for (int k : {0, 2, 6, 60}) {
    nav::Settings s;
    s.plain_newton_iterations = k;
    one("plain_newton", k, s);
  }
  return 0;
}

}  // namespace

int bench_nav_main(int argc, char** argv) {
  std::filesystem::path out = ".";
  bool stab = false, acc = false;
  double depth = 0.2;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--stability") stab = true;
    else if (a == "--accuracy") acc = true;
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--depth-mm" && i + 1 < argc) depth = std::atof(argv[++i]) * 1e-3;
    else {
      std::printf("usage: cathlab bench-nav [--stability] [--accuracy [--depth-mm 200]] [--out DIR]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (!stab && !acc) stab = acc = true;
  std::filesystem::create_directories(out);
  if (stab) stability(out);
  if (acc) accuracy(out, depth);
  const std::string script = std::string(CATHLAB_SOURCE_DIR) + "/tools/nav/plot_nav.py";
  if (std::filesystem::exists("/usr/bin/python3") && std::filesystem::exists(script)) {
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out.string() + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench-nav: plotting failed (%s)\n", cmd.c_str());
  }
  return 0;
}

}  // namespace cathlab::app
