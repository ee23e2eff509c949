// place — the placement guess before relaxation (paper Sec. 5).
//
// Tangential placement (eqs. 26-30): a node j touching the wall may only slide in the tangent
// plane, dx_j = a_j u_j + b_j v_j (eq. 26); its rotation is free. With x = A y (eq. 27) the
// increment minimises 1/2 x^T K x, K the elastic Hessian, subject to the prescribed increment
// y_1 = x_1 of the insertion node (eq. 28), i.e. y_2 = -Kbar_22^{-1} Kbar_21 y_1 (eq. 30).
// Instead of the 6x5 blocks A_j we keep 6 unknowns per node and project: for a touching node
// the blocks become P_j K P_j with P_j = diag(I - n n^T, I), and the normal unknown gets its
// own decoupled row (scaled like the node's stiffness) with a zero right-hand side, so its
// solution is 0 — the same y as eq. 30, and the matrix stays block-tridiagonal (O(n)).
// Predictor (opt-in, Placement::predictor): where the last substep converged, its final
// assembly left the full Hessian of eq. 25 (elastic with geometric stiffness + the wall's alpha
// terms) at that equilibrium in the rod's matrix. The same minimisation with that K instead of the elastic one
// and without the tangent restriction, y_2 = -K_22^{-1} K_21 y_1, is the first-order
// continuation of the equilibrium in the insertion increment: contact enters through the wall
// stiffness, the guess is off by O(|y_1|^2), and it costs one factorisation and one solve (no
// assembly, no wall query). Fed-in or withdrawn nodes lie straight in the sheath, so the increment
// is applied to the old insertion node (whose coupling block is in the matrix) and the sheath
// span moves with it rigidly.
// Departure: K has no wall term, so a span that is free (or under compression, where the
// geometric stiffness softens K) can swing far in the guess, through the wall. We keep the
// guess only if it lowers the total energy (elastic + wall) below that of the trivial guess that
// moves the insertion node alone; otherwise relaxation starts from the trivial guess.
#include <algorithm>
#include <cmath>

#include "stages.hpp"

namespace cathlab::nav {

namespace {

void apply_step(rod::RodData& d, int lo, int hi) {
  for (int i = lo; i <= hi; ++i) {
    d.pos[i] += d.step[i].head<3>();
    rod::rotate_left(d.rot[i], d.step[i].tail<3>());
    d.spin[i] += d.step[i].tail<3>();
  }
}

}  // namespace

// the predictor; false (nothing changed) if the last equilibrium's matrix is not at hand
bool predict(const Model& m, State& st, const rod::Vec6& x1, int old_first) {
  rod::RodData& d = st.rod;
  const int F = old_first, lo = F + 1, hi = m.nnode() - 1;
  if (!st.tangent_ok || st.tangent_first != F || lo > hi) return false;
  st.tangent_ok = false;  // the matrix is used once: the state moves now
  rod::BlockTridiag& k = d.hess;
  double shift = 0.0;
  bool ok = k.factor(lo, hi);
  while (!ok && shift < 1e3) {
    shift = (shift == 0.0) ? 1e-8 : shift * 10.0;
    ok = k.factor(lo, hi, shift * m.rod.force_scale / m.rod.length, shift * m.rod.torque_scale);
  }
  if (!ok) return false;
  for (int i = lo; i <= hi; ++i) d.rhs[i].setZero();
  d.rhs[lo] = -(k.off[F].transpose() * x1);
  k.solve(lo, hi, d.rhs, d.step);
  for (int i = lo; i <= hi; ++i)
    if (!d.step[i].allFinite()) return false;
  // the sheath span (fed-in nodes and the old insertion node) moves with the insertion node
  const int f = d.first;
  for (int i = std::min(f, F); i <= std::min(F, hi); ++i) d.step[i] = x1;
  apply_step(d, std::min(f, F), hi);
  return true;
}

void assemble_elastic(const rod::RodModel& rm, rod::RodData& d) {
  const rod::ExternalPotential* wall = d.potential;
  d.potential = nullptr;
  rod::assemble(rm, d, 1.0, true);
  d.potential = wall;
}

void place(const Model& m, State& st, const rod::Vec6& x1, int old_first) {
  rod::RodData& d = st.rod;
  const int f = d.first, lo = f + 1, hi = m.nnode() - 1;
  Placement how = m.settings.placement;
  if (how == Placement::predictor) {
    if (predict(m, st, x1, old_first)) how = Placement::none;  // done
    else how = Placement::tangential;
  }
  st.tangent_ok = false;
  switch (how) {
    case Placement::predictor:
    case Placement::none:
      break;
    case Placement::rigid:
      rod::place_rigidly(st.rodm, d);
      break;
    case Placement::tangential: {
      // elastic Hessian only: contact enters as the tangent-plane restriction
      assemble_elastic(st.rodm, d);
      rod::BlockTridiag& k = d.hess;
      for (int i = lo; i <= hi; ++i) d.rhs[i].setZero();
      d.rhs[lo] = -(k.off[f].transpose() * x1);  // -K_21 y_1
      for (int j = lo; j <= hi; ++j) {
        if (!st.contact[j]) continue;
        const rod::Vec3 n = st.wall_n[j];
        rod::Mat6 p = rod::Mat6::Identity();
        p.topLeftCorner<3, 3>() -= n * n.transpose();
        const double scale = std::max(k.diag[j].topLeftCorner<3, 3>().trace() / 3.0, 1e-300);
        k.diag[j] = p * k.diag[j] * p;
        k.diag[j].topLeftCorner<3, 3>() += scale * n * n.transpose();
        if (j < hi) k.off[j] = p * k.off[j];
        if (j > lo) k.off[j - 1] = k.off[j - 1] * p;
        d.rhs[j] = p * d.rhs[j];
      }
      // 0, 1e-8, ..., 1e3 on the positions (12 grid points)
      const bool ok = rod::factor_min_shift(k, lo, hi, 1.0, 0.0, 1e-8, 12, st.placement_shift_hint) >= 0.0;
      if (ok) {
        k.solve(lo, hi, d.rhs, d.step);
        bool finite = true;
        for (int i = lo; i <= hi && finite; ++i) finite = d.step[i].allFinite();
        if (finite) {
          // the trivial guess in the rod's trial arrays, then compare energies (elastic + wall)
          rod::copy_to_trial(d, f, hi);
          d.trial_pos[f] = d.clamp_pos;
          d.trial_rot[f] = d.clamp_rot;
          const double e_trivial = rod::energy_at(st.rodm, d, 1.0, d.trial_pos, d.trial_rot, d.trial_spin);
          apply_step(d, lo, hi);
          d.pos[f] = d.clamp_pos;
          d.rot[f] = d.clamp_rot;
          const double e_placed = rod::energy_at(st.rodm, d, 1.0, d.pos, d.rot, d.spin);
          if (!(e_placed <= e_trivial)) {
            rod::take_trial(d, lo, hi);
            ++st.placement_rejects;
          }
        }
      }
      break;
    }
  }
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
}

bool move_rigidly_if_free(State& st, const WallPotential& wall) {
  rod::place_rigidly(st.rodm, st.rod);  // rigid with the insertion node, kept on SO(3)
  return wall.certainly_free(st.rod, st.rodm);
}

}  // namespace cathlab::nav
