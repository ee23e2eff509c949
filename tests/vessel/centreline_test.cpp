// centreline tests: interpolation, C1 continuity, arc length.
#include "cathlab/vessel/centreline.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace cathlab::vessel {
namespace {

std::vector<Eigen::Vector3d> circle_points(double rc, double sweep, int n) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double t = sweep * i / (n - 1);
    p.emplace_back(rc * std::cos(t), rc * std::sin(t), 0.0);
  }
  return p;
}

TEST(Centreline, InterpolatesControlPointsAndRadii) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {0.01, 0.002, 0}, {0.02, -0.001, 0.003}, {0.03, 0, 0.001}};
  const std::vector<double> r = {0.002, 0.0025, 0.0018, 0.002};
  const Centreline cl = Centreline::fit(p, r);
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (i > 0) s += (p[i] - p[i - 1]).norm();
    EXPECT_LT((cl.position(s) - p[i]).norm(), 1e-15) << i;
    EXPECT_NEAR(cl.radius(s), r[i], 1e-16) << i;
  }
  EXPECT_NEAR(cl.s_end(), s, 1e-15);
}

TEST(Centreline, FirstDerivativeContinuousAtKnots) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {0.01, 0.004, 0}, {0.018, -0.002, 0.003}, {0.03, 0, 0.001},
                                          {0.035, 0.006, 0}};
  const std::vector<double> r(p.size(), 0.001);
  const Centreline cl = Centreline::fit(p, r);
  for (int k = 0; k + 1 < cl.segment_count(); ++k) {
    const double s = cl.segment(k + 1).s0;
    const CurvePoint left = cl.eval_segment(k, s), right = cl.eval_segment(k + 1, s);
    EXPECT_LT((left.c - right.c).norm(), 1e-15);
    EXPECT_LT((left.dc - right.dc).norm(), 1e-13);
    EXPECT_NEAR(left.dr, right.dr, 1e-13);
  }
}

TEST(Centreline, EndTangentsAreHonoured) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {0.01, 0, 0}};
  const std::vector<double> r = {0.001, 0.001};
  const Centreline cl = Centreline::fit(p, r, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0));
  EXPECT_LT((cl.eval(0).dc - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((cl.eval(cl.s_end()).dc - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
}

TEST(Centreline, ArcLengthOfStraightLineAndCircle) {
  const Centreline line = Centreline::fit({{0, 0, 0}, {0.1, 0, 0}, {0.25, 0, 0}}, {0.01, 0.01, 0.01});
  EXPECT_NEAR(line.arc_length_total(), 0.25, 1e-14);
  // a quarter circle through 13 points: the spline's length differs from the circle's by the
  // interpolation error, measured here as the largest radial deviation of dense samples
  const double rc = 0.05;
  const Centreline arc = Centreline::fit(circle_points(rc, std::numbers::pi / 2, 13), std::vector<double>(13, 0.005));
  double dev = 0;
  for (int i = 0; i <= 2000; ++i) dev = std::max(dev, std::abs(arc.position(arc.s_end() * i / 2000).norm() - rc));
  EXPECT_LT(dev, 1e-5 * rc);
  EXPECT_NEAR(arc.arc_length_total(), rc * std::numbers::pi / 2, 4 * dev * std::numbers::pi / 2 + 1e-12);
  // inverse
  for (double l : {0.0, 0.01, 0.037, arc.arc_length_total()})
    EXPECT_NEAR(arc.arc_length(arc.param_at_arc_length(l)), l, 1e-12);
}

}  // namespace
}  // namespace cathlab::vessel
