// wall tests: the material slots' shortcuts (the Lipschitz bound, the sheath, the ball of the
// last foot slid along the vessel) never change an answer: every sample equals a direct query
// bit for bit, on the arch, the Y-tube and the 1.3 m straight tube, for material points that
// slide along the vessels, wander across them, touch and leave the wall, and jump.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "wall.hpp"

namespace cathlab::nav {
namespace {

struct Walker {
  int vessel = 0;
  double s = 0.0;        // centreline parameter [m]
  rod::Vec3 off = rod::Vec3::Zero();  // offset from the centreline [m]
};

rod::Vec3 where(const vessel::Tree& t, const Walker& w) { return t.vessel(w.vessel).line.position(w.s) + w.off; }

// sample() through the slots against the tree itself, for `passes` passes of material points
// that move by `slide` along their vessel (and `jitter` across it) per pass
void check_walk(const vessel::SceneDef& def, unsigned seed, int passes, double slide, double jitter, double reach) {
  auto sc = testing::scene(def);
  Settings st;
  st.wall_alpha = 1e4;
  auto model = make_model(sc, testing::straight_catheter(0.2), st);
  const WallPotential wall(*model);
  const vessel::Tree& t = sc->tree;
  const int n = model->nnode() - 1;  // material points per pass (gauss 1, first 0)
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto lateral = [&](const Walker& w, double k) {
    const vessel::CurvePoint cp = t.vessel(w.vessel).line.eval(w.s);
    const rod::Vec3 d = cp.dc.cross(rod::Vec3(g(rng), g(rng), g(rng))).normalized();
    return rod::Vec3(k * cp.r * d);
  };
  std::vector<Walker> pts(n);
  for (Walker& w : pts) {
    w.vessel = std::uniform_int_distribution<int>(0, t.size() - 1)(rng);
    w.s = t.vessel(w.vessel).line.s_end() * u(rng);
    w.off = lateral(w, reach * u(rng));
  }
  const double radius = model->rod.elem[0].radius;
  long long compared = 0, nonzero = 0;
  for (int pass = 0; pass < passes; ++pass) {
    for (int k = 0; k < n; ++k) {
      Walker& w = pts[k];
      const double len = t.vessel(w.vessel).line.s_end();
      w.s = std::clamp(w.s + slide * (0.5 + u(rng)), 0.0, len);
      w.off += jitter * rod::Vec3(g(rng), g(rng), g(rng));
      if (u(rng) < 0.02) w.off = lateral(w, reach * u(rng));  // a jump
      const rod::Vec3 p = where(t, w);
      rod::PotentialSample out;
      wall.sample(rod::SampleId{k, 0, 1}, p, radius, out);
      WallSample ref;
      wall.query(p, radius, nullptr, ref);
      ASSERT_EQ(out.value, ref.value) << "pass " << pass << " point " << k;
      ASSERT_EQ(out.gradient, ref.gradient) << "pass " << pass << " point " << k;
      ASSERT_EQ(out.hessian, ref.hessian) << "pass " << pass << " point " << k;
      // the force samples of measure through the same kind of slot
      ASSERT_EQ(wall.force_gradient(rod::SampleId{k, 0, 1}, p, radius), ref.gradient) << "pass " << pass << " point " << k;
      nonzero += ref.value > 0.0 ? 1 : 0;
      ++compared;
    }
  }
  EXPECT_EQ(compared, static_cast<long long>(passes) * n);
  // both sides of the wall were seen, and the shortcuts did answer samples
  EXPECT_GT(nonzero, 0);
  EXPECT_GT(wall.skipped, 0);
}

TEST(Wall, SlotShortcutsEqualTheQueryOnTheArch) {
  check_walk(vessel::aortic_arch_scene(vessel::ArchType::I), 1, 60, 5e-4, 1e-4, 1.05);
}

TEST(Wall, SlotShortcutsEqualTheQueryInTheYTube) { check_walk(vessel::y_tube_scene(), 2, 60, 1e-3, 2e-4, 1.1); }

TEST(Wall, SlotShortcutsEqualTheQueryInTheLongTube) {
  check_walk(vessel::straight_tube_scene(1.3, 0.004), 3, 60, 1e-3, 5e-5, 1.2);
}

// the case the ball is for: a catheter on the axis of a straight tube pushed 0.5 mm per pass.
// The Lipschitz bound of a sample 3.2 mm inside expires after ~6 passes; the ball slid along
// the axis never does, so after the first pass no sample needs the tree
TEST(Wall, ThePushedCentredCatheterNeedsNoQueriesAfterTheFirstPass) {
  auto sc = testing::scene(vessel::straight_tube_scene(1.3, 0.004));
  auto model = make_model(sc, testing::straight_catheter(0.2), Settings{});
  const WallPotential wall(*model);
  const int n = model->nnode() - 1;
  const double radius = model->rod.elem[0].radius;
  long long after_first = 0;
  for (int pass = 0; pass < 40; ++pass) {
    if (pass == 1) after_first = wall.queries;
    for (int k = 0; k < n; ++k) {
      const rod::Vec3 p(0.0, 0.0, 0.05 + 1e-3 * k + 5e-4 * pass);
      rod::PotentialSample out;
      wall.sample(rod::SampleId{k, 0, 1}, p, radius, out);
      EXPECT_EQ(out.value, 0.0);
    }
  }
  EXPECT_EQ(after_first, n);           // the first pass queried every sample once
  EXPECT_EQ(wall.queries, after_first);  // and no pass after it queried at all
}

}  // namespace
}  // namespace cathlab::nav
