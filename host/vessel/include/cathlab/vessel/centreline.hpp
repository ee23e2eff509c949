// centreline — one vessel's central curve c(s) and radius r(s) as C1 piecewise cubics.
//
// Through control points P_i with radii r_i we fit a cubic Hermite spline in the chord-length
// parameter s (metres, s_0 = 0, s_{i+1} = s_i + |P_{i+1} - P_i|). Tangents are Bessel's
// (derivative of the parabola through three neighbouring points), so the curve is C1 in s and
// |c'(s)| stays close to 1: s is "almost arc length" and is what queries return. The same scheme
// gives r(s). Optional unit end tangents override the Bessel end conditions (used where a vessel
// must leave or join another one smoothly). Paper eq. 7 asks for a C1 centreline and a piecewise
// cubic spline; this is one.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace cathlab::vessel {

// c and r with their first three s-derivatives at one parameter value
struct CurvePoint {
  Eigen::Vector3d c;    // [m]
  Eigen::Vector3d dc;   // dc/ds [-]
  Eigen::Vector3d ddc;  // d2c/ds2 [1/m]
  double r = 0;         // [m]
  double dr = 0;        // dr/ds [-]
  double ddr = 0;       // d2r/ds2 [1/m]
};

// one cubic piece: c(s0 + tau) = a + b tau + c2 tau^2 + c3 tau^3 for tau in [0, h]
struct Segment {
  double s0 = 0;  // [m]
  double h = 0;   // [m]
  Eigen::Vector3d a, b, c2, c3;
  double ra = 0, rb = 0, rc2 = 0, rc3 = 0;
};

class Centreline {
 public:
  Centreline() = default;

  // points (n >= 2, consecutive distinct) [m], radii (n, > 0) [m]; the caller validates
  static Centreline fit(const std::vector<Eigen::Vector3d>& points_m, const std::vector<double>& radii_m,
                        const std::optional<Eigen::Vector3d>& tangent_start = std::nullopt,
                        const std::optional<Eigen::Vector3d>& tangent_end = std::nullopt);

  // evaluation on one segment (s may lie slightly outside it: the cubic is extrapolated);
  // inline, because the wall query's Newton solve calls it in its inner loop
  CurvePoint eval_segment(int seg, double s_m) const {
    const Segment& sg = segments_[seg];
    const double u = s_m - sg.s0;
    CurvePoint cp;
    cp.c = sg.a + u * (sg.b + u * (sg.c2 + u * sg.c3));
    cp.dc = sg.b + u * (2.0 * sg.c2 + 3.0 * u * sg.c3);
    cp.ddc = 2.0 * sg.c2 + 6.0 * u * sg.c3;
    cp.r = sg.ra + u * (sg.rb + u * (sg.rc2 + u * sg.rc3));
    cp.dr = sg.rb + u * (2.0 * sg.rc2 + 3.0 * u * sg.rc3);
    cp.ddr = 2.0 * sg.rc2 + 6.0 * u * sg.rc3;
    return cp;
  }
  // evaluation at s, clamped to [0, s_end]
  CurvePoint eval(double s_m) const { return eval_segment(segment_at(s_m), s_m); }
  Eigen::Vector3d position(double s_m) const;
  double radius(double s_m) const;

  int segment_at(double s_m) const;  // segment holding s (clamped)
  int segment_count() const { return static_cast<int>(segments_.size()); }
  const Segment& segment(int i) const { return segments_[i]; }
  double s_end() const { return segments_.empty() ? 0.0 : segments_.back().s0 + segments_.back().h; }

  // true arc length (5-point Gauss-Legendre per segment, adaptively split) [m]
  double arc_length(double s_m) const;
  double arc_length_total() const { return arc_total_; }
  // inverse of arc_length
  double param_at_arc_length(double l_m) const;

 private:
  double segment_arc(int seg, double tau_end) const;
  std::vector<Segment> segments_;
  std::vector<double> arc_at_knot_;  // (nseg + 1) cumulative arc length [m]
  double arc_total_ = 0;
};

}  // namespace cathlab::vessel
