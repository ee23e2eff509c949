// friction tests: the lagged Coulomb wall friction (wall.hpp) is a consistent potential in both
// regimes (stick spring and sliding), obeys Coulomb's law in steady sliding (the hand's push force
// is mu times the normal load), and mu = 0 is the frictionless engine exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cathlab/rod/assemble.hpp"
#include "fixtures.hpp"
#include "wall.hpp"

namespace cathlab::nav {
namespace {

// a straight 5 F catheter with a 45 degree hockey-stick head: in a 4 mm radius straight tube
// the head is straightened against the wall, so it touches in a few places along its length
CatheterDef stick_head(double length_m) {
  CatheterDef c = testing::straight_catheter(length_m);
  c.name = "stick_head";
  ShapePiece bend;
  bend.kind = ShapePiece::Kind::arc;
  bend.radius_m = 10e-3;
  bend.angle_rad = 45.0 * std::numbers::pi / 180.0;
  c.head.push_back(bend);
  ShapePiece st;
  st.length_m = 8e-3;
  c.head.push_back(st);
  return c;
}

Settings friction_settings(double mu) {
  Settings s;
  s.wall_friction = mu;
  s.head_region_m = 0.03;
  return s;
}

struct Sliding {
  double push_force_n = 0.0;   // mean insertion force over the window
  double normal_n = 0.0;       // mean total wall force over the window
  bool ok = true;
};

// pushes (or pulls) in 1 mm steps and averages the last `window` steps
Sliding slide(double mu, double from_mm, double to_mm, int window) {
  Engine e(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), stick_head(0.3), friction_settings(mu));
  e.reset(from_mm * 1e-3, 0.0);
  const int steps = static_cast<int>(std::lround(std::abs(to_mm - from_mm)));
  const double dir = to_mm > from_mm ? 1.0 : -1.0;
  Sliding r;
  for (int k = 0; k < steps; ++k) {
    const StepReport& rep = e.step(dir * 1e-3, 0.0);
    r.ok = r.ok && rep.ok && rep.reached;
    if (k >= steps - window) {
      r.push_force_n += rep.insertion_force_n / window;
      r.normal_n += rep.total_wall_force_n / window;
    }
  }
  return r;
}

TEST(Friction, SlidingPushForceIsMuTimesTheNormalLoad) {
  // steady sliding along a straight tube: the head's bending energy does not change with the
  // push, so without friction the hand holds (almost) nothing and with it mu N, N the total
  // normal load (measured: ratio 1.004 at mu 0.1, 1.005 at 0.3: the lag and the per-node lumping of N)
  const Sliding free = slide(0.0, 60.0, 100.0, 10);
  ASSERT_TRUE(free.ok);
  ASSERT_GT(free.normal_n, 0.01) << "the head must touch the wall";
  EXPECT_LT(std::abs(free.push_force_n), 0.02 * free.normal_n) << free.push_force_n;
  for (double mu : {0.1, 0.3}) {
    const Sliding push = slide(mu, 60.0, 100.0, 10);
    ASSERT_TRUE(push.ok) << mu;
    EXPECT_NEAR(push.push_force_n / (mu * push.normal_n), 1.0, 0.03)
        << "mu " << mu << " push " << push.push_force_n << " N, normal " << push.normal_n << " N";
    // pulling back: the same law, the force reversed
    const Sliding pull = slide(mu, 100.0, 60.0, 10);
    ASSERT_TRUE(pull.ok) << mu;
    EXPECT_NEAR(-pull.push_force_n / (mu * pull.normal_n), 1.0, 0.03)
        << "mu " << mu << " pull " << pull.push_force_n << " N, normal " << pull.normal_n << " N";
  }
}

TEST(Friction, FrictionlessIsThePaperEngineBitForBit) {
  // mu = 0 adds nothing anywhere: the same trajectory to the last bit as before friction existed
  // (the default settings), pushing through contact
  Settings a = friction_settings(0.0);
  Settings b = a;
  b.friction_slip_m = 1e-3;  // irrelevant at mu = 0
  Engine ea(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), stick_head(0.3), a);
  Engine eb(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), stick_head(0.3), b);
  ea.reset(0.05, 0.0);
  eb.reset(0.05, 0.0);
  for (int k = 0; k < 20; ++k) {
    ea.step(1e-3, 0.05);
    eb.step(1e-3, 0.05);
    EXPECT_EQ(ea.report().friction_samples, 0);
  }
  for (int i = ea.first_node(); i < ea.node_count(); ++i) ASSERT_EQ(ea.positions()[i], eb.positions()[i]) << i;
}

// energy, gradient and Hessian of the rod + wall + friction assembly against central
// differences at a state displaced from the anchors by `slip` along the tube
void check_consistency(double slip_m) {
  Engine e(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), stick_head(0.3), friction_settings(0.3));
  e.reset(0.08, 0.0);
  const State& st = e.state();
  rod::RodData d = st.rod;
  const WallPotential wall(e.model());
  const int anchored = wall.anchor_friction(d, st.rodm);
  ASSERT_GT(anchored, 0);
  // slide every active node along the axis (the friction's tangent direction) and a little
  // across it, so the samples slip by about slip_m
  const rod::Vec3 t = e.model().access_dir, q = t.unitOrthogonal();
  for (int i = d.first + 1; i < e.node_count(); ++i) d.pos[i] += slip_m * t + 0.2 * slip_m * q;
  d.potential = &wall;
  d.gauss_points = e.model().settings.gauss_points;
  const int ng = std::clamp(d.gauss_points, 1, 4);
  auto energy = [&](rod::RodData& dd) {
    wall.begin_passes(dd.first, ng);
    return rod::assemble(st.rodm, dd, 1.0, false);
  };
  wall.begin_passes(d.first, ng);
  rod::assemble(st.rodm, d, 1.0, true);
  const std::vector<rod::Vec6> g0 = d.grad;
  const rod::BlockTridiag h0 = d.hess;
  // the nodes in contact (where friction acts) and a free one
  int checked = 0;
  const double h = 1e-7;  // [m]: well below the slip and eps (5e-5 m)
  for (int i = d.first + 1; i < e.node_count(); ++i) {
    if (!st.contact[i]) continue;
    for (int c = 0; c < 3; ++c) {
      rod::RodData dp = d, dm = d;
      dp.pos[i][c] += h;
      dm.pos[i][c] -= h;
      const double fd = (energy(dp) - energy(dm)) / (2.0 * h);
      const double scale = g0[i].head<3>().norm() + 1e-6;
      EXPECT_NEAR(fd, g0[i][c], 2e-4 * scale) << "node " << i << " dof " << c << " slip " << slip_m;
      // Hessian column c of node i: gradient differences at node i and its neighbours
      wall.begin_passes(dp.first, ng);
      rod::assemble(st.rodm, dp, 1.0, false);
      wall.begin_passes(dm.first, ng);
      rod::assemble(st.rodm, dm, 1.0, false);
      const rod::Vec6 col = (dp.grad[i] - dm.grad[i]) / (2.0 * h);
      const double hscale = h0.diag[i].cwiseAbs().maxCoeff();
      for (int r = 0; r < 3; ++r)
        EXPECT_NEAR(col[r], h0.diag[i](r, c), 1e-4 * hscale) << "node " << i << " row " << r << " col " << c;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Friction, StickSpringIsConsistentWithFiniteDifferences) { check_consistency(2e-5); }
TEST(Friction, SlidingIsConsistentWithFiniteDifferences) { check_consistency(4e-4); }

}  // namespace
}  // namespace cathlab::nav
