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
#include "stages.hpp"

namespace cathlab::nav {

namespace {

void apply_step(const Model& m, rod::RodData& d, int lo, int hi) {
  (void)m;
  for (int i = lo; i <= hi; ++i) {
    d.pos[i] += d.step[i].head<3>();
    rod::rotate_left(d.rot[i], d.step[i].tail<3>());
    d.spin[i] += d.step[i].tail<3>();
  }
}

}  // namespace

void place(const Model& m, State& st, const rod::Vec6& x1) {
  rod::RodData& d = st.rod;
  const int f = d.first, lo = f + 1, hi = m.nnode() - 1;
  switch (m.settings.placement) {
    case Placement::none:
      break;
    case Placement::rigid:
      rod::place_rigidly(m.rod, d);
      break;
    case Placement::tangential: {
      // elastic Hessian only: contact enters as the tangent-plane restriction
      const rod::ExternalPotential* pot = d.potential;
      d.potential = nullptr;
      rod::assemble(m.rod, d, 1.0, true);
      d.potential = pot;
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
      double shift = 0.0;
      bool ok = k.factor(lo, hi, shift);
      while (!ok && shift < 1e3) {
        shift = (shift == 0.0) ? 1e-8 : shift * 10.0;
        ok = k.factor(lo, hi, shift);
      }
      if (ok) {
        k.solve(lo, hi, d.rhs, d.step);
        bool finite = true;
        for (int i = lo; i <= hi && finite; ++i) finite = d.step[i].allFinite();
        if (finite) apply_step(m, d, lo, hi);
      }
      break;
    }
  }
  d.pos[f] = d.clamp_pos;
  d.rot[f] = d.clamp_rot;
}

}  // namespace cathlab::nav
