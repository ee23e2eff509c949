// tubes — the float splatter against the double-precision chord, and the chord against a
// brute-force march along the ray.
#include "cathlab/render/tubes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cathlab::render {
namespace {

// point-membership of a segment: inside the cylinder and between the two mitre planes
bool inside(const TubeSegment& s, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = (s.b - s.a).normalized();
  const Eigen::Vector3d q = x - s.a;
  const double radial2 = q.squaredNorm() - std::pow(q.dot(d), 2);
  return radial2 <= s.radius_m * s.radius_m && s.n0.dot(x - s.a) >= 0.0 && s.n1.dot(x - s.b) <= 0.0;
}

TEST(Tubes, ChordMatchesBruteForceMarch) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n_steps = 200000;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Vector3d> pts = {{0.0, 0.0, 0.0}, {0.01 * u(gen), 0.01 * u(gen), 0.01 + 0.002 * u(gen)},
                                        {0.02 * u(gen), 0.02 * u(gen), 0.02}};
    std::vector<TubeSegment> segs;
    append_polyline(segs, pts, {0.002, 0.002, 0.002}, 1.0);
    const Eigen::Vector3d o(0.0, -0.7, 0.0);
    // aim at a point near the first segment
    const Eigen::Vector3d target = 0.5 * (pts[0] + pts[1]) + Eigen::Vector3d(0.002 * u(gen), 0.0, 0.002 * u(gen));
    const Eigen::Vector3d v = (target - o) * 1.5;
    // march from t = 0.6 to 0.8 (covers |y| < 0.07 m around the segment)
    const double t0 = 0.6, t1 = 0.8, dt = (t1 - t0) / n_steps;
    for (const TubeSegment& s : segs) {
      int hits = 0;
      for (int k = 0; k < n_steps; ++k) hits += inside(s, o + (t0 + (k + 0.5) * dt) * v) ? 1 : 0;
      const double march = hits * dt * v.norm();
      // the march can be off by one step at each of the (at most) two ends
      EXPECT_NEAR(chord_length(s, o, v), march, 2.0 * dt * v.norm()) << "trial " << trial;
    }
  }
}

TEST(Tubes, NeighbouringSegmentsNeitherOverlapNorLeaveGaps) {
  // a bent polyline seen broadside: the chord sum equals the march through the union
  std::vector<Eigen::Vector3d> pts = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.01}, {0.004, 0.0, 0.02}, {0.012, 0.0, 0.027}};
  std::vector<TubeSegment> segs;
  append_polyline(segs, pts, {0.0015, 0.0015, 0.0015, 0.0015}, 1.0);
  const Eigen::Vector3d o(0.0, -0.7, 0.0);
  for (double z = 0.0; z <= 0.03; z += 0.0005) {
    for (double x = -0.002; x <= 0.014; x += 0.0005) {
      const Eigen::Vector3d v = Eigen::Vector3d(x, 0.7, z) * 1.4;  // ray through (x, 0, z)
      double sum = 0.0;
      for (const auto& s : segs) sum += chord_length(s, o, v);
      // union membership: inside any segment; count steps inside more than one as overlap
      const int n = 20000;
      const double t0 = (0.7 - 0.004) / 0.98, t1 = (0.7 + 0.004) / 0.98;
      const double dt = (t1 - t0) / n;
      int in_union = 0;
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d p = o + (t0 + (k + 0.5) * dt) * v;
        bool any = false;
        for (const auto& s : segs) any = any || inside(s, p);
        in_union += any ? 1 : 0;
      }
      EXPECT_NEAR(sum, in_union * dt * v.norm(), 4.0 * dt * v.norm() + 1e-7) << x << " " << z;
    }
  }
}

TEST(Tubes, SplatMatchesChordPerPixel) {
  CArmPose pose;
  pose.lao_rad = 0.3;
  pose.cranial_rad = -0.2;
  pose.field_m = 0.06;
  const CArm carm(pose, 96, 96);
  std::vector<TubeSegment> segs;
  // a vertical catheter (the case a straight rod seen AP produces), and a bent vessel
  append_polyline(segs, {{0.003, 0.0, -0.02}, {0.003, 0.0, -0.015}, {0.003, 0.0, -0.01}, {0.003, 0.0, -0.005}},
                  {0.0008, 0.0008, 0.0008, 0.0008}, 600.0);
  append_polyline(segs, {{-0.01, 0.0, 0.0}, {0.0, 0.002, 0.008}, {0.012, -0.002, 0.012}}, {0.004, 0.0035, 0.003}, 40.0);
  std::vector<float> tau(96 * 96, 0.0f);
  splat(carm, segs, tau.data());
  double worst = 0.0;
  for (int y = 0; y < 96; ++y) {
    for (int x = 0; x < 96; ++x) {
      const Eigen::Vector3d v = carm.detector_point(x + 0.5, y + 0.5) - carm.source();
      double ref = 0.0;
      for (const auto& s : segs) ref += s.mu_per_m * chord_length(s, carm.source(), v);
      worst = std::max(worst, std::abs(ref - tau[y * 96 + x]));
    }
  }
  // float arithmetic: t values near 0.75 carry ~1e-7 relative error, so chords ~0.1 um;
  // 600/m * 1e-6 m allows a margin far below one display grey level (~0.02 in tau)
  EXPECT_LT(worst, 1e-3);
}

}  // namespace
}  // namespace cathlab::render
