// solver — damped Newton on the rod energy with a line search, and load stepping around it.
//
// One Newton step is the paper's eq. 25 with K the Hessian, L = -gradient and B x = b the
// linearised constraints, solved without forming the KKT matrix: with the block-tridiagonal
// Cholesky of K (O(n)), Y = K^{-1} B^T (m solves), lambda = (B Y)^{-1} (B K^{-1} L - b),
// x = K^{-1} L - Y lambda. The clamped insertion node is eliminated (its 6 DOFs left out, as the
// paper suggests for b = 0). Indefinite K (buckling, saddles) is shifted by mu diag(K) until the
// factor exists; the step is cut back (Armijo on E + lambda.(Bx - b)) and limited in rotation.
// Nothing in the loop throws or allocates; failures are counted in the status.
#pragma once

#include <algorithm>

#include "cathlab/rod/assemble.hpp"

namespace cathlab::rod {

// Newton's diagonal shift mu (times EI/L^3 on positions, EI/L on rotations) is searched on the
// grid 0, kFirstShift, 10x that, ..., kShiftGridPoints steps (up to 1e12): factor_min_shift's
// g1 and kmax for the same search
inline constexpr double kFirstShift = 1e-3;
inline constexpr int kShiftGridPoints = 16;

struct SolverSettings {
  int max_iterations = 100;        // per load step
  double tolerance = 1e-10;        // on the dimensionless residual (see Status::residual)
  double max_rotation_step = 0.5;  // [rad] largest nodal rotation increment per iteration
  double max_displacement_step = 0.25;  // [1] largest nodal displacement per iteration / L
  int load_steps = 1;              // initial number of equal load increments
  int max_cuts = 12;               // halvings of a failed load increment before giving up
  bool relax_positions = true;     // re-solve positions (with constraint rows) at each trial
  // The loop's shape. The defaults are the rod's; nav's relaxation (nav::make_model) runs with
  // the other side of each, for the reason given there (docs/rod.md, "One Newton loop").
  int line_search_trials = 40;     // halvings of the step before the line search gives up (and the shift grows)
  // with relax_positions: the first plain_iterations iterations of a call take their trials
  // without the position re-solve, until one takes a cut step (line search or step limit); from
  // then on, or from iteration plain_iterations + 1, every trial re-solves. 0: from the start
  int plain_iterations = 0;
  // an assembly serves its state until a step is taken: a retry after a rejected step (no
  // descent, or a failed line search) refactors d.hess with the larger shift instead of
  // assembling again, and the call ends on its last assembly (gradient and Hessian of the final
  // state when it converged) instead of a final gradient-only one. The line search's own
  // assemblies (the position re-solve, the dead-torque merit) write into the same arrays, so a
  // retry after a line search that made any works from the last trial's gradient and matrix.
  bool reuse_assembly = false;
  // without constraint rows: the convergence tests and the iteration limit run on each assembly,
  // before its factorisation, and the round-off stop (a Newton step below 1e-13 with the
  // residual at its noise floor) looks at the last step taken. Otherwise they run after the
  // factorisation and the round-off stop looks at the new step, which is then not taken.
  bool test_before_factor = false;
};

struct Status {
  bool converged = false;
  int iterations = 0;        // Newton iterations, all load steps
  double residual = 0.0;     // max |force| / (EI/L^2) and |torque| / (EI/L) over free DOFs
  double energy = 0.0;       // [J] total (elastic + potential + load potential)
  double elastic_energy = 0.0;  // [J]
  double load_factor = 0.0;  // reached (1 when converged through solve())
  int load_increments = 0;   // accepted load increments
  int cuts = 0;              // halved load increments
  int shifted_factors = 0;   // factorizations that needed a diagonal shift
  int factorizations = 0;    // Hessian assemblies + factorizations of the Newton matrix, one per iteration
  int line_search_failures = 0;
  const char* error = nullptr;  // bad input (constraint nodes/count), else nullptr
};

// Newton from the current state (the initial guess) at a fixed load factor. shift_hint
// (optional, in/out): a grid index of the diagonal shift (0, 1e-3, 1e-2, ... 1e12, see
// factor_min_shift); with it each factorisation from zero shift searches that grid downward
// from the hint (the same shift as the upward search, fewer failed factorisations when the
// matrix stays indefinite from call to call) and leaves the index found there.
Status newton(const RodModel& m, RodData& d, const SolverSettings& s, double load_factor = 1.0,
              int* shift_hint = nullptr);

// largest scaled force |f_k| / force_scale or torque |t_k| / torque_scale component of r over
// nodes lo..hi (Status::residual's measure, applied to the gradient or g + B^T lambda); inline:
// it runs on every assembly of the Newton loop
inline double residual_max(const RodModel& m, const std::vector<Vec6>& r, int lo, int hi) {
  double res = 0.0;
  for (int i = lo; i <= hi; ++i) {
    res = std::max(res, r[i].head<3>().cwiseAbs().maxCoeff() / m.force_scale);
    res = std::max(res, r[i].tail<3>().cwiseAbs().maxCoeff() / m.torque_scale);
  }
  return res;
}

// load stepping 0 -> 1 with Newton at each step; halves a failed increment and retries.
// The clamp pose is ramped with the load factor too, from node `first`'s pose at entry to
// d.clamp_pos / d.clamp_rot (prescribed displacement is continued like a load).
Status solve(const RodModel& m, RodData& d, const SolverSettings& s);

// the paper's placement without contact (Sec. 5): moves the active nodes rigidly with the
// transform that takes node `first`'s current pose to the clamp pose (a proper rotation, and
// each node rotation re-orthonormalised, so repeated moves stay on SO(3))
void place_rigidly(const RodModel& m, RodData& d);

}  // namespace cathlab::rod
