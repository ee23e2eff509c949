// solver — Newton iteration (assemble, factor, constrained solve, line search) and load stepping.
#include "cathlab/rod/solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#ifdef ROD_TRACE
#include <cstdio>
#endif

namespace cathlab::rod {

namespace {

using MatC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxConstraints, kMaxConstraints>;
using VecC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxConstraints, 1>;

// the search for a factor tries mu = 0, kFirstShift, 10x that, ... up to kMaxShift, the top of
// the kShiftGridPoints-step grid factor_min_shift walks
constexpr double kMaxShift = 1e12;
constexpr double kRetryShift = 1e-2;   // the first shift after a step that was no descent or failed its line search
constexpr double kMaxCutShift = 1e10;  // the most a hard-cut step grows the shift to
constexpr double kHardCut = 0.25;      // a step cut below this fraction asks for more shift
constexpr double kArmijo = 1e-4;       // sufficient decrease, of the predicted one
constexpr double kEnergyRoundOff = 1e-13;  // [1] a predicted decrease below this of the energy scale is noise
constexpr double kRoundOffStep = 1e-13;    // [1] a Newton step below this (|dp|/L, |dphi|) is at round-off
constexpr double kNoiseOverRoundOff = 1e3;  // the residual's noise floor over its round-off level

// B_k . x for a step x (both parts)
inline double row_dot(const LinearConstraint& c, const std::vector<Vec6>& x) {
  double r = c.coef_a.dot(x[c.node_a]);
  if (c.node_b >= 0) r += c.coef_b.dot(x[c.node_b]);
  return r;
}

// value - B_k,pos . p: what the step must add along the row
inline double row_residual(const LinearConstraint& c, const std::vector<Vec3>& pos) {
  double r = c.value - c.coef_a.head<3>().dot(pos[c.node_a]);
  if (c.node_b >= 0) r -= c.coef_b.head<3>().dot(pos[c.node_b]);
  return r;
}

const char* check_constraints(const RodModel& m, const RodData& d, int free_lo) {
  if (static_cast<int>(d.constraints.size()) > kMaxConstraints) return "constraints: more than kMaxConstraints rows";
  for (const LinearConstraint& c : d.constraints) {
    if (c.node_a < free_lo || c.node_a >= m.nnode()) return "constraints: node_a outside the free nodes";
    if (c.node_b != -1 && (c.node_b < free_lo || c.node_b >= m.nnode()))
      return "constraints: node_b outside the free nodes";
    if (!c.coef_a.allFinite() || !c.coef_b.allFinite() || !std::isfinite(c.value))
      return "constraints: non-finite coefficient";
  }
  return nullptr;
}

// sum of squared scaled residuals g + B^T lambda (d.grad must be current) and violations
double residual_merit(const RodModel& m, const RodData& d, const VecC& lam, int lo, int hi,
                      const std::vector<Vec3>& pos) {
  double r2 = 0.0;
  for (int i = lo; i <= hi; ++i) {
    Vec6 r = d.grad[i];
    for (int k = 0; k < static_cast<int>(d.constraints.size()); ++k) {
      const LinearConstraint& c = d.constraints[k];
      if (c.node_a == i) r += lam(k) * c.coef_a;
      if (c.node_b == i) r += lam(k) * c.coef_b;
    }
    r2 += r.head<3>().squaredNorm() / (m.force_scale * m.force_scale) +
          r.tail<3>().squaredNorm() / (m.torque_scale * m.torque_scale);
  }
  for (const LinearConstraint& c : d.constraints) {
    const double v = row_residual(c, pos) / m.length;
    r2 += v * v;
  }
  return r2;
}

// positions only, rotations held: with R fixed every strain's y is linear in p, so one solve
// minimises the elastic + dead-load energy over positions exactly (the stiff axial/shear modes
// that make plain Newton crawl through large rotations are relaxed at each trial). Assembles at
// the trial into d.grad / d.hess; false (trial_pos partly moved or not) if that assembly is not
// finite or the position block is not positive definite.
bool relax_positions(const RodModel& m, RodData& d, double lf, int lo, int hi) {
  if (!std::isfinite(assemble_at(m, d, lf, true, d.trial_pos, d.trial_rot, d.trial_spin))) return false;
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
  // constraint rows with a position part are restored exactly (rotation parts: held anyway)
  int rows[kMaxConstraints];
  int nr = 0;
  for (int k = 0; k < static_cast<int>(d.constraints.size()); ++k) {
    const LinearConstraint& c = d.constraints[k];
    if (c.coef_a.head<3>().squaredNorm() + (c.node_b >= 0 ? c.coef_b.head<3>().squaredNorm() : 0.0) > 0.0)
      rows[nr++] = k;
  }
  if (nr > 0) {
    auto pos_part = [](const Vec6& v) {
      Vec6 r = v;
      r.tail<3>().setZero();
      return r;
    };
    MatC sc(nr, nr);
    VecC r(nr);
    for (int a = 0; a < nr; ++a) {
      const LinearConstraint& c = d.constraints[rows[a]];
      std::vector<Vec6>& y = d.kinv_bt[a];
      for (int i = lo; i <= hi; ++i) y[i].setZero();
      y[c.node_a] += pos_part(c.coef_a);
      if (c.node_b >= 0) y[c.node_b] += pos_part(c.coef_b);
      d.hess.solve(lo, hi, y, y);
      r(a) = row_dot(c, d.rhs) - row_residual(c, d.trial_pos);
    }
    for (int a = 0; a < nr; ++a)
      for (int b = 0; b < nr; ++b) sc(a, b) = row_dot(d.constraints[rows[a]], d.kinv_bt[b]);
    const Eigen::PartialPivLU<MatC> lu(sc);
    const VecC lam = lu.solve(r);
    if (!lam.allFinite()) return false;
    for (int a = 0; a < nr; ++a)
      for (int i = lo; i <= hi; ++i) d.rhs[i] -= lam(a) * d.kinv_bt[a][i];
  }
  for (int i = lo; i <= hi; ++i) {
    if (!d.rhs[i].allFinite()) return false;
  }
  for (int i = lo; i <= hi; ++i) d.trial_pos[i] += d.rhs[i].head<3>();
  return true;
}

}  // namespace

Status newton(const RodModel& m, RodData& d, const SolverSettings& s, double lf, int* shift_hint) {
  Status st;
  st.load_factor = lf;
  const int hi = m.nnode() - 1;
  if (d.first < 0 || d.first >= hi) {
    st.error = "first: the active range needs at least one element";
    return st;
  }
  if (d.clamped) {
    d.pos[d.first] = d.clamp_pos;
    d.rot[d.first] = d.clamp_rot;
  }
  const int lo = d.clamped ? d.first + 1 : d.first;
  if ((st.error = check_constraints(m, d, lo)) != nullptr) return st;
  const int nc = static_cast<int>(d.constraints.size());
  const double fs = m.force_scale;
  bool torques = false;
  for (int i = lo; i <= hi; ++i) torques = torques || d.torque[i].squaredNorm() > 0.0;
  // the shift is scaled to the rod's global stiffness (EI/L^3 on positions, EI/L on rotations),
  // not to diag(K): the axial EA/l there would freeze every translation
  const double sp = fs / m.length, sr = m.torque_scale;
  // the residual of a stiff rod cannot drop below eps * EA/l * L, while the step it implies does
  const double noise = std::max(s.tolerance, kNoiseOverRoundOff * m.residual_floor);
  const bool early = s.test_before_factor && nc == 0;
  double mu = 0.0;
  double energy = 0.0, r0 = 0.0;  // of the last assembly (r0: its gradient's residual, nc == 0)
  bool fresh = false;        // no step taken since the last assembly (reuse_assembly)
  double last_step = 1.0;    // [1] size of the last Newton step (the round-off stop of `early`)
  bool relax = s.relax_positions && s.plain_iterations <= 0;  // re-solve positions at each trial
  for (int it = 0;; ++it) {
    if (!(s.reuse_assembly && fresh)) {
      energy = assemble(m, d, lf, true);
      fresh = true;
      if (!std::isfinite(energy)) {
        if (it == 0) st.error = "state: energy is not finite at the initial guess";
        break;
      }
      if (nc == 0) {
        // without constraint rows the residual is the gradient alone: test it before factoring,
        // so the converged (last) iteration of every call costs an assembly, not also a factor
        // and a solve (the same test as after the factor, which then only runs with constraints)
        r0 = residual_max(m, d.grad, lo, hi);
        if (early) {
          st.residual = r0;
          if (!std::isfinite(r0)) break;
        }
        if (r0 < s.tolerance) {
          st.residual = r0;
          st.converged = true;
          break;
        }
        if (early && last_step < kRoundOffStep && r0 < noise) {
          st.converged = true;
          break;
        }
      }
    }
    if (early && st.iterations >= s.max_iterations) break;
    bool ok = false, solved = false;
    if (torques) {
      // dead torques: the trivialised gradient moves as G(exp(a) M) = G + (H - [G]/2) a, so the
      // exact Newton matrix has -[lf tau_i]/2 on each loaded rotation block (non-symmetric, and
      // its symmetric part may be indefinite where the equilibrium is fine): block LU, and the
      // line search below works on the residual norm instead of the energy
      for (int i = lo; i <= hi; ++i) d.hess.rot_extra[i] = -0.5 * hat(lf * d.torque[i]);
      ok = d.hess.factor_lu(lo, hi, mu * sp, mu * sr);
      while (!ok) {
        mu = (mu == 0.0) ? kFirstShift : mu * 10.0;
        if (mu > kMaxShift) break;
        ok = d.hess.factor_lu(lo, hi, mu * sp, mu * sr);
      }
    } else if (shift_hint != nullptr && mu == 0.0) {
      // the same grid as the search below, downward from the caller's last answer (fewer failed
      // factorisations where the matrix stays indefinite from call to call); the step is solved
      // below, from the factor it leaves
      const double used = factor_min_shift(d.hess, lo, hi, sp, sr, kFirstShift, kShiftGridPoints, *shift_hint);
      ok = used >= 0.0;
      if (ok) mu = used;
    } else {
      // factor, shifting the diagonal until positive definite; the unconstrained step comes
      // with it (factor_solve: the forward substitution inside the factor's pass)
      for (int i = lo; i <= hi; ++i) d.rhs[i] = -d.grad[i];
      ok = d.hess.factor_solve(lo, hi, mu * sp, mu * sr, d.rhs, d.step);
      while (!ok) {
        mu = (mu == 0.0) ? kFirstShift : mu * 10.0;
        if (mu > kMaxShift) break;
        ok = d.hess.factor_solve(lo, hi, mu * sp, mu * sr, d.rhs, d.step);
      }
      solved = ok;
    }
    if (!ok) break;
    ++st.factorizations;
    if (mu > 0.0) ++st.shifted_factors;
    // unconstrained step (unless factor_solve made it), then the constraint correction (eq. 25
    // via the Schur complement)
    if (!solved) {
      for (int i = lo; i <= hi; ++i) d.rhs[i] = -d.grad[i];
      d.hess.solve(lo, hi, d.rhs, d.step);
    }
    VecC lam = VecC::Zero(nc);
    if (nc > 0) {
      MatC sc(nc, nc);
      VecC r(nc);
      for (int k = 0; k < nc; ++k) {
        std::vector<Vec6>& y = d.kinv_bt[k];
        for (int i = lo; i <= hi; ++i) y[i].setZero();
        const LinearConstraint& c = d.constraints[k];
        y[c.node_a] += c.coef_a;
        if (c.node_b >= 0) y[c.node_b] += c.coef_b;
        d.hess.solve(lo, hi, y, y);
        r(k) = row_dot(c, d.step) - row_residual(c, d.pos);
      }
      for (int k = 0; k < nc; ++k)
        for (int j = 0; j < nc; ++j) sc(k, j) = row_dot(d.constraints[k], d.kinv_bt[j]);
      const Eigen::PartialPivLU<MatC> lu(sc);
      lam = lu.solve(r);
      if (!lam.allFinite() || std::abs(sc.determinant()) < 1e-300) {
        st.error = "constraints: rows are dependent";
        break;
      }
      for (int k = 0; k < nc; ++k)
        for (int i = lo; i <= hi; ++i) d.step[i] -= lam(k) * d.kinv_bt[k][i];
    }
    for (int k = 0; k < nc; ++k) d.lambda[k] = lam(k);
    // residual of the first-order conditions, g + B^T lambda (into d.rhs; without rows: the
    // gradient, r0), and constraint violation
    double res = r0;
    if (nc > 0) {
      for (int i = lo; i <= hi; ++i) d.rhs[i] = d.grad[i];
      for (int k = 0; k < nc; ++k) {
        const LinearConstraint& c = d.constraints[k];
        d.rhs[c.node_a] += lam(k) * c.coef_a;
        if (c.node_b >= 0) d.rhs[c.node_b] += lam(k) * c.coef_b;
      }
      res = residual_max(m, d.rhs, lo, hi);
    }
    const std::vector<Vec6>& kkt = nc > 0 ? d.rhs : d.grad;
    double viol = 0.0;
    for (int k = 0; k < nc; ++k) viol = std::max(viol, std::abs(row_residual(d.constraints[k], d.pos)) / m.length);
    double step_size = 0.0;  // [1] largest |dp|/L or |dphi| of the Newton step
    for (int i = lo; i <= hi; ++i)
      step_size = std::max({step_size, d.step[i].head<3>().norm() / m.length, d.step[i].tail<3>().norm()});
    last_step = step_size;
    if (!early) {
      st.residual = std::max(res, viol);
      if (!std::isfinite(st.residual)) break;
      // a residual below tolerance, or a Newton step at round-off of the state with the
      // residual at its noise floor
      if (st.residual < s.tolerance || (step_size < kRoundOffStep && st.residual < noise)) {
        st.converged = true;
        break;
      }
    }
    if (!early && st.iterations >= s.max_iterations) break;
    ++st.iterations;
#ifdef ROD_TRACE
    std::fprintf(stderr, "it %d res %.3e mu %.1e E %.9e\n", st.iterations, st.residual, mu, energy);
#endif
    // limit the step, then backtrack on the merit E + lambda.(Bx - b)
    double max_rot = 0.0, max_disp = 0.0;
    double slope = 0.0;
    for (int i = lo; i <= hi; ++i) {
      max_disp = std::max(max_disp, d.step[i].head<3>().norm());
      max_rot = std::max(max_rot, d.step[i].tail<3>().norm());
      slope += kkt[i].dot(d.step[i]);
    }
    if (!torques && !(slope < 0.0)) {
      // not a descent direction of the merit: make the matrix more positive and retry
      mu = (mu == 0.0) ? kRetryShift : mu * 10.0;
      ++st.line_search_failures;
      if (mu > kMaxShift) break;
      continue;
    }
    // a call still going after plain_iterations turns the re-solve on (sticky)
    relax = relax || (s.relax_positions && st.iterations > s.plain_iterations);
    double t = 1.0;
    if (max_rot > s.max_rotation_step) t = s.max_rotation_step / max_rot;
    if (max_disp > s.max_displacement_step * m.length) t = std::min(t, s.max_displacement_step * m.length / max_disp);
    const double rr0 = torques ? residual_merit(m, d, lam, lo, hi, d.pos) : 0.0;
    double lam_b = 0.0;  // sum lambda_k B_k . step
    for (int k = 0; k < nc; ++k) lam_b += lam(k) * row_dot(d.constraints[k], d.step);
    const double scale = std::abs(energy) + fs * m.length;
    bool accepted = false;
    for (int ls = 0; ls < s.line_search_trials; ++ls) {
      set_trial(d, d.first, lo, hi, t);
      double et = energy_at(m, d, lf, d.trial_pos, d.trial_rot, d.trial_spin);
      if (relax) {
        for (int i = lo; i <= hi; ++i) d.saved_trial_pos[i] = d.trial_pos[i];
        bool better = relax_positions(m, d, lf, lo, hi);
        if (better) {
          const double er = energy_at(m, d, lf, d.trial_pos, d.trial_rot, d.trial_spin);
          better = std::isfinite(er) && er <= et;
          if (better) et = er;
        }
        if (!better)
          for (int i = lo; i <= hi; ++i) d.trial_pos[i] = d.saved_trial_pos[i];
      }
      if (torques) {
        // Armijo on |r|^2 along the exact Newton direction (slope -2 |r|^2)
        const double er = assemble_at(m, d, lf, false, d.trial_pos, d.trial_rot, d.trial_spin);
        const double rr = std::isfinite(er) ? residual_merit(m, d, lam, lo, hi, d.trial_pos) : er;
        // at the noise floor of the residual the Armijo test is noise: take the Newton step
        if (std::isfinite(rr) && (rr <= (1.0 - kArmijo * t) * rr0 || st.residual < noise)) {
          accepted = true;
          break;
        }
        t *= 0.5;
        continue;
      }
      const double dm = (et - energy) + t * lam_b;
      // below round-off of the energy the Armijo test is noise: accept a decrease-predicting step
      if (std::isfinite(et) && (dm <= kArmijo * t * slope || -t * slope < kEnergyRoundOff * scale ||
                                st.residual < noise)) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      ++st.line_search_failures;
      mu = (mu == 0.0) ? kRetryShift : mu * 10.0;
      if (mu > kMaxShift) break;
      continue;
    }
    take_trial(d, lo, hi);
    fresh = false;
    // a step the line search or the step limit had to cut is where the rotations lead and the
    // stiff position modes lag: from here on re-solve positions at each trial
    if (t < 1.0 && s.relax_positions) relax = true;
    // Levenberg-Marquardt style: an indefinite matrix whose shifted step had to be cut hard
    // asks for more shift (a smaller, better-aimed step); a full step lets the shift decay
    if (mu > 0.0) {
      if (t < kHardCut) mu = std::min(mu * 10.0, kMaxCutShift);  // cut by the line search or the step limit
      else mu = (mu < kFirstShift) ? 0.0 : mu * 0.1;
    }
  }
  if (!(s.reuse_assembly && fresh)) assemble(m, d, lf, false);
  st.energy = d.elastic_energy + d.potential_energy + d.load_energy;
  st.elastic_energy = d.elastic_energy;
  return st;
}

void place_rigidly(const RodModel& m, RodData& d) {
  // a proper rotation (exp of its log) and rotate_left's polar correction, so that thousands of
  // rigid moves in a row do not let the node rotations drift off SO(3): g M with a slightly
  // non-orthogonal g compounds (nav moves a free catheter like this every substep; ~1300 such
  // moves in its Y-tube walk leave a matrix no shift factors)
  const int f = d.first;
  const Vec3 dphi = logmap(d.clamp_rot * d.rot[f].transpose());
  const Mat3 g = expmap(dphi);
  const Vec3 p0 = d.pos[f];
  for (int i = f; i < m.nnode(); ++i) {
    d.pos[i] = d.clamp_pos + g * (d.pos[i] - p0);
    rotate_left(d.rot[i], dphi);
    d.spin[i] += dphi;
  }
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
}

Status solve(const RodModel& m, RodData& d, const SolverSettings& s) {
  Status total;
  // clamp ramp: from the entry pose of node `first` to the target
  const Vec3 p_start = d.pos[d.first], p_target = d.clamp_pos;
  const Mat3 r_start = d.rot[d.first], r_target = d.clamp_rot;
  const Vec3 r_delta = logmap(r_start.transpose() * r_target);
  double lf = 0.0;
  const double dl0 = 1.0 / std::max(1, s.load_steps);
  double dl = dl0;
  int cuts = 0;
  while (lf < 1.0) {
    const double target = std::min(1.0, lf + dl);
    if (d.clamped) {
      d.clamp_pos = p_start + target * (p_target - p_start);
      d.clamp_rot = (target >= 1.0) ? r_target : Mat3(r_start * expmap(target * r_delta));
    }
    d.saved_pos = d.pos;  // sizes equal: no allocation
    d.saved_rot = d.rot;
    d.saved_spin = d.spin;
    const Status st = newton(m, d, s, target);
    total.iterations += st.iterations;
    total.shifted_factors += st.shifted_factors;
    total.factorizations += st.factorizations;
    total.line_search_failures += st.line_search_failures;
    total.residual = st.residual;
    total.energy = st.energy;
    total.elastic_energy = st.elastic_energy;
    if (st.error != nullptr) {
      total.error = st.error;
      return total;
    }
    if (st.converged) {
      lf = target;
      ++total.load_increments;
      dl = std::min(2.0 * dl, dl0);  // after a cut, grow back toward the planned increment
      continue;
    }
    d.pos = d.saved_pos;
    d.rot = d.saved_rot;
    d.spin = d.saved_spin;
    ++total.cuts;
    if (++cuts > s.max_cuts) break;
    dl *= 0.5;
  }
  total.load_factor = lf;
  total.converged = (lf >= 1.0);
  if (d.clamped && !total.converged) {  // leave the clamp where the state is
    d.clamp_pos = d.pos[d.first];
    d.clamp_rot = d.rot[d.first];
  }
  if (!total.converged) {
    assemble(m, d, lf, false);
    total.energy = d.elastic_energy + d.potential_energy + d.load_energy;
    total.elastic_energy = d.elastic_energy;
  }
  return total;
}

}  // namespace cathlab::rod
