// wall — vessel tree query joined with the sheath tube.
#include "wall.hpp"

#include <cmath>

namespace cathlab::nav {

WallPotential::WallPotential(const Model& m) : m_(m) {
  opt_.alpha = m.settings.wall_alpha;
  opt_.hessian = m.settings.wall_hessian;
  slots_.resize(4 * static_cast<size_t>(m.nnode()));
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

void WallPotential::sample(const rod::Vec3& p, double radius, rod::PotentialSample& out) const {
  Slot& sl = slots_[static_cast<size_t>(cursor_ % per_pass_) % slots_.size()];
  ++cursor_;
  if (sl.valid && sl.d + (p - sl.p).norm() < -1e-9) {
    ++skipped;
    return;  // `out` arrives zeroed: no potential, no force, no stiffness
  }
  WallSample w;
  query(p, radius, sl.valid && sl.hint.vessel >= 0 ? &sl.hint : nullptr, w);
  // samples behind the access plane are not cached: the sheath joins the union only there
  sl.valid = !w.behind;
  sl.p = p;
  sl.d = w.d;
  if (w.vessel >= 0) sl.hint = w.hint;
  out.value = w.value;
  out.gradient = w.gradient;
  out.hessian = w.hessian;
}

}  // namespace cathlab::nav
