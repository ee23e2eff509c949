// rotation: exp/log inverse pair, coefficient series vs closed forms, orthonormality under
// repeated exact updates.
#include "cathlab/rod/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cathlab::rod {
namespace {

TEST(Rotation, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double scale : {1e-9, 1e-5, 1e-2, 0.5, 1.0, 2.0, 3.0, 3.14}) {
    for (int k = 0; k < 20; ++k) {
      Vec3 w(u(rng), u(rng), u(rng));
      w = scale * w.normalized();
      const Mat3 r = expmap(w);
      EXPECT_LT((r.transpose() * r - Mat3::Identity()).norm(), 1e-14);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
      EXPECT_LT((logmap(r) - w).norm(), 1e-12 * std::max(1.0, 1.0 / (3.1416 - scale))) << scale;
    }
  }
}

TEST(Rotation, CoefficientsContinuousAcrossSeriesSwitch) {
  // the series (t < 1) and closed forms (t >= 1) must agree at the switch to round-off of the
  // closed form there; and the log-Jacobian coefficient likewise at 0.3
  const RodriguesCoeffs a = rodrigues_coeffs(1.0 - 1e-12), b = rodrigues_coeffs(1.0);
  EXPECT_NEAR(a.s, b.s, 1e-12);
  EXPECT_NEAR(a.s1, b.s1, 1e-12);
  EXPECT_NEAR(a.s2, b.s2, 1e-11);
  EXPECT_NEAR(a.b1, b.b1, 1e-12);
  EXPECT_NEAR(a.b2, b.b2, 1e-11);
  EXPECT_NEAR(a.c2, b.c2, 1e-12);
  const LogJacobianCoeffs c = log_jacobian_coeffs(0.3 - 1e-12), d = log_jacobian_coeffs(0.3);
  EXPECT_NEAR(c.k, d.k, 1e-12);
  EXPECT_NEAR(c.k1, d.k1, 1e-9);
  // derivative relations by central differences: s1 = s'/t, s2 = s1'/t, k1 = k'/t
  for (double t : {0.05, 0.7, 1.5, 2.5}) {
    const double h = 1e-5;
    const RodriguesCoeffs p = rodrigues_coeffs(t + h), m = rodrigues_coeffs(t - h), z = rodrigues_coeffs(t);
    EXPECT_NEAR((p.s - m.s) / (2 * h) / t, z.s1, 1e-8);
    EXPECT_NEAR((p.s1 - m.s1) / (2 * h) / t, z.s2, 1e-8);
    EXPECT_NEAR((p.b - m.b) / (2 * h) / t, z.b1, 1e-8);
    EXPECT_NEAR((p.b1 - m.b1) / (2 * h) / t, z.b2, 1e-8);
    EXPECT_NEAR((p.c - m.c) / (2 * h) / t, z.c1, 1e-8);
    EXPECT_NEAR((p.c1 - m.c1) / (2 * h) / t, z.c2, 1e-8);
    const LogJacobianCoeffs kp = log_jacobian_coeffs(t + h), km = log_jacobian_coeffs(t - h),
                            kz = log_jacobian_coeffs(t);
    EXPECT_NEAR((kp.k - km.k) / (2 * h) / t, kz.k1, 1e-7);
  }
}

TEST(Rotation, LeftJacobianInverse) {
  // log(exp(xi) exp(phi)) = phi + J_l^{-1}(phi) xi + O(xi^2)
  const Vec3 phi(0.4, -1.1, 0.7);
  const Mat3 jinv = left_jacobian_inverse(phi);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = Vec3::Unit(k) * h;
    const Vec3 d = (logmap(expmap(e) * expmap(phi)) - logmap(expmap(-e) * expmap(phi))) / (2 * h);
    EXPECT_LT((d - jinv.col(k)).norm(), 1e-8);
  }
}

TEST(Rotation, OrthonormalAfter1e5Updates) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Mat3 m = Mat3::Identity();
  Mat3 exact = Mat3::Identity();  // the same product without the polar correction
  for (int k = 0; k < 100000; ++k) {
    const Vec3 w(u(rng), u(rng), u(rng));
    rotate_left(m, w);
    exact = expmap(w) * exact;
  }
  EXPECT_LT((m.transpose() * m - Mat3::Identity()).norm(), 1e-12);
  EXPECT_NEAR(m.determinant(), 1.0, 1e-12);
  // the correction removes drift only, it does not change the rotation beyond round-off
  EXPECT_LT((m - exact).norm(), 1e-9);
}

}  // namespace
}  // namespace cathlab::rod
