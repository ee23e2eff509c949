// catheter — validation and the reference curve of a catheter definition.
#include "cathlab/nav/catheter.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace cathlab::nav {

double CatheterDef::head_length() const {
  double l = 0.0;
  for (const ShapePiece& p : head) l += p.length();
  return l;
}

std::string validate_catheter(const CatheterDef& def) {
  const std::string at = def.name.empty() ? "catheter" : "catheter '" + def.name + "'";
  if (!(def.length_m > 0.0) || !std::isfinite(def.length_m)) return at + ": length must be > 0";
  for (size_t i = 0; i < def.head.size(); ++i) {
    const ShapePiece& p = def.head[i];
    const std::string f = at + ": head[" + std::to_string(i) + "].";
    if (p.kind == ShapePiece::Kind::straight) {
      if (!(p.length_m > 0.0) || !std::isfinite(p.length_m)) return f + "length must be > 0";
    } else {
      if (!(p.radius_m > 0.0) || !std::isfinite(p.radius_m)) return f + "radius must be > 0";
      if (!(p.angle_rad > 0.0) || !std::isfinite(p.angle_rad)) return f + "angle must be > 0";
      if (!std::isfinite(p.plane_rad)) return f + "plane must be finite";
    }
  }
  if (!(def.head_length() < def.length_m)) return at + ": head is longer than the catheter";
  if (def.zones.empty()) return at + ": zones: need at least one material zone";
  double acc = 0.0;
  for (size_t i = 0; i < def.zones.size(); ++i) {
    const MaterialZone& z = def.zones[i];
    const std::string f = at + ": zones[" + std::to_string(i) + "].";
    const bool last = (i + 1 == def.zones.size());
    if (!last && !(z.length_m > 0.0)) return f + "length must be > 0 (only the last zone may be 0 = the rest)";
    if (!(z.length_m >= 0.0) || !std::isfinite(z.length_m)) return f + "length must be >= 0";
    acc += z.length_m;
    const rod::Section& s = z.section;
    if (!(s.outer_diameter > 0.0) || !std::isfinite(s.outer_diameter)) return f + "outer_diameter must be > 0";
    if (!(s.inner_diameter >= 0.0) || !(s.inner_diameter < s.outer_diameter))
      return f + "inner_diameter must be >= 0 and < outer_diameter";
    if (!(s.youngs_modulus > 0.0) || !std::isfinite(s.youngs_modulus)) return f + "youngs_modulus must be > 0";
    if (!(s.shear_modulus > 0.0) || !std::isfinite(s.shear_modulus)) return f + "shear_modulus must be > 0";
    if (!(s.density >= 0.0) || !std::isfinite(s.density)) return f + "density must be >= 0";
    if (!(z.wall_friction < 0.0 || z.wall_friction <= 2.0) || !std::isfinite(z.wall_friction))
      return f + "wall_friction must be 0..2 (or unset)";
  }
  if (acc > def.length_m + 1e-12) return at + ": zones are longer than the catheter";
  return {};
}

CurvePose reference_point(const CatheterDef& def, double u) {
  // straight shaft up to the head, then the pieces; the frame (t, n, b) is carried along with
  // n the bend direction of plane 0, rotated by each arc's plane angle before it bends
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::UnitX(), n = Eigen::Vector3d::UnitY();
  const double shaft = def.length_m - def.head_length();
  if (u <= shaft) return {p + u * t, t};
  p += shaft * t;
  double left = u - shaft;
  for (const ShapePiece& pc : def.head) {
    const double l = pc.length();
    const double take = std::min(left, l);
    if (pc.kind == ShapePiece::Kind::straight) {
      p += take * t;
    } else {
      n = Eigen::AngleAxisd(pc.plane_rad, t) * n;
      const double k = 1.0 / pc.radius_m, th = take * k;
      p += std::sin(th) / k * t + (1.0 - std::cos(th)) / k * n;
      const Eigen::AngleAxisd turn(th, t.cross(n));
      t = (turn * t).normalized();
      n = (turn * n).normalized();
    }
    left -= take;
    if (left <= 0.0) break;
  }
  if (left > 0.0) p += left * t;
  return {p, t};
}

const MaterialZone& zone_at(const CatheterDef& def, double u) {
  double from_tip = def.length_m - u, acc = 0.0;
  for (size_t i = 0; i + 1 < def.zones.size(); ++i) {
    acc += def.zones[i].length_m;
    if (from_tip < acc) return def.zones[i];
  }
  return def.zones.back();
}

const rod::Section& section_at(const CatheterDef& def, double u) { return zone_at(def, u).section; }

CatheterDef straight_5f(const std::string& name, double length_m) {
  CatheterDef c;
  c.name = name;
  c.length_m = length_m;
  rod::Section s;
  s.outer_diameter = 5.0 / 3.0 * 1e-3;
  s.inner_diameter = 0.965e-3;
  s.youngs_modulus = 500e6;
  s.shear_modulus = 500e6 / 2.8;
  c.zones.push_back({"shaft", 0.0, s});
  return c;
}

}  // namespace cathlab::nav
