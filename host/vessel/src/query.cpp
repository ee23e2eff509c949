// query — signed wall distance (eq. 3), potential (eq. 4), gradient (eq. 5) and Hessian of the
// union of tubes at one point. See the design note in tree.hpp.
#include <cmath>

#include <Eigen/Dense>

#include "cathlab/vessel/tree.hpp"
#include "index.hpp"

namespace cathlab::vessel {

namespace {

// a deterministic unit vector normal to t (used only when p sits on the centreline)
Eigen::Vector3d any_normal(const Eigen::Vector3d& t) {
  int axis = 0;
  t.cwiseAbs().minCoeff(&axis);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e[axis] = 1.0;
  return t.cross(e).normalized();
}

}  // namespace

WallQuery Tree::query(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint) const {
  return query(p_W, catheter_radius_m, hint, options_);
}

double Tree::distance(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint) const {
  if (vessels_.empty() || !p_W.allFinite()) return INFINITY;
  return detail::nearest(vessels_, *index_, p_W, hint).g + catheter_radius_m;
}

WallQuery Tree::query(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint,
                      const QueryOptions& opt) const {
  WallQuery out;
  // a non-finite point (a diverged solver) gets "no vessel" and no force rather than a crash
  if (vessels_.empty() || !p_W.allFinite() || !std::isfinite(catheter_radius_m)) {
    out.inside = false;
    out.d_m = INFINITY;
    return out;
  }
  const detail::Foot f = detail::nearest(vessels_, *index_, p_W, hint);
  const Vessel& v = vessels_[f.vessel];
  // an interior foot carries the Newton solve's last evaluation, which is at f.s
  const CurvePoint cp = f.has_cp ? f.cp : v.line.eval_segment(f.seg, f.s);
  const Eigen::Vector3d e = p_W - cp.c;
  const double rho = e.norm();
  out.vessel = f.vessel;
  out.s_m = f.s;
  out.q_W = cp.c;
  out.r_m = cp.r;
  out.d_m = rho + catheter_radius_m - cp.r;  // eq. 3
  out.inside = out.d_m <= 0.0;
  out.normal_W = rho > 1e-15 ? Eigen::Vector3d(e / rho) : any_normal(cp.dc.normalized());
  // a clamped end is a cap only if the constraint is active there (g' pushes outwards)
  const double gp = -out.normal_W.dot(cp.dc) - cp.dr;
  out.at_cap = f.endpoint && ((f.s <= 0.0 && gp > 0.0) || (f.s >= v.line.s_end() && gp < 0.0));
  if (out.inside) return out;

  const double d = out.d_m;
  const double alpha = opt.alpha;
  const Eigen::Vector3d& n = out.normal_W;
  out.value = 0.5 * alpha * d * d;     // eq. 4
  out.gradient = alpha * d * n;        // eq. 5
  if (opt.hessian == HessianForm::gauss_newton) {
    out.hessian = alpha * n * n.transpose();
    return out;
  }
  const double rho_s = std::max(rho, 1e-12);  // p on the centreline with R > r: keep it finite
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  Eigen::Matrix3d Hd = P / rho_s;      // foot point held fixed: this is eq. 6
  if (opt.hessian == HessianForm::exact && !out.at_cap) {
    // the foot point moves with p: ds*/dp = a / (rho g''), a = P c'
    const Eigen::Vector3d a = P * cp.dc;
    const double gpp = a.squaredNorm() / rho_s - n.dot(cp.ddc) - cp.ddr;
    if (gpp > 1e-9 / rho_s) Hd -= a * a.transpose() / (rho_s * rho_s * gpp);
  }
  out.hessian = alpha * (n * n.transpose() + d * Hd);
  return out;
}

}  // namespace cathlab::vessel
