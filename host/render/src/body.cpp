// body — default torso/bones and the per-pose background image (see header).
#include "cathlab/render/body.hpp"

#include <algorithm>
#include <cmath>

namespace cathlab::render {

BodyModel default_body() {
  BodyModel b;
  const double lung_excess = -15.0;  // (0.25 - 1) * water [1/m]
  const double vertebra_excess = 22.0;
  const double rib_excess = 40.0;    // thin cortical shell: denser than the vertebral body average
  // lungs: two vertical tubes either side of the mediastinum
  for (double side : {-1.0, 1.0}) {
    std::vector<Eigen::Vector3d> p;
    std::vector<double> r;
    for (int k = 0; k <= 6; ++k) {
      const double z = -0.12 + 0.05 * k;
      p.emplace_back(side * 0.085, -0.005, z);
      r.push_back(0.045 + 0.012 * std::sin(M_PI * k / 6.0));  // widest mid-thorax
    }
    append_polyline(b.structures, p, r, lung_excess);
  }
  // vertebral bodies: short cylinders along z, 25 mm tall with 6 mm discs, posterior midline
  for (int k = 0; k < 20; ++k) {
    const double z_top = 0.26 - k * 0.031;
    const double radius = 0.014 + 0.0004 * k;  // lumbar bodies are larger
    append_polyline(b.structures, {{0.0, -0.075, z_top - 0.025}, {0.0, -0.075, z_top}}, {radius, radius},
                    vertebra_excess);
  }
  // ribs: from the transverse processes around the torso, falling ~6 cm towards the front
  for (int k = 0; k < 10; ++k) {
    const double z0 = 0.22 - k * 0.03;
    for (double side : {-1.0, 1.0}) {
      std::vector<Eigen::Vector3d> p;
      std::vector<double> r;
      const int n = 14;
      for (int i = 0; i <= n; ++i) {
        // angle from posterior (-pi/2) round the side to anterior (~ +pi/3)
        const double ang = -0.5 * M_PI + (0.5 * M_PI + 1.0) * i / n;
        const double sx = 0.13 * std::cos(ang) * (0.6 + 0.4 * std::min(1.0, (k + 2) / 6.0));
        const double sy = 0.085 * std::sin(ang) - 0.01;
        p.emplace_back(side * (0.02 + sx), sy, z0 - 0.06 * i / n);
        r.push_back(0.0045);
      }
      append_polyline(b.structures, p, r, rib_excess);
    }
  }
  return b;
}

void form_background(const CArm& carm, const BodyModel& body, float* tau) {
  const int W = carm.width(), H = carm.height();
  const Eigen::Vector3d S = carm.source();
  const double ia = 1.0 / body.torso_half_axes_m.x(), ib = 1.0 / body.torso_half_axes_m.y();
  // elliptic cylinder chord in scaled coordinates: |(o + t v)_xy scaled| <= 1
  const double ox = (S.x() - body.torso_centre_m.x()) * ia, oy = (S.y() - body.torso_centre_m.y()) * ib;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const Eigen::Vector3d v = carm.detector_point(x + 0.5, y + 0.5) - S;
      const double vx = v.x() * ia, vy = v.y() * ib;
      const double A = vx * vx + vy * vy, B = ox * vx + oy * vy, C = ox * ox + oy * oy - 1.0;
      const double disc = B * B - A * C;
      double chord = 0.0;
      if (A > 1e-300 && disc > 0.0) {
        const double sq = std::sqrt(disc);
        const double t0 = std::max((-B - sq) / A, 0.0), t1 = std::min((-B + sq) / A, 1.0);
        if (t1 > t0) chord = (t1 - t0) * v.norm();
      }
      tau[static_cast<std::ptrdiff_t>(y) * W + x] = static_cast<float>(body.water_mu_per_m * chord);
    }
  }
  splat(carm, body.structures, tau);
}

}  // namespace cathlab::render
