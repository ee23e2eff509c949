// tubes — polyline to mitred cylinder segments; exact chord; row-scanned splat (see header).
#include "cathlab/render/tubes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace cathlab::render {

void append_polyline(std::vector<TubeSegment>& out, const std::vector<Eigen::Vector3d>& p,
                     const std::vector<double>& r, double mu) {
  const std::size_t n = p.size();
  if (n < 2) return;
  // no scratch arrays: this runs for the catheter every frame
  auto dir = [&](std::size_t i) -> Eigen::Vector3d { return (p[i + 1] - p[i]).normalized(); };
  auto mitre = [&](std::size_t i) -> Eigen::Vector3d {  // plane normal at sample i
    if (i == 0) return dir(0);
    if (i == n - 1) return dir(n - 2);
    const Eigen::Vector3d m = dir(i - 1) + dir(i);
    // a hairpin (> ~170 deg) has no usable bisector: fall back to the incoming direction
    return m.norm() > 0.1 ? Eigen::Vector3d(m.normalized()) : dir(i - 1);
  };
  out.reserve(out.size() + n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    TubeSegment s;
    s.a = p[i];
    s.b = p[i + 1];
    s.n0 = mitre(i);
    s.n1 = mitre(i + 1);
    s.radius_m = 0.5 * (r[i] + r[i + 1]);
    s.mu_per_m = mu;
    out.push_back(s);
  }
}

double chord_length(const TubeSegment& s, const Eigen::Vector3d& o, const Eigen::Vector3d& v) {
  const Eigen::Vector3d d = (s.b - s.a).normalized();
  const Eigen::Vector3d w = o - s.a;
  const Eigen::Vector3d vp = v - v.dot(d) * d;
  const Eigen::Vector3d wp = w - w.dot(d) * d;
  const double vp2 = vp.squaredNorm();
  if (vp2 < 1e-300) return 0.0;  // ray along the axis: measure zero
  const double q = d.cross(w).dot(v);
  const double disc = s.radius_m * s.radius_m * vp2 - q * q;
  if (disc <= 0.0) return 0.0;
  const double tm = -wp.dot(vp) / vp2;
  const double del = std::sqrt(disc) / vp2;
  double lo = tm - del, hi = tm + del;
  auto clip = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& c, bool keep_positive) {
    // keep_positive: n.(x - c) >= 0, else n.(x - c) <= 0
    const double a0 = n.dot(v) * (keep_positive ? 1.0 : -1.0);
    const double c0 = n.dot(o - c) * (keep_positive ? 1.0 : -1.0);
    if (std::abs(a0) < 1e-300) {
      if (c0 < 0.0) hi = lo - 1.0;
      return;
    }
    const double t = -c0 / a0;
    if (a0 > 0.0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
  };
  clip(s.n0, s.a, true);
  clip(s.n1, s.b, false);
  return hi > lo ? (hi - lo) * v.norm() : 0.0;
}

namespace {

// per-segment constants of the pixel loop, in float
struct Prepared {
  float d[3], g[3], wp[3], n0[3], n1[3];
  float r2, n0w, n1w, mu;
};

}  // namespace

