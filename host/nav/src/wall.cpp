// wall — vessel tree query joined with the sheath tube.
#include "wall.hpp"

#include <algorithm>
#include <cmath>

namespace cathlab::nav {

WallPotential::WallPotential(const Model& m) : m_(m) {
  opt_.alpha = m.settings.wall_alpha;
  opt_.hessian = m.settings.wall_hessian;
  slots_.resize(4 * static_cast<size_t>(m.nnode()));
  anchors_.resize(slots_.size());
  mu_ = 0.0;
  for (double mu : m.elem_friction) mu_ = std::max(mu_, mu);
  eps_ = m.settings.friction_slip_m;
}

namespace {
// the rod's Gauss abscissae on [0, 1] (assemble.cpp), in its order, for ng = 1..4
const double* gauss_abscissae(int ng) {
  static const double x1[1] = {0.5};
  static const double x2[2] = {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287};
  static const double x3[3] = {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417};
  static const double x4[4] = {0.5 - 0.4305681557970263, 0.5 - 0.1699905217924281, 0.5 + 0.1699905217924281,
                               0.5 + 0.4305681557970263};
  return ng == 1 ? x1 : ng == 2 ? x2 : ng == 3 ? x3 : x4;
}
}  // namespace

void WallPotential::add_friction(std::size_t k, const rod::Vec3& p, const rod::Vec3& spin,
                                 rod::PotentialSample& out) const {
  const Anchor& a = anchors_[k];
  if (!(a.lam > 0.0)) return;
  const rod::Mat3 P = rod::Mat3::Identity() - a.n * a.n.transpose();
  // u = J_p (p - p0) + J_s (spin - spin0), J_p = P, J_s = -r [n]x (already tangential)
  const rod::Mat3 Js = -a.radius * rod::hat(a.n);
  const rod::Vec3 u = P * (p - a.p0) + Js * (spin - a.spin0);
  const double s = u.norm(), c = a.mu * a.lam;
  rod::Vec3 gu;
  rod::Mat3 hu;
  if (s < eps_) {
    out.value += c * s * s / (2.0 * eps_);
    gu = (c / eps_) * u;
    hu = (c / eps_) * P;
  } else {
    out.value += c * (s - 0.5 * eps_);
    gu = (c / s) * u;
    hu = (c / s) * (P - u * u.transpose() / (s * s));
  }
  // hu lives in the tangent plane (P hu P = hu), so J_p^T hu J_p = hu
  out.gradient += gu;
  out.hessian += hu;
  out.has_spin = true;
  out.spin_gradient += Js.transpose() * gu;
  out.hessian_ps += hu * Js;
  out.hessian_ss += Js.transpose() * hu * Js;
}

int WallPotential::anchor_friction(const rod::RodData& d, const rod::RodModel& rod) const {
  // frictionless: nothing was ever anchored, nothing to clear (this runs every substep)
  if (!(mu_ > 0.0)) return 0;
  for (Anchor& a : anchors_) a.lam = 0.0;
  anchored_ = 0;
  // the rule the engine's rod assembles with (Engine sets d.gauss_points from the settings; a
  // copy of the state may carry another), so the anchors are the rod's samples
  const int ng = std::clamp(m_.settings.gauss_points, 1, 4);
  const double* xs = gauss_abscissae(ng);
  const int hi = rod.nnode() - 1;
  int anchored = 0;
  for (int e = d.first; e < hi; ++e) {
    const double r = rod.elem[e].radius, mu = m_.elem_friction[e];
    if (!(mu > 0.0)) continue;
    for (int g = 0; g < ng; ++g) {
      const rod::Vec3 p = (1.0 - xs[g]) * d.pos[e] + xs[g] * d.pos[e + 1];
      const std::size_t k = slot_of(rod::SampleId{e, g, ng});
      Slot& sl = slots_[k];
      if (certainly_inside(sl, p, r)) continue;
      WallSample w;
      query_into(sl, p, r, w);
      const double lam = w.gradient.norm();
      if (!(lam > 0.0) || !std::isfinite(lam)) continue;
      const rod::Vec3 spin = (1.0 - xs[g]) * d.spin[e] + xs[g] * d.spin[e + 1];
      anchors_[k] = Anchor{p, spin, w.gradient / lam, r, lam, mu};
      ++anchored;
    }
  }
  anchored_ = anchored;
  return anchored;
}

bool WallPotential::in_sheath(const rod::Vec3& p, double radius) const {
  const rod::Vec3 rel = p - m_.access_p;
  const double a = rel.dot(m_.access_dir);
  if (a >= 0.0) return false;
  const rod::Vec3 lat = rel - a * m_.access_dir;
  return lat.norm() + radius - m_.sheath_radius_m < -1e-9;
}

void WallPotential::refresh_foot(Slot& sl, const WallSample& w) const {
  sl.foot = false;
  if (w.vessel < 0) return;
  const vessel::Centreline& line = m_.scene->tree.vessel(w.hint.vessel).line;
  sl.seg = line.segment_at(w.hint.s_m);
  const rod::Vec3 dc = line.eval_segment(sl.seg, w.hint.s_m).dc;
  const double dc2 = dc.squaredNorm();
  if (!(dc2 > 0.0)) return;
  sl.t = dc / dc2;
  sl.foot = true;
}

bool WallPotential::in_ball(Slot& sl, const rod::Vec3& p, double radius) const {
  const vessel::Centreline& line = m_.scene->tree.vessel(sl.hint.vessel).line;
  const double s = std::clamp(sl.hint.s_m + (p - sl.p).dot(sl.t), 0.0, line.s_end());
  // the slot's segment while s stays on it (no search); never extrapolated: c(s) must be on the curve
  const vessel::Segment& sg = line.segment(sl.seg);
  const int seg = (s >= sg.s0 && s <= sg.s0 + sg.h) ? sl.seg : line.segment_at(s);
  const vessel::CurvePoint cp = line.eval_segment(seg, s);
  // D(p) <= |p - c(s)| - r(s) + R: the ball B(c(s), r(s)) is part of the tube
  const double b = (p - cp.c).norm() - cp.r + radius;
  if (!(b < -1e-9 - 1e-12)) return false;
  const double dc2 = cp.dc.squaredNorm();
  sl.p = p;
  sl.d = b;
  sl.valid = true;
  sl.hint.s_m = s;
  sl.seg = seg;
  if (dc2 > 0.0) sl.t = cp.dc / dc2;
  return true;
}

rod::Vec3 WallPotential::force_gradient(rod::SampleId at, const rod::Vec3& p, double radius) const {
  Slot& sl = slots_[slot_of(at)];
  if (certainly_inside(sl, p, radius)) {
    ++skipped;
    return rod::Vec3::Zero();
  }
  WallSample w;
  query_into(sl, p, radius, w);
  return w.gradient;
}

void WallPotential::query(const rod::Vec3& p, double radius, const vessel::Hint* hint, WallSample& out) const {
  ++queries;
  const vessel::WallQuery q = m_.scene->tree.query(p, radius, hint, opt_);
  out.d = q.d_m;
  out.value = q.value;
  out.gradient = q.gradient;
  out.hessian = q.hessian;
  out.normal = q.normal_W;
  out.vessel = q.vessel;
  out.hint = q.hint();
  out.sheath = false;
  out.behind = false;
  // sheath: behind the access plane, distance to its axis against the lumen radius
  const rod::Vec3 rel = p - m_.access_p;
  const double a = rel.dot(m_.access_dir);
  if (a >= 0.0) return;
  out.behind = true;
  const rod::Vec3 lat = rel - a * m_.access_dir;
  const double rho = lat.norm();
  const double ds = rho + radius - m_.sheath_radius_m;
  if (!(ds < out.d)) return;
  out.sheath = true;
  out.d = ds;
  out.normal = rho > 1e-300 ? rod::Vec3(lat / rho) : rod::Vec3(m_.access_dir.unitOrthogonal());
  if (ds <= 0.0) {
    out.value = 0.0;
    out.gradient.setZero();
    out.hessian.setZero();
    return;
  }
  const double al = opt_.alpha;
  out.value = 0.5 * al * ds * ds;
  out.gradient = al * ds * out.normal;
  const rod::Mat3 nn = out.normal * out.normal.transpose();
  if (opt_.hessian == vessel::HessianForm::gauss_newton) {
    out.hessian = al * nn;
  } else {
    const rod::Mat3 plat = rod::Mat3::Identity() - m_.access_dir * m_.access_dir.transpose();
    out.hessian = al * (nn + ds / rho * (plat - nn));
  }
}

std::size_t WallPotential::wall_sample(rod::SampleId at, const rod::Vec3& p, double radius,
                                       rod::PotentialSample& out) const {
  const std::size_t k = slot_of(at);
  Slot& sl = slots_[k];
  if (certainly_inside(sl, p, radius)) {
    ++skipped;
    return k;  // `out` arrives zeroed: no potential, no force, no stiffness
  }
  WallSample w;
  query_into(sl, p, radius, w);
  out.value = w.value;
  out.gradient = w.gradient;
  out.hessian = w.hessian;
  return k;
}

void WallPotential::sample(rod::SampleId at, const rod::Vec3& p, double radius, rod::PotentialSample& out) const {
  wall_sample(at, p, radius, out);
}

void WallPotential::sample_with_spin(rod::SampleId at, const rod::Vec3& p, const rod::Vec3& spin, double radius,
                                     rod::PotentialSample& out) const {
  const std::size_t k = wall_sample(at, p, radius, out);
  // the lagged friction also holds a sample that is now certainly inside but touched at the
  // substep's start
  if (mu_ > 0.0) add_friction(k, p, spin, out);
}

}  // namespace cathlab::nav

namespace cathlab::nav {

bool WallPotential::certainly_free(const rod::RodData& d, const rod::RodModel& rod) const {
  if (anchored_ > 0) return false;  // lagged friction holds samples that touched at the start
  const int ng = std::clamp(d.gauss_points, 1, 4);
  const double* xs = gauss_abscissae(ng);
  const int hi = rod.nnode() - 1;
  for (int e = d.first; e < hi; ++e) {
    const double r = rod.elem[e].radius;
    for (int g = 0; g < ng; ++g) {
      const rod::Vec3 p = (1.0 - xs[g]) * d.pos[e] + xs[g] * d.pos[e + 1];
      Slot& sl = slots_[slot_of(rod::SampleId{e, g, ng})];
      if (certainly_inside(sl, p, r)) continue;
      // the bound is not enough: ask the tree (exact) and refresh the slot
      WallSample w;
      query_into(sl, p, r, w);
      if (!(w.d < -1e-9)) return false;
    }
  }
  return true;
}

}  // namespace cathlab::nav
