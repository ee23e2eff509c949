// centreline — Hermite fit with Bessel tangents, evaluation, arc length.
#include "cathlab/vessel/centreline.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace cathlab::vessel {

namespace {

// Bessel tangents for values y_i at knots t_i: derivative of the parabola through 3 points
template <class T>
std::vector<T> bessel_tangents(const std::vector<T>& y, const std::vector<double>& t) {
  const size_t n = y.size();
  std::vector<T> m(n);
  if (n == 2) {
    m[0] = m[1] = (y[1] - y[0]) / (t[1] - t[0]);
    return m;
  }
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const T d0 = (y[i] - y[i - 1]) / h0, d1 = (y[i + 1] - y[i]) / h1;
    m[i] = (h1 * d0 + h0 * d1) / (h0 + h1);
  }
  {
    const double h0 = t[1] - t[0], h1 = t[2] - t[1];
    const T d0 = (y[1] - y[0]) / h0, d1 = (y[2] - y[1]) / h1;
    m[0] = d0 - h0 * (d1 - d0) / (h0 + h1);
  }
  {
    const double h0 = t[n - 2] - t[n - 3], h1 = t[n - 1] - t[n - 2];
    const T d0 = (y[n - 2] - y[n - 3]) / h0, d1 = (y[n - 1] - y[n - 2]) / h1;
    m[n - 1] = d1 + h1 * (d1 - d0) / (h0 + h1);
  }
  return m;
}

// 5-point Gauss-Legendre nodes / weights on [-1, 1]
constexpr double kGx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
constexpr double kGw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                           0.2369268850561891};

}  // namespace

Centreline Centreline::fit(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& r,
                           const std::optional<Eigen::Vector3d>& tangent_start,
                           const std::optional<Eigen::Vector3d>& tangent_end) {
  assert(p.size() >= 2 && r.size() == p.size());
  const size_t n = p.size();
  std::vector<double> t(n, 0.0);
  for (size_t i = 1; i < n; ++i) t[i] = t[i - 1] + (p[i] - p[i - 1]).norm();

  std::vector<Eigen::Vector3d> m = bessel_tangents(p, t);
  std::vector<double> mr = bessel_tangents(r, t);
  // a given end direction replaces the end condition; |c'| = 1 there as s ~ arc length
  if (tangent_start) m[0] = tangent_start->normalized();
  if (tangent_end) m[n - 1] = tangent_end->normalized();
  if (n == 2 && (tangent_start || tangent_end)) {
    // the other end of a single segment keeps the chord direction
    if (!tangent_start) m[0] = (p[1] - p[0]) / t[1];
    if (!tangent_end) m[1] = (p[1] - p[0]) / t[1];
  }

  Centreline cl;
  cl.segments_.resize(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    Segment& sg = cl.segments_[i];
    const double h = t[i + 1] - t[i];
    sg.s0 = t[i];
    sg.h = h;
    sg.a = p[i];
    sg.b = m[i];
    sg.c2 = (3.0 * (p[i + 1] - p[i]) / h - 2.0 * m[i] - m[i + 1]) / h;
    sg.c3 = (2.0 * (p[i] - p[i + 1]) / h + m[i] + m[i + 1]) / (h * h);
    sg.ra = r[i];
    sg.rb = mr[i];
    sg.rc2 = (3.0 * (r[i + 1] - r[i]) / h - 2.0 * mr[i] - mr[i + 1]) / h;
    sg.rc3 = (2.0 * (r[i] - r[i + 1]) / h + mr[i] + mr[i + 1]) / (h * h);
  }
  cl.arc_at_knot_.assign(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i)
    cl.arc_at_knot_[i + 1] = cl.arc_at_knot_[i] + cl.segment_arc(static_cast<int>(i), cl.segments_[i].h);
  cl.arc_total_ = cl.arc_at_knot_.back();
  return cl;
}

Eigen::Vector3d Centreline::position(double s_m) const {
  const int k = segment_at(s_m);
  const Segment& sg = segments_[k];
  const double u = std::clamp(s_m, 0.0, s_end()) - sg.s0;
  return sg.a + u * (sg.b + u * (sg.c2 + u * sg.c3));
}

double Centreline::radius(double s_m) const {
  const int k = segment_at(s_m);
  const Segment& sg = segments_[k];
  const double u = std::clamp(s_m, 0.0, s_end()) - sg.s0;
  return sg.ra + u * (sg.rb + u * (sg.rc2 + u * sg.rc3));
}

int Centreline::segment_at(double s_m) const {
  if (s_m <= 0.0) return 0;
  // first segment whose end lies beyond s
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s_m,
                             [](double s, const Segment& sg) { return s < sg.s0 + sg.h; });
  if (it == segments_.end()) return segment_count() - 1;
  return static_cast<int>(it - segments_.begin());
}

double Centreline::segment_arc(int seg, double tau_end) const {
  // split into 4 pieces so that even a strongly bent segment integrates to ~1e-10 relative
  const Segment& sg = segments_[seg];
  double sum = 0.0;
  constexpr int kPieces = 4;
  const double w = tau_end / kPieces;
  for (int k = 0; k < kPieces; ++k) {
    const double mid = (k + 0.5) * w;
    for (int g = 0; g < 5; ++g) {
      const double u = mid + 0.5 * w * kGx[g];
      const Eigen::Vector3d dc = sg.b + u * (2.0 * sg.c2 + 3.0 * u * sg.c3);
      sum += 0.5 * w * kGw[g] * dc.norm();
    }
  }
  return sum;
}

double Centreline::arc_length(double s_m) const {
  const double s = std::clamp(s_m, 0.0, s_end());
  const int k = segment_at(s);
  return arc_at_knot_[k] + segment_arc(k, s - segments_[k].s0);
}

double Centreline::param_at_arc_length(double l_m) const {
  const double l = std::clamp(l_m, 0.0, arc_total_);
  auto it = std::upper_bound(arc_at_knot_.begin(), arc_at_knot_.end(), l);
  int k = static_cast<int>(it - arc_at_knot_.begin()) - 1;
  k = std::clamp(k, 0, segment_count() - 1);
  const Segment& sg = segments_[k];
  // newton on the monotone local arc length, bracketed in [0, h]
  double lo = 0.0, hi = sg.h, u = (l - arc_at_knot_[k]);
  u = std::clamp(u, lo, hi);
  for (int it2 = 0; it2 < 30; ++it2) {
    const double f = arc_at_knot_[k] + segment_arc(k, u) - l;
    if (std::abs(f) < 1e-13) break;
    if (f > 0) hi = u; else lo = u;
    const Eigen::Vector3d dc = sg.b + u * (2.0 * sg.c2 + 3.0 * u * sg.c3);
    double un = u - f / std::max(dc.norm(), 1e-12);
    if (!(un > lo && un < hi)) un = 0.5 * (lo + hi);
    u = un;
  }
  return sg.s0 + u;
}

}  // namespace cathlab::vessel
