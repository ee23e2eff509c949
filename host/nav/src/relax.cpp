// relax — equilibrium on elastic + wall energy.
//
// newton: the paper's relaxation, eq. 25 iterated from the placement guess: block-tridiagonal
// Newton on the rod's public assemble / factor / solve with the wall potential integrated along
// each element. Written here rather than calling rod::newton because the navigation rod has no
// constraint rows and its cost is set by passes over the rod, so the loop is leaner:
//  * the residual is checked right after assembly, before any factorisation (a converged
//    placement costs one assembly, not assembly + factor + solve + a final re-assembly);
//  * the last assembly is the converged state's (strains, energies, gradient are current);
//  * the first factorisation's shift search starts from the last relaxation's shift (same
//    shift as the search from 0, fewer failed factorisations).
// Line search: Armijo on the energy; each trial is followed by a positions-only re-solve at the
// trial rotations (the rod solver's idea) unless plain_newton_iterations > 0 lets the first k
// iterations go without it. The re-solve costs a second assembly + factor per iteration; without
// it Newton needs ~2x the iterations and, measured, lands a snap-through (the Cobra LSA pull-back)
// on the other branch, so the default keeps it from the first iteration (docs/nav.md).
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
  const double fs = m.rod.force_scale, ts = m.rod.torque_scale;
  const double sp = m.rod.force_scale / m.rod.length, sr = m.rod.torque_scale;
  int hint = 0;
  for (int it = 0; it < m.settings.penalty_iterations; ++it) {
    assemble_elastic(st.rodm, d);
    const double e = rod::assemble(st.rodm, d, 1.0, false);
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
    // the same stiffness-scaled shift search as Newton's (0, 1e-3 ... 1e12 x EI/L^3, EI/L): an
    // absolute shift of at most 1e3 could not make a pushed (compressed) span's K_el factor, so the
    // map showed this scheme failing before its first sweep rather than where it goes unstable
    if (factor_min_shift(d.hess, lo, hi, sp, sr, 1e-3, 16, hint) < 0.0) break;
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


// largest scaled force / torque over the free nodes (the rod's residual measure)
double residual(const Model& m, const rod::RodData& d, int lo, int hi) {
  const double fs = m.rod.force_scale, ts = m.rod.torque_scale;
  double res = 0.0;
  for (int i = lo; i <= hi; ++i) {
    res = std::max(res, d.grad[i].head<3>().cwiseAbs().maxCoeff() / fs);
    res = std::max(res, d.grad[i].tail<3>().cwiseAbs().maxCoeff() / ts);
  }
  return res;
}

// positions only at the trial rotations: with the rotations held every strain's y is linear in
// the positions, so one solve relaxes the stiff axial / shear modes that make plain Newton crawl
// when the step turns elements a lot (the idea of the rod solver's trial re-solve). Overwrites
// d.grad / d.hess; false if the position block is not positive definite.
bool relax_positions(const rod::RodModel& rm, rod::RodData& d, int lo, int hi) {
  if (!std::isfinite(rod::assemble_at(rm, d, 1.0, true, d.trial_pos, d.trial_rot, d.trial_spin))) return false;
  for (int i = lo; i <= hi; ++i) {
    d.hess.diag[i].bottomRows<3>().setZero();
    d.hess.diag[i].rightCols<3>().setZero();
    d.hess.diag[i].bottomRightCorner<3, 3>().setIdentity();
    d.hess.off[i].bottomRows<3>().setZero();
    d.hess.off[i].rightCols<3>().setZero();
    d.rhs[i].head<3>() = -d.grad[i].head<3>();
    d.rhs[i].tail<3>().setZero();
  }
  if (!d.hess.factor_solve(lo, hi, 0.0, 0.0, d.rhs, d.rhs)) return false;
  for (int i = lo; i <= hi; ++i)
    if (!d.rhs[i].allFinite()) return false;
  for (int i = lo; i <= hi; ++i) d.trial_pos[i] += d.rhs[i].head<3>();
  return true;
}

rod::Status relax_newton(const Model& m, State& st) {
  rod::RodData& d = st.rod;
  rod::Status status;
  status.load_factor = 1.0;
  const rod::SolverSettings& so = m.solver;
  const int f = d.first, lo = f + 1, hi = m.nnode() - 1;
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
  // shift scales: the rod's global stiffness (EI/L^3 on positions, EI/L on rotations)
  const double sp = m.rod.force_scale / m.rod.length, sr = m.rod.torque_scale;
  const double noise = std::max(so.tolerance, 1e3 * st.rodm.residual_floor);
  const double max_move = so.max_displacement_step * m.rod.length;
  double mu = 0.0, last_step = 1.0;
  double energy = 0.0;
  bool fresh = false;  // d.grad / d.hess belong to the current state
  // re-solve positions at each trial (sticky for this relaxation); from the start when this
  // call has already had to halve a substep (a hard stretch: a snap, a hooked head)
  bool robust = st.report.halvings > 0;
  for (;;) {
    if (!fresh) {
      energy = rod::assemble(st.rodm, d, 1.0, true);
      fresh = true;
      if (!std::isfinite(energy)) break;
      status.residual = residual(m, d, lo, hi);
      if (!std::isfinite(status.residual)) break;
      if (status.residual < so.tolerance) {
        status.converged = true;
        break;
      }
      // a step at round-off of the state with the residual at its noise floor: converged too
      if (last_step < 1e-13 && status.residual < noise) {
        status.converged = true;
        break;
      }
    }
    if (status.iterations >= so.max_iterations) break;
    bool ok = false, searched = false;
    if (mu == 0.0) {
      // first factorisation of this relaxation: 0, 1e-3, 1e-2, ... up to 1e12 (16 grid points)
      const double used = factor_min_shift(d.hess, lo, hi, sp, sr, 1e-3, 16, st.shift_hint);
      if (used < 0.0) break;
      mu = used;
      ok = searched = true;
    }
    // the step comes with the factor (factor_solve: the forward substitution inside the
    // factor's pass), after the shift search from the factor it left
    for (int i = lo; i <= hi; ++i) d.rhs[i] = -d.grad[i];
    if (!ok) ok = d.hess.factor_solve(lo, hi, mu * sp, mu * sr, d.rhs, d.step);
    while (!ok) {
      mu = (mu == 0.0) ? 1e-3 : mu * 10.0;
      if (mu > 1e12) break;
      ok = d.hess.factor_solve(lo, hi, mu * sp, mu * sr, d.rhs, d.step);
    }
    if (!ok) break;
    if (mu > 0.0) ++status.shifted_factors;
    if (searched) d.hess.solve(lo, hi, d.rhs, d.step);
    double max_rot = 0.0, max_disp = 0.0, slope = 0.0, size = 0.0;
    for (int i = lo; i <= hi; ++i) {
      const double dx = d.step[i].head<3>().norm(), dr = d.step[i].tail<3>().norm();
      max_disp = std::max(max_disp, dx);
      max_rot = std::max(max_rot, dr);
      size = std::max({size, dx / m.rod.length, dr});
      slope += d.grad[i].dot(d.step[i]);
    }
    last_step = size;
    ++status.iterations;
    if (!(slope < 0.0)) {
      // not a descent direction: make the matrix more positive and refactor
      mu = (mu == 0.0) ? 1e-2 : mu * 10.0;
      ++status.line_search_failures;
      if (mu > 1e12) break;
      continue;
    }
    // plain Newton first; a relaxation that is still going after a few iterations (a hooked or
    // strongly turned head) switches to re-solving positions at every trial, which the plain
    // iteration lacks (measured on the arch Cobra pull-back: 836 iterations and 13 halvings
    // without it, 7 iterations with it)
    robust = robust || status.iterations > m.settings.plain_newton_iterations;
    double t = 1.0;
    if (max_rot > so.max_rotation_step) t = so.max_rotation_step / max_rot;
    if (max_disp > max_move) t = std::min(t, max_move / max_disp);
    const double scale = std::abs(energy) + m.rod.force_scale * m.rod.length;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      rod::set_trial(d, f, lo, hi, t);
      double et = rod::energy_at(st.rodm, d, 1.0, d.trial_pos, d.trial_rot, d.trial_spin);
      if (robust) {
        for (int i = lo; i <= hi; ++i) d.saved_trial_pos[i] = d.trial_pos[i];
        bool better = relax_positions(st.rodm, d, lo, hi);
        if (better) {
          const double er = rod::energy_at(st.rodm, d, 1.0, d.trial_pos, d.trial_rot, d.trial_spin);
          better = std::isfinite(er) && er <= et;
          if (better) et = er;
        }
        if (!better)
          for (int i = lo; i <= hi; ++i) d.trial_pos[i] = d.saved_trial_pos[i];
      }
      // below round-off of the energy the Armijo test is noise: accept a decrease-predicting step
      if (std::isfinite(et) &&
          (et - energy <= 1e-4 * t * slope || -t * slope < 1e-13 * scale || status.residual < noise)) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      ++status.line_search_failures;
      mu = (mu == 0.0) ? 1e-2 : mu * 10.0;
      if (mu > 1e12) break;
      continue;
    }
    rod::take_trial(d, lo, hi);
    fresh = false;
    // a step the line search or the step limit had to cut is where the rotations lead and the
    // stiff position modes lag: from here on re-solve positions at each trial
    if (t < 1.0) robust = true;
    // Levenberg-Marquardt style: a shifted step cut hard asks for more shift, a full one less
    if (mu > 0.0) {
      if (t < 0.25) mu = std::min(mu * 10.0, 1e10);
      else mu = (mu < 1e-3) ? 0.0 : mu * 0.1;
    }
  }
  if (!fresh) {
    rod::assemble(st.rodm, d, 1.0, false);
  }
  status.energy = d.elastic_energy + d.potential_energy + d.load_energy;
  status.elastic_energy = d.elastic_energy;
  // converged means the last assembly was at this state, with the Hessian: the predictor's K
  st.tangent_ok = status.converged;
  st.tangent_first = f;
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

double factor_min_shift(rod::BlockTridiag& k, int lo, int hi, double sp, double sr, double g1, int kmax, int& hint) {
  auto grid = [g1](int i) {
    if (i <= 0) return 0.0;
    double g = g1;
    for (int j = 1; j < i; ++j) g *= 10.0;
    return g;
  };
  auto try_at = [&](int i) { return k.factor(lo, hi, grid(i) * sp, grid(i) * sr); };
  int i = std::clamp(hint, 0, kmax);
  if (try_at(i)) {
    int good = i;
    bool last_ok = true;
    while (good > 0) {
      if (try_at(good - 1)) {
        --good;
      } else {
        last_ok = false;
        break;
      }
    }
    // the factor arrays hold the last attempt: redo the good one if that attempt failed
    if (!last_ok && !try_at(good)) return -1.0;
    hint = good;
    return grid(good);
  }
  for (++i; i <= kmax; ++i) {
    if (try_at(i)) {
      hint = i;
      return grid(i);
    }
  }
  hint = kmax;
  return -1.0;
}

}  // namespace cathlab::nav
