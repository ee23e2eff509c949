// nav property test: random push / pull / twist increments (small, large and reversing) in the
// Y-tube and the aortic arch with several catheters. After every increment:
//   - every active node position and rotation is finite, and so is the energy,
//   - the report says no part of the catheter is more than max_penetration_m (0.1 mm) outside
//     the wall, and the per-node wall distances agree with it,
//   - Newton iterations stay within the engine's own bound: max_iterations per relaxation,
//     (1 + max_alpha_raises) relaxations per substep attempt, one attempt per accepted substep
//     or halving, and at most one attempt past the per-call budget (step_iteration_budget);
//     a call the budget stopped says reached = false,
// and one seed run twice gives bit-identical trajectories.
// Increments in all: CATHLAB_NAV_PROPERTY_STEPS (default 10^4, shared out by Case::share);
// a longer run: CATHLAB_NAV_PROPERTY_STEPS=100000 build/tests/harden_tests. Statistics go to
// stdout (max penetration, max iterations).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cathlab/nav/engine.hpp"
#include "cathlab/vessel/builtin.hpp"
#include "fixtures.hpp"

namespace cathlab::nav {
namespace {

using testing::scene;

struct Case {
  std::string name;
  std::shared_ptr<const vessel::Scene> sc;
  CatheterDef cath;
  Settings settings;
  double start_m;
  double max_in_m;  // random walk kept below this inserted length (beyond: pulls only)
  double share;     // of the total increments
};

CatheterDef stiff_straight(double length_m) {
  CatheterDef c = testing::straight_catheter(length_m);
  c.name = "stiff_straight";
  c.zones[0].section = testing::five_french(2000e6);
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> v;
  auto yt = scene(vessel::y_tube_scene());
  auto arch = scene(vessel::aortic_arch_scene());
  // the arch cases get fewer increments: there a give-up (target not reached) costs the full
  // cascade of halvings, ~20x the time of a Y-tube increment
  v.push_back({"ytube_pigtail", yt, testing::ytube_pigtail(), testing::ytube_settings(), 0.04, 0.09, 0.35});
  v.push_back({"ytube_straight", yt, testing::straight_catheter(0.1), testing::ytube_settings(), 0.03, 0.09, 0.35});
  Settings as;  // the engine's defaults, wall as in the tests
  as.wall_alpha = 1e8;
  // regression: arch_angled runs seed 1002, whose increment 519 once ended 0.10015 mm outside
  // the wall (the engine's give-up re-relaxation; fixed in host/nav/src/engine.cpp)
  v.push_back({"arch_angled", arch, testing::arch_angled(0.5), as, 0.03, 0.25, 0.10});
  v.push_back({"arch_straight", arch, testing::straight_catheter(0.5), as, 0.03, 0.25, 0.10});
  v.push_back({"arch_stiff_straight", arch, stiff_straight(0.5), as, 0.03, 0.25, 0.10});
  // wall friction (lagged, translation and rotation): the same properties with the tip held
  Settings yf = testing::ytube_settings();
  yf.wall_friction = 0.3;
  v.push_back({"ytube_pigtail_friction", yt, testing::ytube_pigtail(), yf, 0.04, 0.09, 0.08});
  Settings af = as;
  af.wall_friction = 0.2;
  v.push_back({"arch_angled_friction", arch, testing::arch_angled(0.5), af, 0.03, 0.25, 0.05});
  return v;
}

// total increments over all cases (CATHLAB_NAV_PROPERTY_STEPS, default 10^4)
long total_steps() {
  if (const char* e = std::getenv("CATHLAB_NAV_PROPERTY_STEPS")) return std::max(5L, std::atol(e));
  return 10000;
}
long steps_of(const Case& c) { return std::max(1L, std::lround(c.share * static_cast<double>(total_steps()))); }

// one random increment: mostly small, some large, some reversing the previous one
struct Increment {
  double push_m;
  double twist_rad;
};
class Walk {
 public:
  explicit Walk(std::uint64_t seed) : rng_(seed) {}
  Increment next(double inserted_m, double max_in_m) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double k = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
    Increment inc{0.0, 0.0};
    if (k < 0.15) {
      inc = {-last_.push_m, -last_.twist_rad};               // reversal
    } else if (k < 0.25) {
      inc = {0.03 * u(rng_), 2.0 * std::numbers::pi * u(rng_)};  // large: up to 30 mm, a turn
    } else if (k < 0.35) {
      inc = {0.0, 0.8 * u(rng_)};                            // twist only
    } else {
      inc = {0.002 * u(rng_) + 0.0005, 0.15 * u(rng_)};      // small, drifting inwards
    }
    if (inserted_m + inc.push_m > max_in_m) inc.push_m = -std::abs(inc.push_m);
    last_ = inc;
    return inc;
  }

