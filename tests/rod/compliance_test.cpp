// compliance (Appendix B): eq. 51's composition over a chain equals static condensation of the
// assembled stiffness, for curved references and deformed states; and the straight cantilever
// has the textbook compliance.
#include "cathlab/rod/compliance.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cathlab/rod/solver.hpp"
#include "scenes.hpp"

namespace cathlab::rod {
namespace {

TEST(Compliance, StraightCantileverMatchesBeamFormulas) {
  // L = 1, EI = 1: dy/dFy = L^3/(3EI), dthz/dMz = L/EI, dy/dMz = L^2/(2EI), dx/dFx = L/EA,
  // dthx/dMx = L/GJ. Euler-Bernoulli elements are exact for these.
  for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
    RodModel m = test::straight_rod(10, v, 1.0, 1.0, 4e6);
    RodData d;
    make_data(m, d);
    const Mat6 c = span_compliance(m, d, 0, 10);
    const double ea = m.elem[0].ea, gj = m.elem[0].gj;
    EXPECT_NEAR(c(1, 1), 1.0 / 3.0, 1e-12) << variant_name(v);
    EXPECT_NEAR(c(5, 5), 1.0, 1e-12);
    EXPECT_NEAR(c(1, 5), 0.5, 1e-12);
    EXPECT_NEAR(c(0, 0), 1.0 / ea, 1e-12 / ea);
    EXPECT_NEAR(c(3, 3), 1.0 / gj, 1e-12);
    EXPECT_LT((c - c.transpose()).norm(), 1e-12);
  }
}

TEST(Compliance, CompositionEqualsCondensationOnCurvedDeformedChains) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // a preformed curve: straight shaft, then a 3D arc (a pigtail-like head), varying sections
  std::vector<Vec3> q;
  for (int i = 0; i <= 5; ++i) q.emplace_back(0.02 * i, 0.0, 0.0);
  for (int i = 1; i <= 15; ++i) {
    const double th = 0.25 * i;
    q.emplace_back(0.1 + 0.05 * std::sin(th), 0.05 * (1 - std::cos(th)), 0.004 * i);
  }
  std::vector<Section> secs(q.size() - 1);
  for (int e = 0; e < static_cast<int>(secs.size()); ++e) {
    secs[e] = test::section_for(e < 5 ? 2e-3 : 5e-4, 0.3, 1e5);
  }
  for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
    RodModel m;
    ASSERT_EQ(build_model(m, q, secs, v), "");
    RodData d;
    make_data(m, d);
    // deform: a tip load plus random rotations of the nodes (not an equilibrium: the rule is
    // algebraic and holds at any configuration)
    d.force.back() = Vec3(0.0, -0.01, 0.02);
    ASSERT_TRUE(solve(m, d, SolverSettings{}).converged);
    for (int i = 1; i < m.nnode(); ++i) d.rot[i] = expmap(0.2 * Vec3(u(rng), u(rng), u(rng))) * d.rot[i];
    for (const auto& [a, b] : {std::pair{0, 20}, std::pair{3, 17}, std::pair{8, 9}}) {
      const Mat6 c = span_compliance(m, d, a, b);
      const Mat6 ref = span_compliance_condensed(m, d, a, b);
      ASSERT_GT(ref.norm(), 0.0);
      EXPECT_LT((c - ref).norm(), 1e-9 * ref.norm()) << variant_name(v) << " span " << a << ".." << b;
    }
  }
}

}  // namespace
}  // namespace cathlab::rod
