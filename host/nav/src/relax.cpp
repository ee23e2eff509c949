// relax — equilibrium on elastic + wall energy.
//
// newton: the paper's relaxation, eq. 25 iterated from the placement guess: rod::newton on
// elastic + wall energy (the wall potential integrated along each element), in the loop shape
// make_model puts in Model::solver. The navigation rod has no constraint rows and its cost is
// set by passes over the rod, so:
//  * test_before_factor: the residual and the iteration limit are checked right after assembly,
//    before any factorisation (a converged placement costs one assembly);
//  * reuse_assembly: the last assembly is the converged state's (strains, energies, gradient
//    and the Hessian the predictor placement uses are current), and a retry after a rejected
//    step refactors the assembly it has;
//  * a shift search from zero starts at the last relaxation's shift (st.shift_hint: the same
//    shift as the search from 0, fewer failed factorisations);
//  * plain_iterations = plain_newton_iterations: the first k iterations go without the rod's
//    positions-only re-solve at each line-search trial, which costs a second assembly + factor
//    per trial; without it at all Newton needs ~2x the iterations and, measured, lands a
//    snap-through (the Cobra LSA pull-back) on the other branch (docs/nav.md). A relaxation
//    in a substep that follows a halving re-solves from the start;
//  * line_search_trials = 30.
// The indefinite (compressed) case is the rod's: shift the diagonal by mu (EI/L^3, EI/L) until
// the factor exists, grow mu when the step is cut hard, let it decay after full steps.
// semi_implicit: the force-penalty scheme the paper contrasts with (Sec. 1): each sweep solves
// K_el dx = -(g_el + g_wall) with the elastic Hessian implicit and the wall force explicit (its
// stiffness alpha is not in the matrix). Kept for the stability map, not for use.
#include <algorithm>
#include <cmath>

#include "stages.hpp"

namespace cathlab::nav {

namespace {

rod::Status relax_semi_implicit(const Model& m, State& st) {
  rod::RodData& d = st.rod;
  rod::Status status;
  const int f = d.first, lo = f + 1, hi = m.nnode() - 1;
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
  const double sp = m.rod.force_scale / m.rod.length, sr = m.rod.torque_scale;
  int hint = 0;
  for (int it = 0; it < m.settings.penalty_iterations; ++it) {
    assemble_elastic(st.rodm, d);
    const double e = rod::assemble(st.rodm, d, 1.0, false);
    if (!std::isfinite(e)) break;
    const double res = rod::residual_max(st.rodm, d.grad, lo, hi);
    status.residual = res;
    if (!std::isfinite(res)) break;
    if (res < m.solver.tolerance) {
      status.converged = true;
      break;
    }
    // the same stiffness-scaled shift search as Newton's (0, 1e-3 ... 1e12 x EI/L^3, EI/L): an
    // absolute shift of at most 1e3 could not make a pushed (compressed) span's K_el factor, so the
    // map showed this scheme failing before its first sweep rather than where it goes unstable
    if (rod::factor_min_shift(d.hess, lo, hi, sp, sr, rod::kFirstShift, rod::kShiftGridPoints, hint) < 0.0) break;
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
  rod::assemble(st.rodm, d, 1.0, false);
  status.energy = d.elastic_energy + d.potential_energy;
  status.elastic_energy = d.elastic_energy;
  return status;
}


rod::Status relax_newton(const Model& m, State& st) {
  // m.solver carries nav's loop shape (make_model); a call that has already had to halve a
  // substep (a hard stretch: a snap, a hooked head) re-solves positions from the first trial
  rod::SolverSettings so = m.solver;
  if (st.report.halvings > 0) so.plain_iterations = 0;
  const rod::Status status = rod::newton(st.rodm, st.rod, so, 1.0, &st.shift_hint);
  const rod::RodData& d = st.rod;
  // converged means the last assembly was at this state, with the Hessian: the predictor's K
  st.tangent_ok = status.converged;
  st.tangent_first = d.first;
  // no wall potential at any sample and the residual with margin for a rotation of the frame
  // (the max-norm of a rotated vector grows by at most sqrt 3)
  st.free_equilibrium = status.converged && d.potential_energy == 0.0 && status.residual < 0.5 * so.tolerance;
  return status;
}

}  // namespace

rod::Status relax(const Model& m, State& st) {
  rod::RodData& d = st.rod;
  d.clamped = true;
  if (m.settings.relaxation == Relaxation::semi_implicit) {
    st.tangent_ok = false;
    st.free_equilibrium = false;
    return relax_semi_implicit(m, st);
  }
  return relax_newton(m, st);
}

}  // namespace cathlab::nav