 private:
  std::mt19937_64 rng_;
  Increment last_{0.0, 0.0};
};

struct Stats {
  double max_penetration_m = -1e9;
  int max_iterations_per_increment = 0;
  double max_iterations_per_attempt = 0.0;
  long increments = 0, not_ok = 0, not_reached = 0, halvings = 0, alpha_raises = 0, budget_hits = 0;
  double max_call_ms = 0.0;  // wall clock, printed only (load-dependent)
  double max_inserted_m = 0.0;
};

bool finite_state(const Engine& e) {
  for (int i = e.first_node(); i < e.node_count(); ++i)
    if (!e.positions()[i].allFinite() || !e.rotations()[i].allFinite()) return false;
  return true;
}

// runs `n` increments; records the trajectory (tip, inserted, twist) if `traj` is given
void run(const Case& c, std::uint64_t seed, long n, Stats& st, std::vector<double>* traj) {
  Engine eng(c.sc, c.cath, c.settings);
  const Settings& s = eng.model().settings;
  const StepReport& r0 = eng.reset(c.start_m, 0.0);
  ASSERT_TRUE(r0.ok) << c.name << ": reset";
  Walk walk(seed);
  for (long k = 0; k < n; ++k) {
    const Increment inc = walk.next(eng.inserted_m(), c.max_in_m);
    const StepReport& r = eng.step(inc.push_m, inc.twist_rad);
    const std::string where = c.name + " seed " + std::to_string(seed) + " increment " + std::to_string(k);
    ASSERT_TRUE(finite_state(eng)) << where;
    ASSERT_TRUE(r.tip_W.allFinite()) << where;
    const double energy = eng.state().rod.elastic_energy + eng.state().rod.potential_energy;
    ASSERT_TRUE(std::isfinite(energy)) << where;
    ASSERT_TRUE(std::isfinite(r.max_penetration_m)) << where;
    ASSERT_LE(r.max_penetration_m, s.max_penetration_m) << where;
    // and per node (deep inside, the engine keeps a Lipschitz bound there, not the exact value)
    for (int i = eng.first_node(); i < eng.node_count(); ++i)
      ASSERT_LE(eng.state().wall_d[i], s.max_penetration_m) << where << " node " << i;
    const int attempts = r.substeps + r.halvings + (r.reached ? 0 : 1);
    const int per_attempt = s.max_iterations * (1 + s.max_alpha_raises);
    const int bound = per_attempt * std::max(1, attempts);
    ASSERT_LE(r.newton_iterations, bound) << where;
    // the per-call budget: one attempt may overrun it, never more
    if (s.step_iteration_budget > 0) {
      ASSERT_LE(r.newton_iterations, s.step_iteration_budget + per_attempt) << where;
    }
    if (r.budget_hit) {
      ASSERT_FALSE(r.reached) << where;
      ++st.budget_hits;
    }
    st.max_call_ms = std::max(st.max_call_ms, r.solve_time_s * 1e3);
    ++st.increments;
    st.max_penetration_m = std::max(st.max_penetration_m, r.max_penetration_m);
    st.max_iterations_per_increment = std::max(st.max_iterations_per_increment, r.newton_iterations);
    st.max_iterations_per_attempt =
        std::max(st.max_iterations_per_attempt, double(r.newton_iterations) / std::max(1, attempts));
    st.not_ok += r.ok ? 0 : 1;
    st.not_reached += r.reached ? 0 : 1;
    st.halvings += r.halvings;
    st.alpha_raises += r.alpha_raises;
    st.max_inserted_m = std::max(st.max_inserted_m, r.inserted_m);
    if (traj) {
      traj->push_back(r.inserted_m);
      traj->push_back(r.twist_rad);
      for (int d = 0; d < 3; ++d) traj->push_back(r.tip_W[d]);
    }
  }
}

class NavProperty : public ::testing::TestWithParam<int> {};

TEST_P(NavProperty, RandomIncrementsKeepTheInvariants) {
  const Case c = cases()[static_cast<std::size_t>(GetParam())];
  Stats st;
  run(c, 1000u + static_cast<std::uint64_t>(GetParam()), steps_of(c), st, nullptr);
  std::printf("[nav property] %-20s increments %ld  max penetration %+.4f mm (limit %.3f)  "
              "max Newton iterations/increment %d  /attempt %.1f  not ok %ld  not reached %ld  "
              "halvings %ld  alpha raises %ld  budget hits %ld  max inserted %.1f mm  slowest call %.0f ms\n",
              c.name.c_str(), st.increments, st.max_penetration_m * 1e3, c.settings.max_penetration_m * 1e3,
              st.max_iterations_per_increment, st.max_iterations_per_attempt, st.not_ok, st.not_reached,
              st.halvings, st.alpha_raises, st.budget_hits, st.max_inserted_m * 1e3, st.max_call_ms);
  EXPECT_EQ(st.increments, steps_of(c));
  // every increment converged within the limit (measured: 0 not ok in all five cases; before
  // the engine's speed work the arch_angled walk had 71 increments not reached)
  EXPECT_EQ(st.not_ok, 0);
}

// same seed, same trajectory, bit for bit (a shorter walk: it runs three times)
TEST_P(NavProperty, SameSeedSameTrajectory) {
  const Case c = cases()[static_cast<std::size_t>(GetParam())];
  const long n = std::clamp(steps_of(c) / 5, 5L, 100L);  // 100 at the default total
  std::vector<double> a, b;
  Stats sa, sb;
  run(c, 77, n, sa, &a);
  run(c, 77, n, sb, &b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << c.name << " value " << i;
  // and another seed gives another walk (the test would pass vacuously otherwise)
  std::vector<double> other;
  Stats so;
  run(c, 78, n, so, &other);
  EXPECT_NE(a, other);
}

INSTANTIATE_TEST_SUITE_P(Cases, NavProperty, ::testing::Range(0, static_cast<int>(cases().size())), [](const auto& param_info) {
  return cases()[static_cast<std::size_t>(param_info.param)].name;
});

}  // namespace
}  // namespace cathlab::nav
