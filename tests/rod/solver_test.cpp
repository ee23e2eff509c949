// solver: clamp, load stepping, status on failure, linear constraints (eq. 25), gravity,
// external potential, restarting from a guess.
#include "cathlab/rod/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "scenes.hpp"

namespace cathlab::rod {
namespace {

TEST(Solver, ReferenceStateIsEquilibriumWithoutLoads) {
  RodModel m = test::straight_rod(10, Variant::midpoint);
  RodData d;
  make_data(m, d);
  const Status st = solve(m, d, SolverSettings{});
  EXPECT_TRUE(st.converged);
  EXPECT_EQ(st.iterations, 0);
  EXPECT_EQ(st.energy, 0.0);
}

TEST(Solver, SmallTipForceMatchesLinearBeam) {
  // w = P L^3 / (3 EI) for small P; Euler-Bernoulli elements are exact for a linear cantilever
  for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
    RodModel m = test::straight_rod(8, v);
    RodData d;
    make_data(m, d);
    const double p = 1e-6;
    d.force.back() = Vec3(0, -p, 0);
    const Status st = solve(m, d, SolverSettings{});
    ASSERT_TRUE(st.converged) << variant_name(v);
    EXPECT_NEAR(d.pos.back().y(), -p / 3.0, 1e-5 * p / 3.0) << variant_name(v);
  }
}

TEST(Solver, ClampMovesTheWholeRodRigidly) {
  RodModel m = test::straight_rod(12, Variant::midpoint);
  RodData d;
  make_data(m, d);
  const Mat3 g = expmap(Vec3(0.2, 0.9, -0.4));
  d.clamp_rot = g;
  d.clamp_pos = Vec3(0.1, -0.3, 0.5);
  RodData d2 = d;
  // placed rigidly first, the rod is already in equilibrium
  place_rigidly(m, d);
  const Status st = solve(m, d, SolverSettings{});
  ASSERT_TRUE(st.converged);
  EXPECT_EQ(st.iterations, 0);
  // without placement the clamp motion is ramped by load stepping and still converges
  SolverSettings s;
  s.load_steps = 8;
  const Status st2 = solve(m, d2, s);
  ASSERT_TRUE(st2.converged);
  for (int i = 0; i < m.nnode(); ++i) EXPECT_LT((d2.pos[i] - d.pos[i]).norm(), 1e-9);
  for (int i = 0; i < m.nnode(); ++i) {
    EXPECT_LT((d.pos[i] - (d.clamp_pos + g * m.ref_pos[i])).norm(), 1e-10);
    EXPECT_LT((d.rot[i] - g).norm(), 1e-10);
  }
  EXPECT_LT(st.elastic_energy, 1e-18);
}

TEST(Solver, StartsFromGivenGuessAndKeepsRotationsOrthonormal) {
  RodModel m = test::straight_rod(16, Variant::midpoint);
  RodData d;
  make_data(m, d);
  d.force.back() = Vec3(0, -2.0, 0);
  const Status a = solve(m, d, SolverSettings{});
  ASSERT_TRUE(a.converged);
  // a second solve from the converged state needs no iteration
  const Status b = newton(m, d, SolverSettings{}, 1.0);
  EXPECT_TRUE(b.converged);
  EXPECT_EQ(b.iterations, 0);
  for (const Mat3& r : d.rot) EXPECT_LT((r.transpose() * r - Mat3::Identity()).norm(), 1e-13);
}

TEST(Solver, LinearConstraintsHoldAndCarryTheReaction) {
  // a propped cantilever: tip held at y = 0 by a constraint row, uniform gravity load.
  // Euler-Bernoulli: prop reaction R = 3 q L / 8, exact for cubic elements at small load.
  RodModel m = test::straight_rod(20, Variant::midpoint);
  RodData d;
  make_data(m, d);
  const double q = 1e-5;  // [N/m]
  for (int e = 0; e < m.nelem(); ++e) {
    d.force[e] += Vec3(0, -0.5 * q * m.elem[e].length, 0);
    d.force[e + 1] += Vec3(0, -0.5 * q * m.elem[e].length, 0);
  }
  LinearConstraint c;
  c.node_a = m.nnode() - 1;
  c.coef_a << 0, 1, 0, 0, 0, 0;
  c.value = 0.0;
  d.constraints.push_back(c);
  const Status st = solve(m, d, SolverSettings{});
  ASSERT_TRUE(st.converged);
  EXPECT_NEAR(d.pos.back().y(), 0.0, 1e-14);
  // lambda is the force the constraint applies along -coef: reaction = -lambda
  // loads lumped to nodes (no consistent nodal moments) leave an O(l^2) error: |rel| < (1/n)^2
  EXPECT_NEAR(-d.lambda[0], 3.0 * q / 8.0, 3.0 * q / 8.0 / (20.0 * 20.0));
  // mid-span deflection is below zero and finite
  EXPECT_LT(d.pos[10].y(), 0.0);
}

TEST(Solver, TwoNodeConstraintTiesNodes) {
  // node 10 and the tip keep the same z under a tip force along z
  RodModel m = test::straight_rod(20, Variant::leftlog);
  RodData d;
  make_data(m, d);
  d.force.back() = Vec3(0, 0, 0.5);
  LinearConstraint c;
  c.node_a = 10;
  c.coef_a << 0, 0, 1, 0, 0, 0;
  c.node_b = 20;
  c.coef_b << 0, 0, -1, 0, 0, 0;
  d.constraints.push_back(c);
  const Status st = solve(m, d, SolverSettings{});
  ASSERT_TRUE(st.converged);
  EXPECT_NEAR(d.pos[10].z(), d.pos[20].z(), 1e-12);
  EXPECT_GT(d.pos[20].z(), 0.0);
}

TEST(Solver, BadConstraintIsReportedNotThrown) {
  RodModel m = test::straight_rod(4, Variant::midpoint);
  RodData d;
  make_data(m, d);
  LinearConstraint c;
  c.node_a = 0;  // the clamped node is not free
  c.coef_a << 1, 0, 0, 0, 0, 0;
  d.constraints.push_back(c);
  const Status st = solve(m, d, SolverSettings{});
  EXPECT_FALSE(st.converged);
  ASSERT_NE(st.error, nullptr);
  EXPECT_NE(std::string(st.error).find("constraints"), std::string::npos);
}

TEST(Solver, ImpossibleProblemEndsWithFiniteStatus) {
  // the paper variant cannot carry a tip moment above EI/(2 l) per element (sin t cos t <= 1/2):
  // no equilibrium exists, the solver must stop with finite numbers and converged = false
  RodModel m = test::straight_rod(4, Variant::paper);
  RodData d;
  make_data(m, d);
  d.torque.back() = Vec3(0, 0, 2.0 * 4.0 * 0.5 * 1.2);  // 1.2 x the per-element limit
  SolverSettings s;
  s.max_iterations = 50;
  s.max_cuts = 4;
  const Status st = solve(m, d, s);
  EXPECT_FALSE(st.converged);
  EXPECT_TRUE(std::isfinite(st.residual));
  EXPECT_TRUE(std::isfinite(st.energy));
  EXPECT_LT(st.load_factor, 1.0);
  for (const Vec3& p : d.pos) EXPECT_TRUE(p.allFinite());
}

TEST(Solver, GravityOnCantilever) {
  // small distributed load: tip deflection q L^4 / (8 EI)
  RodModel m = test::straight_rod(16, Variant::midpoint);
  RodData d;
  make_data(m, d);
  const double mass_per_m = m.elem[0].mass_per_m;
  ASSERT_EQ(mass_per_m, 0.0);  // test sections have no density: set one here
  RodModel m2 = m;
  for (auto& e : m2.elem) e.mass_per_m = 1e-6 / 9.81;
  RodData d2;
  make_data(m2, d2);
  d2.gravity = Vec3(0, -9.81, 0);
  const Status st = solve(m2, d2, SolverSettings{});
  ASSERT_TRUE(st.converged);
  // lumped (linear-shape) loads: O(l^2) error, checked as the ratio 16 -> 32 elements
  const double err16 = d2.pos.back().y() + 1e-6 / 8.0;
  RodModel m3 = test::straight_rod(32, Variant::midpoint);
  for (auto& e : m3.elem) e.mass_per_m = 1e-6 / 9.81;
  RodData d3;
  make_data(m3, d3);
  d3.gravity = Vec3(0, -9.81, 0);
  ASSERT_TRUE(solve(m3, d3, SolverSettings{}).converged);
  const double err32 = d3.pos.back().y() + 1e-6 / 8.0;
  EXPECT_LT(std::abs(err16), 1e-6 / 8.0 / (16.0 * 16.0));
  EXPECT_NEAR(err16 / err32, 4.0, 0.2);
}

// a wall at y = -h below the rod: P = k/2 (h + y - r)^2 when y < r - h ... here a half-space
struct Floor : ExternalPotential {
  double level = -0.05, stiffness = 1e4;
  void sample(SampleId, const Vec3& p, double r, PotentialSample& o) const override {
    const double pen = (level + r) - p.y();  // > 0 when the surface of the rod is below the floor
    if (pen <= 0.0) return;
    o.value = 0.5 * stiffness * pen * pen;
    o.gradient = Vec3(0, -stiffness * pen, 0);
    o.hessian(1, 1) = stiffness;
  }
};

TEST(Solver, RodRestsOnAPotentialFloor) {
  RodModel m = test::straight_rod(20, Variant::midpoint);
  RodData d;
  make_data(m, d);
  Floor floor;
  d.potential = &floor;
  d.force.back() = Vec3(0, -1.0, 0);  // would deflect 1/3 without the floor
  SolverSettings s;
  s.load_steps = 4;
  const Status st = solve(m, d, s);
  ASSERT_TRUE(st.converged);
  EXPECT_GT(d.potential_energy, 0.0);
  // penetration of the tip is about P / (k l_contact): small against the free deflection
  EXPECT_GT(d.pos.back().y(), floor.level + m.elem.back().radius - 0.02);
  EXPECT_LT(d.pos.back().y(), floor.level + m.elem.back().radius);
}

// nav's loop shape (tests before the factor, the assembly reused, plain iterations, 30 trials,
// a shift hint) reaches the rod's equilibrium; the converged state's last assembly is kept, so
// gradient and energy are the state's without a final assembly
TEST(Solver, NavLoopShapeReachesTheSameEquilibrium) {
  RodModel m = test::straight_rod(20, Variant::midpoint);
  Floor floor;
  auto run = [&](const SolverSettings& s, int* hint) {
    RodData d;
    make_data(m, d);
    d.potential = &floor;
    d.clamp_rot = expmap(Vec3(0, 0, -0.3));  // turned down into the floor, then relaxed at once
    const Status st = newton(m, d, s, 1.0, hint);
    EXPECT_TRUE(st.converged);
    return std::pair<RodData, Status>(d, st);
  };
  SolverSettings nav;
  nav.test_before_factor = true;
  nav.reuse_assembly = true;
  nav.plain_iterations = 2;
  nav.line_search_trials = 30;
  int hint = 5;
  const auto [dr, sr] = run(SolverSettings{}, nullptr);
  const auto [dn, sn] = run(nav, &hint);
  EXPECT_GT(dn.potential_energy, 0.0);
  EXPECT_GE(hint, 0);
  for (int i = 0; i < m.nnode(); ++i) EXPECT_LT((dn.pos[i] - dr.pos[i]).norm(), 1e-9 * m.length) << i;
  RodData da = dn;
  const double e = assemble(m, da, 1.0, true);
  EXPECT_EQ(e, sn.energy);
  for (int i = 1; i < m.nnode(); ++i) EXPECT_EQ(da.grad[i], dn.grad[i]) << i;
  EXPECT_EQ(residual_max(m, da.grad, 1, m.nnode() - 1), sn.residual);
}

TEST(Solver, FeedingInAtTheInsertionNode) {
  // a 40-element catheter of which the distal 10 elements are in the body; feed in 5 more one
  // node at a time, pushing the clamp along the insertion axis; the active rod stays in
  // equilibrium under a tip load and nothing outside the active range is touched
  RodModel m = test::straight_rod(40, Variant::midpoint);
  RodData d;
  make_data(m, d);
  ASSERT_TRUE(set_first_active(m, d, 30));
  d.force.back() = Vec3(0, -0.01, 0);
  ASSERT_TRUE(solve(m, d, SolverSettings{}).converged);
  const Vec3 outside = d.pos[5];
  for (int k = 1; k <= 5; ++k) {
    ASSERT_TRUE(set_first_active(m, d, 30 - k));
    // the new insertion node sits where the sheath is: push the rod forward by one element
    d.clamp_pos = m.ref_pos[30];
    d.clamp_rot.setIdentity();
    place_rigidly(m, d);  // the paper's placement without contact, then relaxation
    const Status st = solve(m, d, SolverSettings{});
    ASSERT_TRUE(st.converged) << k;
    EXPECT_LT(st.iterations, 5);
  }
  EXPECT_EQ(d.pos[5], outside);
  EXPECT_FALSE(set_first_active(m, d, 40));
  // 15 elements (0.375 m) out of the sheath at x = 0.75: a cantilever, E = P^2 L^3 / (6 EI)
  EXPECT_NEAR(d.pos.back().x(), 0.75 + 0.375, 1e-6);
  const double len = 0.375, p = 0.01;
  EXPECT_NEAR(d.elastic_energy, p * p * len * len * len / 6.0, 1e-3 * p * p * len * len * len / 6.0);
}

}  // namespace
}  // namespace cathlab::rod
