// friction tests: the lagged Coulomb wall friction (wall.hpp) is a consistent potential in both
// regimes (stick spring and sliding), in positions and in the section's rotation; it obeys
// Coulomb's law in steady sliding (the hand's push force is mu N, its twisting torque mu N R),
// and mu = 0 is the frictionless engine exactly.
#include <gtest/gtest.h>

#include <cmath>

#include "cathlab/rod/assemble.hpp"
#include "fixtures.hpp"
#include "wall.hpp"

namespace cathlab::nav {
namespace {

// a straight 5 F catheter with a 45 degree hockey-stick head: in a 4 mm radius straight tube
// the head is straightened against the wall, so it touches in a few places along its length
CatheterDef stick_head(double length_m) { return testing::angled_head(length_m, "stick_head", 10e-3, 45.0, 8e-3); }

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

struct Twisting {
  double torque_nm = 0.0;  // insertion torque after the turn
  double normal_n = 0.0;   // total wall force then
  bool ok = true;
};

// the hockey-stick head in the straight tube (its contacts on the wall), then the hub turned
// by `turn` in 0.1 rad steps
Twisting twist_in_tube(double mu, double turn) {
  Engine e(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), stick_head(0.3), friction_settings(mu));
  e.reset(0.08, 0.0);
  Twisting r;
  const int steps = static_cast<int>(std::lround(turn / 0.1));
  for (int k = 0; k < steps; ++k) {
    const StepReport& rep = e.step(0.0, 0.1);
    r.ok = r.ok && rep.ok && rep.reached;
  }
  r.torque_nm = e.report().insertion_torque_nm;
  r.normal_n = e.report().total_wall_force_n;
  return r;
}

TEST(Friction, TwistingTorqueIsMuTimesTheNormalLoadAtTheWallRadius) {
  // turning the hub sweeps the bent head round the tube: its contacts slide round the wall,
  // so the friction is mu N along the circumference at the wall radius R (4 mm) from the axis,
  // and the hub holds mu N R about the axis (the normal forces point at the axis: no moment).
  // This needs the section's rotation in the slip: the surface at the contact moves by the
  // centreline's sweep (R - r) dphi plus the section's own turn r dphi. Measured: 0.9974 at
  // mu 0.1 and 0.3; without the section's turn in the slip the friction would act at R - r,
  // 0.79 of this.
  const double wall_r = 0.004;
  const Twisting free = twist_in_tube(0.0, 2.0);
  ASSERT_TRUE(free.ok);
  ASSERT_GT(free.normal_n, 0.01) << "the head must touch the wall";
  EXPECT_LT(std::abs(free.torque_nm), 0.01 * wall_r * free.normal_n) << free.torque_nm;
  for (double mu : {0.1, 0.3}) {
    const Twisting tw = twist_in_tube(mu, 2.0);
    ASSERT_TRUE(tw.ok) << mu;
    EXPECT_NEAR(tw.torque_nm / (mu * wall_r * tw.normal_n), 1.0, 0.02)
        << "mu " << mu << " torque " << tw.torque_nm << " N m, normal " << tw.normal_n << " N";
  }
}

TEST(Friction, AZonesCoefficientActsWhereThatZoneTouches) {
  // the head touches, the shaft does not: friction on the shaft's zone alone costs nothing, on
  // the head's zone alone the same as everywhere
  auto zoned = [](double head_mu, double shaft_mu) {
    CatheterDef c = stick_head(0.3);
    MaterialZone head = c.zones[0];
    head.name = "head";
    head.length_m = 0.05;  // the 8 + 7.9 mm head and 34 mm of shaft behind it
    head.wall_friction = head_mu;
    c.zones[0].wall_friction = shaft_mu;
    c.zones.insert(c.zones.begin(), head);
    return c;
  };
  auto push_force = [](const CatheterDef& c, double settings_mu) {
    Engine e(testing::scene(vessel::straight_tube_scene(0.25, 0.004)), c, friction_settings(settings_mu));
    e.reset(0.06, 0.0);
    double f = 0.0, n = 0.0;
    for (int k = 0; k < 40; ++k) {
      const StepReport& r = e.step(1e-3, 0.0);
      if (k >= 30) {
        f += r.insertion_force_n / 10.0;
        n += r.total_wall_force_n / 10.0;
      }
    }
    return std::pair{f, n};
  };
  const auto [f_all, n_all] = push_force(stick_head(0.3), 0.3);
  const auto [f_head, n_head] = push_force(zoned(0.3, 0.0), 0.0);
  const auto [f_shaft, n_shaft] = push_force(zoned(0.0, 0.3), 0.0);
  const auto [f_default, n_default] = push_force(zoned(-1.0, 0.0), 0.3);  // head unset: the settings' 0.3
  EXPECT_NEAR(f_head, f_all, 0.01 * f_all) << n_head << " " << n_all;
  EXPECT_NEAR(f_default, f_all, 0.01 * f_all) << n_default;
  EXPECT_LT(std::abs(f_shaft), 0.01 * f_all) << f_shaft;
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
  // and turn them about it by as much again at the surface (the section's rotation slips too)
  const rod::Vec3 t = e.model().access_dir, q = t.unitOrthogonal();
  const double turn = slip_m / e.model().rod.elem.back().radius;
  for (int i = d.first + 1; i < e.node_count(); ++i) {
    d.pos[i] += slip_m * t + 0.2 * slip_m * q;
    rod::rotate_left(d.rot[i], turn * t);
    d.spin[i] += turn * t;
  }
  d.potential = &wall;
  d.gauss_points = e.model().settings.gauss_points;
  auto energy = [&](rod::RodData& dd) {
    return rod::assemble(st.rodm, dd, 1.0, false);
  };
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
      rod::assemble(st.rodm, dp, 1.0, false);
      rod::assemble(st.rodm, dm, 1.0, false);
      const rod::Vec6 col = (dp.grad[i] - dm.grad[i]) / (2.0 * h);
      const double hscale = h0.diag[i].cwiseAbs().maxCoeff();
      for (int r = 0; r < 3; ++r)
        EXPECT_NEAR(col[r], h0.diag[i](r, c), 1e-4 * hscale) << "node " << i << " row " << r << " col " << c;
    }
    // rotation DOFs: the increment the Newton step applies (rotate_left and spin += it)
    for (int c = 0; c < 3; ++c) {
      const double hr = 1e-6;  // [rad]: r hr ~ 1e-9 m of surface slip
      rod::RodData dp = d, dm = d;
      rod::rotate_left(dp.rot[i], hr * rod::Vec3::Unit(c));
      dp.spin[i] += hr * rod::Vec3::Unit(c);
      rod::rotate_left(dm.rot[i], -hr * rod::Vec3::Unit(c));
      dm.spin[i] -= hr * rod::Vec3::Unit(c);
      const double fd = (energy(dp) - energy(dm)) / (2.0 * hr);
      const double scale = g0[i].tail<3>().norm() + 1e-9;
      EXPECT_NEAR(fd, g0[i][3 + c], 2e-4 * scale) << "node " << i << " rot dof " << c << " slip " << slip_m;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
  // the friction's spin terms in the matrix: the rotation rows of the diagonal block against
  // gradient differences in the spin alone (the rod's own rotation Hessian is checked in
  // tests/rod; here the part that depends on spin only)
  for (int i = d.first + 1; i < e.node_count(); ++i) {
    if (!st.contact[i]) continue;
    for (int c = 0; c < 3; ++c) {
      const double hs = 1e-5;  // [rad]: 8 nm of surface slip (1e-7 was rounding-limited: 1.4e-4 off)
      rod::RodData dp = d, dm = d;
      dp.spin[i] += hs * rod::Vec3::Unit(c);
      dm.spin[i] -= hs * rod::Vec3::Unit(c);
      rod::assemble(st.rodm, dp, 1.0, false);
      rod::assemble(st.rodm, dm, 1.0, false);
      const rod::Vec6 col = (dp.grad[i] - dm.grad[i]) / (2.0 * hs);
      // column 3 + c of the assembled diagonal block minus the elastic part, which does not
      // depend on spin: the friction's (p, spin) and (spin, spin) blocks
      rod::RodData de = d;
      de.potential = nullptr;
      rod::assemble(st.rodm, de, 1.0, true);
      const rod::Vec6 fric = h0.diag[i].col(3 + c) - de.hess.diag[i].col(3 + c);
      // the wall's own (position-only) terms are zero in these columns
      const double sc = fric.cwiseAbs().maxCoeff() + 1e-12;
      for (int r = 0; r < 6; ++r) EXPECT_NEAR(col[r], fric[r], 1e-4 * sc) << "node " << i << " row " << r << " spin col " << c;
    }
    break;  // one contact node is enough for the matrix
  }
}

TEST(Friction, StickSpringIsConsistentWithFiniteDifferences) { check_consistency(2e-5); }
TEST(Friction, SlidingIsConsistentWithFiniteDifferences) { check_consistency(4e-4); }

}  // namespace
}  // namespace cathlab::nav
