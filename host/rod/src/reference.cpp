// reference — sampling straight / arc / polyline segments into element chords.
#include "cathlab/rod/reference.hpp"

#include <cmath>

namespace cathlab::rod {

namespace {

struct Piece {  // one straight run or one arc
  int seg;
  bool arc;
  Vec3 a, b;          // straight: from a to b
  Vec3 center_axis;   // arc: unit axis
  double radius, angle;
  double length;
};

}  // namespace

std::string build_reference(const ReferenceSpec& spec, int total_elements, std::vector<Vec3>& nodes,
                            std::vector<Section>& sections) {
  if (spec.segments.empty()) return "segments: empty";
  if (!(spec.tangent.norm() > 0.0)) return "tangent: zero vector";
  Vec3 p = spec.origin, t = spec.tangent.normalized();
  std::vector<Piece> pieces;
  std::vector<Vec3> arc_t0;  // tangent at each arc start
  double total = 0.0;
  for (int si = 0; si < static_cast<int>(spec.segments.size()); ++si) {
    const Segment& s = spec.segments[si];
    const std::string at = "segments[" + std::to_string(si) + "].";
    if (s.elements < 0) return at + "elements must be >= 0";
    if (s.kind == Segment::Kind::straight) {
      if (!(s.length > 0.0) || !std::isfinite(s.length)) return at + "length must be > 0";
      pieces.push_back({si, false, p, p + s.length * t, Vec3::Zero(), 0.0, 0.0, s.length});
      arc_t0.push_back(t);
      p += s.length * t;
    } else if (s.kind == Segment::Kind::arc) {
      if (!(s.radius > 0.0) || !std::isfinite(s.radius)) return at + "radius must be > 0";
      if (!(std::abs(s.angle) > 0.0) || !std::isfinite(s.angle)) return at + "angle must be non-zero";
      Vec3 n = s.axis - s.axis.dot(t) * t;
      if (!(n.norm() > 1e-9)) return at + "axis must not be parallel to the tangent";
      n.normalize();
      const double len = s.radius * std::abs(s.angle);
      pieces.push_back({si, true, p, Vec3::Zero(), n, s.radius, s.angle, len});
      arc_t0.push_back(t);
      const Vec3 side = n.cross(t);
      // turning t about n by angle: p(th) = p0 + r sgn(th) (sin th t0 + (1 - cos th) n x t0)
      p += s.radius * std::copysign(1.0, s.angle) * (std::sin(s.angle) * t + (1.0 - std::cos(s.angle)) * side);
      t = std::cos(s.angle) * t + std::sin(s.angle) * side;
    } else {
      if (s.points.empty()) return at + "points: empty";
      for (int k = 0; k < static_cast<int>(s.points.size()); ++k) {
        const Vec3 q = s.points[k];
        const double len = (q - p).norm();
        if (!(len > 0.0) || !q.allFinite())
          return at + "points[" + std::to_string(k) + "] coincides with the previous point";
        pieces.push_back({si, false, p, q, Vec3::Zero(), 0.0, 0.0, len});
        arc_t0.push_back(t);
        t = (q - p) / len;
        p = q;
      }
    }
  }
  for (const Piece& pc : pieces) total += pc.length;
  // elements per piece, counted before anything is allocated for them
  std::vector<int> piece_elements(pieces.size());
  long long all_elements = 0;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& pc = pieces[k];
    const Segment& s = spec.segments[pc.seg];
    if (total_elements > 0) {
      piece_elements[k] = std::max(1, static_cast<int>(std::lround(total_elements * pc.length / total)));
    } else {
      if (s.elements <= 0) return "segments[" + std::to_string(pc.seg) + "].elements must be > 0 (or pass --elements)";
      // a polyline's elements are shared among its edges by length
      double seg_len = 0.0;
      for (const Piece& q : pieces)
        if (q.seg == pc.seg) seg_len += q.length;
      piece_elements[k] = std::max(1, static_cast<int>(std::lround(s.elements * pc.length / seg_len)));
    }
    all_elements += piece_elements[k];
  }
  if (all_elements > kMaxElements) {
    return "elements: " + std::to_string(all_elements) + " in all is more than one rod may have (at most " +
           std::to_string(kMaxElements) + ")";
  }
  nodes.assign(1, spec.origin);
  sections.clear();
  for (int k = 0; k < static_cast<int>(pieces.size()); ++k) {
    const Piece& pc = pieces[k];
    const Segment& s = spec.segments[pc.seg];
    const int ne = piece_elements[k];
    for (int j = 1; j <= ne; ++j) {
      const double f = static_cast<double>(j) / ne;
      Vec3 q;
      if (!pc.arc) {
        q = pc.a + f * (pc.b - pc.a);
      } else {
        // rotate the start offset about the arc centre
        const Vec3 t0 = arc_t0[k];
        const Vec3 side = pc.center_axis.cross(t0);
        const double th = f * pc.angle;
        q = pc.a + pc.radius * std::copysign(1.0, th) * (std::sin(th) * t0 + (1.0 - std::cos(th)) * side);
      }
      nodes.push_back(q);
      sections.push_back(s.section);
    }
  }
  return {};
}

}  // namespace cathlab::rod
