// body — default torso/bones and the per-pose background image (see header).
#include "cathlab/render/body.hpp"

#include <algorithm>
#include <cmath>

namespace cathlab::render {

BodyModel default_body() {
  BodyModel b;
  const double lung_excess = -15.0;  // (0.25 - 1) * water [1/m]
  const double vertebra_excess = 22.0;
  const double rib_excess = 28.0;    // thin cortical shell round marrow
  // lungs: two vertical tubes either side of the mediastinum
  for (double side : {-1.0, 1.0}) {
    std::vector<Eigen::Vector3d> p;
    std::vector<double> r;
    // finely sampled: each segment has one radius, so coarse samples would show as steps
    const int n = 100;  // radius steps of < 1 mm between segments
    for (int k = 0; k <= n; ++k) {
      const double u = static_cast<double>(k) / n;
      p.emplace_back(side * 0.085, -0.005, -0.12 + 0.30 * u);
      r.push_back(0.03 + 0.03 * std::sin(M_PI * (0.15 + 0.85 * u)));  // widest mid-thorax, apex narrow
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
  // ray direction of pixel (x, y) = v0 + x eu + y ev, only its x and y components matter here
  const Eigen::Vector3d v0 = carm.detector_point(0.5, 0.5) - S;
  const Eigen::Vector3d eu = carm.pixel_pitch_m() * carm.image_right();
  const Eigen::Vector3d ev = -carm.pixel_pitch_m() * carm.image_up();
  for (int y = 0; y < H; ++y) {
    const Eigen::Vector3d vr = v0 + y * ev;
    float* row = tau + static_cast<std::ptrdiff_t>(y) * W;
    for (int x = 0; x < W; ++x) {
      const double wx = vr.x() + x * eu.x(), wy = vr.y() + x * eu.y(), wz = vr.z() + x * eu.z();
      const double vx = wx * ia, vy = wy * ib;
      const double A = vx * vx + vy * vy, B = ox * vx + oy * vy, C = ox * ox + oy * oy - 1.0;
      const double disc = B * B - A * C;
      double chord = 0.0;
      if (A > 1e-300 && disc > 0.0) {
        const double sq = std::sqrt(disc);
        const double t0 = std::max((-B - sq) / A, 0.0), t1 = std::min((-B + sq) / A, 1.0);
        if (t1 > t0) chord = (t1 - t0) * std::sqrt(wx * wx + wy * wy + wz * wz);
      }
      row[x] = static_cast<float>(body.water_mu_per_m * chord);
    }
  }
  splat(carm, body.structures, tau);
}

}  // namespace cathlab::render
