// nav_worst — worst-case step time and iterations on the hardening walk (the random increments
// of tests/harden/nav_property_test.cpp, case arch_angled: a 30 deg / 25 mm hockey-stick 5 F
// catheter in builtin aortic_arch_I from the femoral sheath), and why substeps fail.
//   nav_worst [INCREMENTS=1000] [--budget ITER] [--seed S]
// Prints per-increment statistics (median / p99 / max of the call's wall time and Newton
// iterations), not reached, halvings, alpha raises, and the failed substeps split by cause
// (relaxation not converged / converged but > 0.1 mm out, with where the worst point was).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "cathlab/nav/engine.hpp"
#include "cathlab/stats/percentiles.hpp"
#include "fixtures.hpp"

namespace {

using namespace cathlab;

// the property test's walk (same distribution, same order of draws)
struct Walk {
  explicit Walk(std::uint64_t seed) : rng(seed) {}
  std::mt19937_64 rng;
  double lp = 0.0, lt = 0.0;
  void next(double inserted_m, double max_in_m, double& push, double& twist) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double k = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    push = 0.0;
    twist = 0.0;
    if (k < 0.15) {
      push = -lp;
      twist = -lt;
    } else if (k < 0.25) {
      push = 0.03 * u(rng);
      twist = 2.0 * std::numbers::pi * u(rng);
    } else if (k < 0.35) {
      twist = 0.8 * u(rng);
    } else {
      push = 0.002 * u(rng) + 0.0005;
      twist = 0.15 * u(rng);
    }
    if (inserted_m + push > max_in_m) push = -std::abs(push);
    lp = push;
    lt = twist;
  }
};

double pct(const std::vector<double>& v, double q) { return cathlab::stats::quantile(v, q); }

}  // namespace

int main(int argc, char** argv) {
  long n = 1000;
  int budget = 0;
  std::uint64_t seed = 1002;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--budget") && i + 1 < argc) budget = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
    else n = std::atol(argv[i]);
  }
  if (n < 1 || budget < 0) {
    std::fprintf(stderr, "usage: nav_worst [INCREMENTS] [--budget ITER] [--seed S]\n");
    return 2;
  }
  nav::Settings s;
  s.wall_alpha = 1e8;
  s.step_iteration_budget = budget;
  nav::Engine eng(nav::testing::scene(vessel::aortic_arch_scene()), nav::testing::arch_angled(0.5), s);
  if (!eng.reset(0.03, 0.0).ok) {
    std::fprintf(stderr, "nav_worst: reset failed\n");
    return 1;
  }
  Walk walk(seed);
  std::vector<double> ms, its;
  long not_reached = 0, not_ok = 0, halvings = 0, raises = 0;
  std::vector<double> fail_where;  // distance from tip of the worst point, per failed-outside substep
  long long out_before = 0;
  int mid = 0;
  for (long k = 0; k < n; ++k) {
    double push, twist;
    walk.next(eng.inserted_m(), 0.25, push, twist);
    const nav::StepReport& r = eng.step(push, twist);
    ms.push_back(r.solve_time_s * 1e3);
    its.push_back(r.newton_iterations);
    not_reached += r.reached ? 0 : 1;
    not_ok += r.ok ? 0 : 1;
    halvings += r.halvings;
    raises += r.alpha_raises;
    if (eng.state().failed_outside > out_before) {
      fail_where.push_back(eng.state().max_penetration_from_tip_m * 1e3);
      mid += eng.state().max_penetration_at_midpoint ? 1 : 0;
      out_before = eng.state().failed_outside;
    }
  }
  std::printf("arch_angled seed %llu increments %ld budget %d\n", static_cast<unsigned long long>(seed), n, budget);
  std::printf("  call time [ms]: median %.2f  p99 %.1f  max %.1f\n", pct(ms, 0.5), pct(ms, 0.99), pct(ms, 1.0));
  std::printf("  Newton iterations per call: median %.0f  p99 %.0f  max %.0f\n", pct(its, 0.5), pct(its, 0.99),
              pct(its, 1.0));
  std::printf("  not reached %ld  not ok %ld  halvings %ld  alpha raises %ld\n", not_reached, not_ok, halvings, raises);
  std::printf("  failed substeps: unconverged %lld  outside %lld  rigid substeps %lld\n", eng.state().failed_unconverged,
              eng.state().failed_outside, eng.state().rigid_substeps);
  if (!fail_where.empty())
    std::printf("  last outside failure per call: worst point from tip [mm] median %.2f  min %.2f  max %.2f  (midpoints %d of %zu)\n",
                pct(fail_where, 0.5), pct(fail_where, 0.0), pct(fail_where, 1.0), mid, fail_where.size());
  return 0;
}
