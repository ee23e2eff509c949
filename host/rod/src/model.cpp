// model — builds the constant rod: element frames by parallel transport, section constants,
// and the variant's element stiffness.
#include "cathlab/rod/model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "element_soa.hpp"

namespace cathlab::rod {

namespace {

// the constants of an element as the packed kernels read them (field order: element_soa.hpp)
void constants_of(const ElementProps& p, double (&c)[soa::kNcst]) {
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c[soa::kCstFrame + 3 * r + k] = p.frame(r, k);
  for (int i = 0; i < 6; ++i) c[soa::kCstK + i] = p.k(i, i);
  c[soa::kCstK + 6] = p.k(1, 5);
  c[soa::kCstK + 7] = p.k(2, 4);
  c[soa::kCstLen] = p.length;
}

void pack_constants(RodModel& m, int e) {
  double c[soa::kNcst];
  constants_of(m.elem[e], c);
  for (int f = 0; f < soa::kNcst; ++f) m.elem_cst[static_cast<std::size_t>(f) * m.elem_cst_stride + e] = c[f];
}

}  // namespace

void set_element(RodModel& m, int e, const ElementProps& p) {
  m.elem[e] = p;
  pack_constants(m, e);
}

bool element_constants_match(const RodModel& m, int lo, int hi) {
  if (m.elem_cst_stride < m.nelem() || m.elem_cst.size() < static_cast<std::size_t>(soa::kNcst) * m.elem_cst_stride)
    return false;
  for (int e = lo; e < hi; ++e) {
    double c[soa::kNcst];
    constants_of(m.elem[e], c);
    for (int f = 0; f < soa::kNcst; ++f)
      if (m.elem_cst[static_cast<std::size_t>(f) * m.elem_cst_stride + e] != c[f]) return false;
  }
  return true;
}

bool parse_variant(const std::string& name, Variant& out) {
  if (name == "paper") out = Variant::paper;
  else if (name == "leftlog") out = Variant::leftlog;
  else if (name == "midpoint") out = Variant::midpoint;
  else return false;
  return true;
}

const char* variant_name(Variant v) {
  switch (v) {
    case Variant::paper: return "paper";
    case Variant::leftlog: return "leftlog";
    case Variant::midpoint: return "midpoint";
  }
  return "?";
}

Mat6 element_stiffness(Variant v, double l, double ea, double ei, double gj) {
  Mat6 k = Mat6::Zero();
  k(0, 0) = ea / l;
  k(1, 1) = k(2, 2) = 12.0 * ei / (l * l * l);
  k(3, 3) = gj / l;
  if (v == Variant::midpoint) {
    k(4, 4) = k(5, 5) = ei / l;
    return k;
  }
  // eq. 16: K3 couples w_y with y_z (+6EI/l^2) and w_z with y_y (-6EI/l^2)
  k(4, 4) = k(5, 5) = 4.0 * ei / l;
  const double c = 6.0 * ei / (l * l);
  k(4, 2) = k(2, 4) = c;
  k(5, 1) = k(1, 5) = -c;
  return k;
}

std::string build_model(RodModel& out, const std::vector<Vec3>& ref_pos, const std::vector<Section>& sections,
                        Variant variant, const Vec3& normal) {
  const int nn = static_cast<int>(ref_pos.size());
  if (nn < 2) return "reference: need at least 2 nodes";
  if (static_cast<int>(sections.size()) != nn - 1) return "sections: need one per element";
  if (nn - 1 > kMaxElements) {
    return "elements: " + std::to_string(nn - 1) + " is more than one rod may have (at most " +
           std::to_string(kMaxElements) + ")";
  }
  for (int e = 0; e < nn - 1; ++e) {
    const Section& s = sections[e];
    const std::string at = "sections[" + std::to_string(e) + "].";
    if (!(s.outer_diameter > 0.0) || !std::isfinite(s.outer_diameter)) return at + "outer_diameter must be finite and > 0";
    if (!(s.inner_diameter >= 0.0) || !(s.inner_diameter < s.outer_diameter))
      return at + "inner_diameter must be >= 0 and < outer_diameter";
    if (!(s.youngs_modulus > 0.0) || !std::isfinite(s.youngs_modulus)) return at + "youngs_modulus must be finite and > 0";
    if (!(s.shear_modulus > 0.0) || !std::isfinite(s.shear_modulus)) return at + "shear_modulus must be finite and > 0";
    if (!(s.density >= 0.0) || !std::isfinite(s.density)) return at + "density must be finite and >= 0";
  }
  RodModel m;
  m.variant = variant;
  m.ref_pos = ref_pos;
  m.elem.resize(nn - 1);
  Vec3 prev_t = (ref_pos[1] - ref_pos[0]);
  if (!(prev_t.norm() > 0.0)) return "reference: nodes 0 and 1 coincide";
  prev_t.normalize();
  Vec3 y = normal - normal.dot(prev_t) * prev_t;
  if (y.norm() < 1e-9) y = prev_t.unitOrthogonal();
  y.normalize();
  double emax = 0.0, eamax = 0.0;
  for (int e = 0; e < nn - 1; ++e) {
    const Vec3 d = ref_pos[e + 1] - ref_pos[e];
    const double l = d.norm();
    if (!(l > 0.0) || !std::isfinite(l))
      return "reference: nodes " + std::to_string(e) + " and " + std::to_string(e + 1) + " coincide";
    const Vec3 t = d / l;
    // parallel transport of y from the previous chord to this one
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(prev_t, t);
    y = q * y;
    y = (y - y.dot(t) * t).normalized();
    ElementProps& p = m.elem[e];
    p.frame.col(0) = t;
    p.frame.col(1) = y;
    p.frame.col(2) = t.cross(y);
    const Section& s = sections[e];
    const double d2o = s.outer_diameter * s.outer_diameter, d2i = s.inner_diameter * s.inner_diameter;
    const double area = std::numbers::pi * (d2o - d2i) / 4.0;
    const double inertia = std::numbers::pi * (d2o * d2o - d2i * d2i) / 64.0;
    p.length = l;
    p.ea = s.youngs_modulus * area;
    p.ei = s.youngs_modulus * inertia;
    p.gj = s.shear_modulus * 2.0 * inertia;
    // a diameter or modulus whose stiffness is not a normal double (d^4 underflows below ~1e-77 m,
    // E d^2 overflows) gives a singular or infinite tangent: refuse it here, naming the element
    if (!std::isnormal(p.ea) || !std::isnormal(p.ei) || !std::isnormal(p.gj)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "stiffness out of range (EA = %g N, EI = %g N m^2, GJ = %g N m^2): the diameter "
                    "or modulus is too small or too large", p.ea, p.ei, p.gj);
      return "element " + std::to_string(e) + ": " + buf;
    }
    p.radius = 0.5 * s.outer_diameter;
    p.mass_per_m = s.density * area;
    p.k = element_stiffness(variant, l, p.ea, p.ei, p.gj);
    m.length += l;
    emax = std::max(emax, p.ei);
    eamax = std::max({eamax, p.ea / l, 12.0 * p.ei / (l * l * l)});
    prev_t = t;
  }
  m.elem_cst_stride = (nn - 1 + 7) / 8 * 8;
  m.elem_cst.assign(static_cast<std::size_t>(soa::kNcst) * m.elem_cst_stride, 0.0);
  for (int e = 0; e < nn - 1; ++e) pack_constants(m, e);
  m.force_scale = emax / (m.length * m.length);
  m.torque_scale = emax / m.length;
  // y = u - l e_x loses digits to cancellation: forces are known to ~ eps * EA/l * L at best
  m.residual_floor = 2.220446049250313e-16 * eamax * m.length / m.force_scale;
  out = std::move(m);
  return {};
}

}  // namespace cathlab::rod