std::int64_t splat(const CArm& carm, const std::vector<TubeSegment>& segments, float* tau) {
  const int W = carm.width(), H = carm.height();
  const Eigen::Vector3d S = carm.source();
  // ray direction (unnormalised) of pixel centre (x, y) = v0 + x eu + y ev
  const Eigen::Vector3d eu = carm.pixel_pitch_m() * carm.image_right();
  const Eigen::Vector3d ev = -carm.pixel_pitch_m() * carm.image_up();
  const Eigen::Vector3d v0 = carm.detector_point(0.0, 0.0) - S;
  std::int64_t evaluated = 0;

  for (const TubeSegment& s : segments) {
    if (s.mu_per_m == 0.0) continue;
    const Projection pa = carm.project(s.a), pb = carm.project(s.b);
    if (!pa.in_front || !pb.in_front) continue;
    const Eigen::Vector3d axis = s.b - s.a;
    const double len = axis.norm();
    const Eigen::Vector3d d = axis / len;
    // projected half width and end overhang, in pixels, with a one-pixel margin
    const double m_px = std::max(pa.magnification, pb.magnification) / carm.pixel_pitch_m();
    const double r_px = s.radius_m * m_px;
    const Eigen::Vector3d view = (0.5 * (s.a + s.b) - S).normalized();
    auto overhang = [&](const Eigen::Vector3d& n) {
      const double c = std::max(std::abs(n.dot(d)), 0.05);
      return std::sqrt(std::max(0.0, 1.0 - c * c)) / c;  // tan of the mitre tilt
    };
    const double ext_px = r_px * (std::abs(view.dot(d)) + std::max(overhang(s.n0), overhang(s.n1))) + 1.0;
    const double half_px = r_px + 1.0;
    Eigen::Vector2d e = pb.pixel - pa.pixel;
    const double elen = e.norm();
    e = elen > 1e-9 ? Eigen::Vector2d(e / elen) : Eigen::Vector2d(1.0, 0.0);
    const Eigen::Vector2d nrm(-e.y(), e.x());
    // oriented rectangle: along in [-ext, elen + ext] from pa, across in [-half, half]
    const double al0 = pa.pixel.dot(e) - ext_px, al1 = pa.pixel.dot(e) + elen + ext_px;
    const double ac0 = pa.pixel.dot(nrm) - half_px, ac1 = pa.pixel.dot(nrm) + half_px;
    // bounding rows of the rectangle corners
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (double al : {al0, al1}) {
      for (double ac : {ac0, ac1}) {
        const double y = al * e.y() + ac * nrm.y();
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
    }
    const int y0 = std::max(0, static_cast<int>(std::floor(ymin - 0.5)));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(ymax - 0.5)));
    if (y0 > y1) continue;

    Prepared c;
    const Eigen::Vector3d w = S - s.a;
    const Eigen::Vector3d wp = w - w.dot(d) * d;
    const Eigen::Vector3d g = d.cross(w);
    for (int k = 0; k < 3; ++k) {
      c.d[k] = static_cast<float>(d[k]);
      c.g[k] = static_cast<float>(g[k]);
      c.wp[k] = static_cast<float>(wp[k]);
      c.n0[k] = static_cast<float>(s.n0[k]);
      c.n1[k] = static_cast<float>(s.n1[k]);
    }
    c.r2 = static_cast<float>(s.radius_m * s.radius_m);
    c.n0w = static_cast<float>(s.n0.dot(w));
    c.n1w = static_cast<float>(s.n1.dot(S - s.b));
    c.mu = static_cast<float>(s.mu_per_m);

    for (int y = y0; y <= y1; ++y) {
      // x-range of the rectangle on this row: intersect the four half-planes
      const double yc = y + 0.5;
      double xlo = -1e30, xhi = 1e30;
      auto band = [&](double ax, double ay, double lo, double hi) {  // lo <= ax x + ay y <= hi
        const double rest = ay * yc;
        if (std::abs(ax) < 1e-12) {
          if (rest < lo || rest > hi) xhi = xlo - 1.0;
          return;
        }
        double x0 = (lo - rest) / ax, x1 = (hi - rest) / ax;
        if (x0 > x1) std::swap(x0, x1);
        xlo = std::max(xlo, x0);
        xhi = std::min(xhi, x1);
      };
      band(e.x(), e.y(), al0, al1);
      band(nrm.x(), nrm.y(), ac0, ac1);
      const int x0 = std::max(0, static_cast<int>(std::floor(xlo - 0.5)));
      const int x1 = std::min(W - 1, static_cast<int>(std::ceil(xhi - 0.5)));
      if (x0 > x1) continue;
      evaluated += x1 - x0 + 1;

      const Eigen::Vector3d vr = v0 + yc * ev + 0.5 * eu;
      const float vrx = static_cast<float>(vr.x()), vry = static_cast<float>(vr.y()), vrz = static_cast<float>(vr.z());
      const float eux = static_cast<float>(eu.x()), euy = static_cast<float>(eu.y()), euz = static_cast<float>(eu.z());
      float* row = tau + static_cast<std::ptrdiff_t>(y) * W;
      for (int x = x0; x <= x1; ++x) {
        const float fx = static_cast<float>(x);
        const float vx = vrx + fx * eux, vy = vry + fx * euy, vz = vrz + fx * euz;
        const float vd = vx * c.d[0] + vy * c.d[1] + vz * c.d[2];
        const float vv = vx * vx + vy * vy + vz * vz;
        const float vp2r = vv - vd * vd;
        const float vp2 = vp2r > 1e-20f ? vp2r : 1e-20f;
        const float q = vx * c.g[0] + vy * c.g[1] + vz * c.g[2];
        const float disc = c.r2 * vp2 - q * q;
        const float inv = 1.0f / vp2;
        const float tm = -(vx * c.wp[0] + vy * c.wp[1] + vz * c.wp[2]) * inv;
        const float del = std::sqrt(disc > 0.0f ? disc : 0.0f) * inv;
        float lo = tm - del, hi = tm + del;
        // mitre plane at a: n0.w + t n0.v >= 0 (a lower bound on t if n0.v >= 0, else upper)
        const float a0 = vx * c.n0[0] + vy * c.n0[1] + vz * c.n0[2];
        const float t0 = -c.n0w / a0;
        const bool up0 = a0 >= 0.0f;
        lo = (up0 & (t0 > lo)) ? t0 : lo;
        hi = (!up0 & (t0 < hi)) ? t0 : hi;
        // mitre plane at b: n1.(S - b) + t n1.v <= 0
        const float a1 = vx * c.n1[0] + vy * c.n1[1] + vz * c.n1[2];
        const float t1 = -c.n1w / a1;
        const bool up1 = a1 >= 0.0f;
        hi = (up1 & (t1 < hi)) ? t1 : hi;
        lo = (!up1 & (t1 > lo)) ? t1 : lo;
        const float span = hi - lo;
        const float chord = ((disc > 0.0f) & (span > 0.0f)) ? span * std::sqrt(vv) : 0.0f;
        row[x] += c.mu * chord;
      }
    }
  }
  return evaluated;
}

}  // namespace cathlab::render
