// solver — Newton iteration (assemble, factor, constrained solve, line search) and load stepping.
#include "cathlab/rod/solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cathlab::rod {

namespace {

using MatC = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxConstraints, kMaxConstraints>;
using VecC = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxConstraints, 1>;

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

}  // namespace

Status newton(const RodModel& m, RodData& d, const SolverSettings& s, double lf) {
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
  const double fs = m.force_scale, ts = m.torque_scale;
  double mu = 0.0;
  double energy = assemble(m, d, lf, true);
  if (!std::isfinite(energy)) {
    st.error = "state: energy is not finite at the initial guess";
    return st;
  }
  for (int it = 0; it < s.max_iterations; ++it) {
    // factor, shifting the diagonal until positive definite
    bool ok = d.hess.factor(lo, hi, mu);
    while (!ok) {
      mu = (mu == 0.0) ? 1e-8 : mu * 10.0;
      if (mu > 1e8) break;
      ok = d.hess.factor(lo, hi, mu);
    }
    if (!ok) break;
    if (mu > 0.0) ++st.shifted_factors;
    // unconstrained step, then the constraint correction (eq. 25 via the Schur complement)
    for (int i = lo; i <= hi; ++i) d.rhs[i] = -d.grad[i];
    d.hess.solve(lo, hi, d.rhs, d.step);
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
      const Eigen::LDLT<MatC> ldlt(sc);
      if (ldlt.info() != Eigen::Success) {
        st.error = "constraints: rows are dependent";
        break;
      }
      lam = ldlt.solve(r);
      if (!lam.allFinite()) {
        st.error = "constraints: rows are dependent";
        break;
      }
      for (int k = 0; k < nc; ++k)
        for (int i = lo; i <= hi; ++i) d.step[i] -= lam(k) * d.kinv_bt[k][i];
    }
    for (int k = 0; k < nc; ++k) d.lambda[k] = lam(k);
    // residual of the first-order conditions, g + B^T lambda, and constraint violation
    double res = 0.0;
    for (int i = lo; i <= hi; ++i) d.rhs[i] = d.grad[i];
    for (int k = 0; k < nc; ++k) {
      const LinearConstraint& c = d.constraints[k];
      d.rhs[c.node_a] += lam(k) * c.coef_a;
      if (c.node_b >= 0) d.rhs[c.node_b] += lam(k) * c.coef_b;
    }
    for (int i = lo; i <= hi; ++i) {
      res = std::max(res, d.rhs[i].head<3>().cwiseAbs().maxCoeff() / fs);
      res = std::max(res, d.rhs[i].tail<3>().cwiseAbs().maxCoeff() / ts);
    }
    double viol = 0.0;
    for (int k = 0; k < nc; ++k) viol = std::max(viol, std::abs(row_residual(d.constraints[k], d.pos)) / m.length);
    st.residual = std::max(res, viol);
    if (!std::isfinite(st.residual)) break;
    if (st.residual < std::max(s.tolerance, m.residual_floor)) {
      st.converged = true;
      break;
    }
    ++st.iterations;
    // limit the step, then backtrack on the merit E + lambda.(Bx - b)
    double max_rot = 0.0, max_disp = 0.0;
    double slope = 0.0;
    for (int i = lo; i <= hi; ++i) {
      max_disp = std::max(max_disp, d.step[i].head<3>().norm());
      max_rot = std::max(max_rot, d.step[i].tail<3>().norm());
      slope += d.rhs[i].dot(d.step[i]);
    }
    double t = 1.0;
    if (max_rot > s.max_rotation_step) t = s.max_rotation_step / max_rot;
    if (max_disp > s.max_displacement_step * m.length) t = std::min(t, s.max_displacement_step * m.length / max_disp);
    if (!(slope < 0.0)) {
      // not a descent direction of the merit: make the matrix more positive and retry
      mu = (mu == 0.0) ? 1e-6 : mu * 10.0;
      ++st.line_search_failures;
      if (mu > 1e8) break;
      continue;
    }
    double lam_b = 0.0;  // sum lambda_k B_k . step
    for (int k = 0; k < nc; ++k) lam_b += lam(k) * row_dot(d.constraints[k], d.step);
    const double scale = std::abs(energy) + fs * m.length;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls) {
      for (int i = 0; i <= hi; ++i) {
        d.trial_pos[i] = d.pos[i];
        d.trial_rot[i] = d.rot[i];
        d.trial_spin[i] = d.spin[i];
      }
      for (int i = lo; i <= hi; ++i) {
        d.trial_pos[i] += t * d.step[i].head<3>();
        rotate_left(d.trial_rot[i], t * d.step[i].tail<3>());
        d.trial_spin[i] += t * d.step[i].tail<3>();
      }
      const double et = energy_at(m, d, lf, d.trial_pos, d.trial_rot, d.trial_spin);
      const double dm = (et - energy) + t * lam_b;
      // below round-off of the energy the Armijo test is noise: accept a decrease-predicting step
      if (std::isfinite(et) && (dm <= 1e-4 * t * slope || -t * slope < 1e-13 * scale)) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      ++st.line_search_failures;
      mu = (mu == 0.0) ? 1e-6 : mu * 10.0;
      if (mu > 1e8) break;
      continue;
    }
    for (int i = lo; i <= hi; ++i) {
      d.pos[i] = d.trial_pos[i];
      d.rot[i] = d.trial_rot[i];
      d.spin[i] = d.trial_spin[i];
    }
    if (mu > 0.0) mu = (mu < 1e-7) ? 0.0 : mu * 0.1;
    energy = assemble(m, d, lf, true);
    if (!std::isfinite(energy)) break;
  }
  assemble(m, d, lf, false);
  st.energy = d.elastic_energy + d.potential_energy + d.load_energy;
  st.elastic_energy = d.elastic_energy;
  return st;
}

void place_rigidly(const RodModel& m, RodData& d) {
  const int f = d.first;
  const Mat3 g = d.clamp_rot * d.rot[f].transpose();
  const Vec3 p0 = d.pos[f];
  const Vec3 dphi = logmap(g);
  for (int i = f; i < m.nnode(); ++i) {
    d.pos[i] = d.clamp_pos + g * (d.pos[i] - p0);
    d.rot[i] = g * d.rot[i];
    d.spin[i] += dphi;
  }
  d.rot[f] = d.clamp_rot;
}

Status solve(const RodModel& m, RodData& d, const SolverSettings& s) {
  Status total;
  // clamp ramp: from the entry pose of node `first` to the target
  const Vec3 p_start = d.pos[d.first], p_target = d.clamp_pos;
  const Mat3 r_start = d.rot[d.first], r_target = d.clamp_rot;
  const Vec3 r_delta = logmap(r_start.transpose() * r_target);
  double lf = 0.0;
  double dl = 1.0 / std::max(1, s.load_steps);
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
