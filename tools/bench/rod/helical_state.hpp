// helical_state — the bench state shared by newton_bench.cpp and rod_icount.cpp, so that the
// timed and the instruction-counted iteration run on the same rod.
#pragma once

#include <algorithm>

#include "cathlab/rod/solver.hpp"
#include "scenes.hpp"

namespace cathlab::rod::bench {

// n elements in a helical state: every element carries bending, twist and some stretch, so the
// geometric stiffness terms are all non-zero
inline void setup(int n, Variant v, RodModel& m, RodData& d) {
  m = test::straight_rod(n, v, 1.0, 1.0, 4e6);
  make_data(m, d);
  Mat3 r = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  const Vec3 kappa(0.3, 1.0, 0.5);  // per unit length [rad/m]
  for (int i = 0; i <= n; ++i) {
    d.pos[i] = p;
    d.rot[i] = r;
    const double l = m.elem[std::min(i, n - 1)].length;
    p += r * Vec3(l * 1.001, 0, 0);
    r = r * expmap(kappa * l);
  }
  d.force.back() = Vec3(0, -1, 0.5);
}

// this state is not a minimum (its Hessian is indefinite from node ~130 on), so, like the
// solver, shift the diagonal by decades of (force_scale / L, torque_scale) until it factors;
// without this factor() stops at the first bad pivot and solve() runs on a partial factor
inline void find_shift(const RodModel& m, RodData& d, double& sp, double& sr) {
  const int n = m.nnode() - 1;
  assemble(m, d, 1.0, true);
  for (double mu = 0.0; mu < 1e12; mu = (mu == 0.0) ? 1e-3 : mu * 10.0) {
    sp = mu * m.force_scale / m.length;
    sr = mu * m.torque_scale;
    if (d.hess.factor(1, n, sp, sr)) return;
  }
}

}  // namespace cathlab::rod::bench

