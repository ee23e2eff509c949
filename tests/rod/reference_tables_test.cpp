// the reference tables in tests/data/accuracy, recomputed from their closed forms: a table that
// drifted from its source (a typo, a wrong column) would otherwise move every accuracy verdict.
//
// Elliptic integrals: std::comp_ellint_1/2(p) = K(p), E(p), std::ellint_1/2(p, φ) = F(φ, p),
// E(φ, p), all with the modulus p (not the parameter p²).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scenes.hpp"

namespace cathlab::rod {
namespace {

constexpr double kPi = std::numbers::pi;
// the tables print 8 decimals (10 for the arc); the elliptic tables were computed to about 1e-8
// relative (their last digit differs from libstdc++'s integrals by up to 3e-8 at k ≈ 15)
constexpr double kTableDigits = 6e-9;
double table_tol(double v) { return kTableDigits + 1e-8 * std::abs(v); }

// Cantilever, dead tip force ⟂ the clamp axis (Bisshopp & Drucker 1945). θ(s) from the axis,
// θ0 at the tip; EI θ'² / 2 = P (sin θ0 − sin θ). With 1 + sin θ = 2p² sin²φ, p² = (1 + sin θ0)/2:
//   √k = K(p) − F(φ1, p),  sin φ1 = 1 / (p √2)
//   x_tip / L = √(2 sin θ0 / k),  w / L = 1 − 2 (E(p) − E(φ1, p)) / √k
struct TipForce {
  double k, x_over_l, w_over_l;
};
TipForce tip_force_at_rotation(double theta0) {
  const double p = std::sqrt((1.0 + std::sin(theta0)) / 2.0);
  const double phi1 = std::asin(1.0 / (p * std::sqrt(2.0)));
  const double sqrt_k = std::comp_ellint_1(p) - std::ellint_1(p, phi1);
  const double k = sqrt_k * sqrt_k;
  return {k, std::sqrt(2.0 * std::sin(theta0) / k), 1.0 - 2.0 * (std::comp_ellint_2(p) - std::ellint_2(p, phi1)) / sqrt_k};
}

TEST(ReferenceTables, TipForceRowsAreTheEllipticSolution) {
  const auto rows = test::read_csv("cantilever_tip_force.csv");
  ASSERT_EQ(rows.size(), 12u);
  for (const auto& r : rows) {
    // columns: k, u/L, w/L, tip rotation [rad], [deg], x_tip/L; the table is indexed by k, the
    // closed form by θ0: solve k(θ0) = k by bisection (k grows monotonically with θ0)
    double lo = 1e-9;
    double hi = kPi / 2 - 1e-12;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (tip_force_at_rotation(mid).k < r[0] ? lo : hi) = mid;
    }
    const double theta0 = 0.5 * (lo + hi);
    const TipForce e = tip_force_at_rotation(theta0);
    EXPECT_NEAR(r[3], theta0, kTableDigits) << "k = " << r[0];
    EXPECT_NEAR(r[4], theta0 * 180.0 / kPi, 1e-6) << "k = " << r[0];
    EXPECT_NEAR(r[5], e.x_over_l, kTableDigits) << "k = " << r[0];
    EXPECT_NEAR(r[1], 1.0 - e.x_over_l, kTableDigits) << "k = " << r[0];
    EXPECT_NEAR(r[2], e.w_over_l, kTableDigits) << "k = " << r[0];
  }
}

// Pure bending: an arc of curvature θ / L, x = sin θ / θ, y = (1 − cos θ) / θ (times L)
TEST(ReferenceTables, TipMomentRowsAreCircularArcs) {
  const auto rows = test::read_csv("cantilever_tip_moment.csv");
  ASSERT_EQ(rows.size(), 6u);
  const double labels[] = {kPi / 8, kPi / 4, kPi / 2, kPi, 1.5 * kPi, 2 * kPi};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];  // label (not a number), θ, x/L, y/L, u/L, tip rotation
    const double th = r[1];
    EXPECT_NEAR(th, labels[i], 1e-10);
    EXPECT_NEAR(r[2], std::sin(th) / th, 1e-10) << "theta " << th;
    EXPECT_NEAR(r[3], (1.0 - std::cos(th)) / th, 1e-10) << "theta " << th;
    EXPECT_NEAR(r[4], 1.0 - std::sin(th) / th, 1e-10) << "theta " << th;
    EXPECT_NEAR(r[5], th, 1e-10) << "theta " << th;
  }
}

// Clamped-free column, dead axial load, tip rotation α (Timoshenko & Gere §2.7), p = sin(α/2):
//   √k = K(p),  P / P_cr = (2 K(p) / π)²,  w / L = 2p / K(p),  u / L = 2 − 2 E(p) / K(p)
TEST(ReferenceTables, EulerColumnRowsAreTheEllipticSolution) {
  const auto rows = test::read_csv("euler_column_postbuckling.csv");
  ASSERT_EQ(rows.size(), 12u);
  for (const auto& r : rows) {
    const double alpha = r[1];
    EXPECT_NEAR(alpha, r[0] * kPi / 180.0, kTableDigits);
    const double p = std::sin(alpha / 2.0);
    const double kk = std::comp_ellint_1(p);
    EXPECT_NEAR(r[2], std::pow(2.0 * kk / kPi, 2), table_tol(r[2])) << "alpha " << r[0] << " deg";
    EXPECT_NEAR(r[3], kk * kk, table_tol(r[3])) << "alpha " << r[0] << " deg";
    EXPECT_NEAR(r[4], 2.0 * p / kk, table_tol(r[4])) << "alpha " << r[0] << " deg";
    EXPECT_NEAR(r[5], 2.0 - 2.0 * std::comp_ellint_2(p) / kk, table_tol(r[5])) << "alpha " << r[0] << " deg";
  }
}

TEST(ReferenceTables, AMissingTableIsAnErrorNamingIt) {
  try {
    test::read_csv("no_such_table.csv");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_table.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cathlab::rod
