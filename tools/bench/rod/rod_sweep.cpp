// rod_sweep — accuracy vs. cost: solves the reference benchmarks (tip-force elastica, roll-up,
// Euler post-buckling) for every variant and a range of element counts and writes one CSV row
// per solve: benchmark, variant, elements, converged, iterations, tip error / L, solve time.
// usage: rod_sweep [OUT.csv]   (default: rod_sweep.csv); plot with plot_rod.py
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "cathlab/rod/solver.hpp"
#include "scenes.hpp"

using namespace cathlab::rod;

namespace {

struct Case {
  std::string name;
  Vec3 exact;  // tip / L
  Vec3 force, torque;
  int load_steps;
  bool buckled;  // start from an arc with the tabulated tip angle
  double tip_angle;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "rod_sweep.csv";
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "rod_sweep: cannot write %s\n", out.c_str());
    return 1;
  }
  std::vector<Case> cases;
  for (const auto& r : test::read_csv("cantilever_tip_force.csv")) {
    if (r[0] == 1.0 || r[0] == 5.0 || r[0] == 10.0)
      cases.push_back({"tip_force_k" + std::to_string(static_cast<int>(r[0])), Vec3(r[5], -r[2], 0), Vec3(0, -r[0], 0),
                       Vec3::Zero(), 1, false, 0.0});
  }
  for (const auto& r : test::read_csv("cantilever_tip_moment.csv")) {
    if (std::abs(r[1] - std::numbers::pi / 2) < 1e-6 || std::abs(r[1] - std::numbers::pi) < 1e-6 ||
        std::abs(r[1] - 1.5 * std::numbers::pi) < 1e-6)
      cases.push_back({"rollup_" + std::to_string(r[1]).substr(0, 5), Vec3(r[2], r[3], 0), Vec3::Zero(),
                       Vec3(0, 0, r[1]), 4, false, 0.0});
  }
  for (const auto& r : test::read_csv("euler_column_postbuckling.csv")) {
    if (r[0] == 100.0)
      cases.push_back({"column_100deg", Vec3(1.0 - r[5], r[4], 0),
                       Vec3(-r[2] * std::numbers::pi * std::numbers::pi / 4, 0, 0), Vec3::Zero(), 1, true, r[1]});
  }
  std::fprintf(f, "benchmark,variant,elements,converged,iterations,tip_error_over_L,solve_ms\n");
  for (const Case& c : cases) {
    for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
      for (int n : {4, 8, 16, 32, 64, 128, 256, 512}) {
        RodModel m = test::straight_rod(n, v, 1.0, 1.0, 1e8);
        RodData d;
        make_data(m, d);
        d.force.back() = c.force;
        d.torque.back() = c.torque;
        if (c.buckled) {
          for (int i = 0; i <= n; ++i) {
            const double phi = c.tip_angle * i / n;
            d.pos[i] = Vec3(std::sin(phi), 1.0 - std::cos(phi), 0.0) / c.tip_angle;
            d.rot[i] = expmap(Vec3(0, 0, phi));
          }
        }
        SolverSettings s;
        s.load_steps = c.load_steps;
        // best of three: the machine is shared
        double best = 1e30;
        Status st;
        RodData run;
        for (int rep = 0; rep < 3; ++rep) {
          run = d;
          const auto t0 = std::chrono::steady_clock::now();
          st = c.buckled ? newton(m, run, s, 1.0) : solve(m, run, s);
          best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        Vec3 tip = run.pos.back();
        if (c.buckled) tip.y() = std::abs(tip.y());
        const double err = (tip - c.exact).norm();
        std::fprintf(f, "%s,%s,%d,%d,%d,%.6e,%.6f\n", c.name.c_str(), variant_name(v), n, st.converged ? 1 : 0,
                     st.iterations, st.converged ? err : std::nan(""), best);
        std::fflush(f);
      }
    }
  }
  std::fclose(f);
  std::printf("rod_sweep: wrote %s\n", out.c_str());
  return 0;
}
