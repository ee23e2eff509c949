// relax — equilibrium on elastic + wall energy.
//
// newton: the paper's relaxation, eq. 25 iterated from the placement guess (rod::newton: block-
// tridiagonal Newton with the wall potential integrated along each element, line search).
// semi_implicit: the force-penalty scheme the paper contrasts with (Sec. 1): each sweep solves
// K_el dx = -(g_el + g_wall) with the elastic Hessian implicit and the wall force explicit (its
// stiffness alpha is not in the matrix). Kept for the stability map, not for use.
#include <algorithm>
#include <cmath>

#include "stages.hpp"

namespace cathlab::nav {

namespace {

rod::Status relax_semi_implicit(const Model& m, State& st, WallPotential& wall) {
  rod::RodData& d = st.rod;
  rod::Status status;
  const int f = d.first, lo = f + 1, hi = m.nnode() - 1;
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
  const double fs = m.rod.force_scale, ts = m.rod.torque_scale;
  for (int it = 0; it < m.settings.penalty_iterations; ++it) {
    d.potential = nullptr;
    rod::assemble(m.rod, d, 1.0, true);
    d.potential = &wall;
    const double e = rod::assemble(m.rod, d, 1.0, false);
    if (!std::isfinite(e)) break;
    double res = 0.0;
    for (int i = lo; i <= hi; ++i) {
      res = std::max(res, d.grad[i].head<3>().cwiseAbs().maxCoeff() / fs);
      res = std::max(res, d.grad[i].tail<3>().cwiseAbs().maxCoeff() / ts);
    }
    status.residual = res;
    if (!std::isfinite(res)) break;
    if (res < m.solver.tolerance) {
      status.converged = true;
      break;
    }
    double shift = 0.0;
    bool ok = d.hess.factor(lo, hi, shift);
    while (!ok && shift < 1e3) {
      shift = (shift == 0.0) ? 1e-8 : shift * 10.0;
      ok = d.hess.factor(lo, hi, shift);
    }
    if (!ok) break;
    for (int i = lo; i <= hi; ++i) d.rhs[i] = -d.grad[i];
    d.hess.solve(lo, hi, d.rhs, d.step);
    double mx = 0.0, mr = 0.0;
    for (int i = lo; i <= hi; ++i) {
      mx = std::max(mx, d.step[i].head<3>().norm());
      mr = std::max(mr, d.step[i].tail<3>().norm());
    }
    double t = 1.0;
    if (mx > m.settings.max_newton_move_m) t = m.settings.max_newton_move_m / mx;
    if (mr > m.settings.max_newton_rotation_rad) t = std::min(t, m.settings.max_newton_rotation_rad / mr);
    for (int i = lo; i <= hi; ++i) {
      d.pos[i] += t * d.step[i].head<3>();
      rod::rotate_left(d.rot[i], t * d.step[i].tail<3>());
      d.spin[i] += t * d.step[i].tail<3>();
    }
    ++status.iterations;
  }
  rod::assemble(m.rod, d, 1.0, false);
  status.energy = d.elastic_energy + d.potential_energy;
  status.elastic_energy = d.elastic_energy;
  return status;
}

}  // namespace

rod::Status relax(const Model& m, State& st, WallPotential& wall) {
  rod::RodData& d = st.rod;
  d.potential = &wall;
  d.gauss_points = m.settings.gauss_points;
  d.clamped = true;
  wall.begin_passes((m.nnode() - 1 - d.first) * std::clamp(d.gauss_points, 1, 4));
  if (m.settings.relaxation == Relaxation::semi_implicit) return relax_semi_implicit(m, st, wall);
  return rod::newton(m.rod, d, m.solver, 1.0);
}

}  // namespace cathlab::nav
