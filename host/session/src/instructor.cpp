#include "cathlab/session/instructor.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cathlab::session {

ViewBasis view_basis(const InstructorView& v) {
  // toward the viewer: anterior (+y in render's W) rotated about z by the azimuth, tilted up
  const double ca = std::cos(v.azimuth_rad), sa = std::sin(v.azimuth_rad);
  const double ce = std::cos(v.elevation_rad), se = std::sin(v.elevation_rad);
  ViewBasis b;
  b.toward = Eigen::Vector3d(sa * ce, ca * ce, se);
  // patient's left on the image right when seen from the front, as on the fluoroscope
  b.right = Eigen::Vector3d(ca, -sa, 0.0);
  b.up = b.toward.cross(b.right).normalized() * -1.0;
  if (b.up.z() < 0) b.up = -b.up;
  return b;
}

Eigen::Vector2d project(const InstructorView& v, int width, int height, const Eigen::Vector3d& p_W) {
  const ViewBasis b = view_basis(v);
  const double s = height / v.field_m;
  const Eigen::Vector3d d = p_W - v.centre_m;
  return {0.5 * width + s * d.dot(b.right), 0.5 * height - s * d.dot(b.up)};
}

namespace {

void disc(render::Image& img, double cx, double cy, double r, const render::Rgba& c, double alpha) {
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - r))), x1 = std::min(img.width - 1, static_cast<int>(std::ceil(cx + r)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - r))), y1 = std::min(img.height - 1, static_cast<int>(std::ceil(cy + r)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      if (dx * dx + dy * dy > r * r) continue;
      std::uint8_t* p = img.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(p[0] + alpha * (c.r - p[0]));
      p[1] = static_cast<std::uint8_t>(p[1] + alpha * (c.g - p[1]));
      p[2] = static_cast<std::uint8_t>(p[2] + alpha * (c.b - p[2]));
      p[3] = 255;
    }
  }
}

}  // namespace

void draw_instructor(render::Image& img, int width, int height, const render::Anatomy& anatomy,
                     const render::CatheterPose* catheter, const InstructorView& v) {
  img.resize(width, height);
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
    img.rgba[i] = 24;
    img.rgba[i + 1] = 28;
    img.rgba[i + 2] = 36;
    img.rgba[i + 3] = 255;
  }
  const ViewBasis b = view_basis(v);
  const double s = height / v.field_m;
  // vessel discs, far to near, shaded by depth
  struct Disc {
    double depth, x, y, r;
  };
  std::vector<Disc> discs;
  for (const auto& ves : anatomy.vessels) {
    for (std::size_t k = 0; k < ves.centreline_m.size(); ++k) {
      const Eigen::Vector2d px = project(v, width, height, ves.centreline_m[k]);
      discs.push_back({(ves.centreline_m[k] - v.centre_m).dot(b.toward), px.x(), px.y(), std::max(1.0, s * ves.radius_m[k])});
    }
  }
  std::sort(discs.begin(), discs.end(), [](const Disc& a, const Disc& c) { return a.depth < c.depth; });
  double dmin = 0, dmax = 1;
  if (!discs.empty()) {
    dmin = discs.front().depth;
    dmax = std::max(dmin + 1e-6, discs.back().depth);
  }
  for (const Disc& d : discs) {
    const double t = (d.depth - dmin) / (dmax - dmin);  // 0 far .. 1 near
    const auto g = static_cast<std::uint8_t>(90 + 80 * t);
    disc(img, d.x, d.y, d.r, {g, static_cast<std::uint8_t>(g * 0.55), static_cast<std::uint8_t>(g * 0.55), 255}, 0.35);
  }
  if (!catheter || catheter->nodes_m.size() < 2) return;
  // catheter: discs every half pixel along each segment, radius at least 1 px
  const auto& n = catheter->nodes_m;
  const double r = std::max(1.0, s * catheter->outer_radius_m);
  for (std::size_t i = 1; i < n.size(); ++i) {
    const Eigen::Vector2d a = project(v, width, height, n[i - 1]), c = project(v, width, height, n[i]);
    const int steps = std::max(1, static_cast<int>(2.0 * (c - a).norm()));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d p = a + (c - a) * (static_cast<double>(k) / steps);
      disc(img, p.x(), p.y(), r, {255, 150, 30, 255}, 1.0);
    }
  }
  const int tip = catheter->tip >= 0 ? catheter->tip : static_cast<int>(n.size()) - 1;
  const Eigen::Vector2d t = project(v, width, height, n[tip]);
  disc(img, t.x(), t.y(), r + 1.5, {255, 255, 255, 255}, 1.0);
}

}  // namespace cathlab::session
