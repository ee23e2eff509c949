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

#include "cathlab/rod/assemble.hpp"

namespace cathlab::rod {

struct SolverSettings {
  int max_iterations = 100;        // per load step
  double tolerance = 1e-10;        // on the dimensionless residual (see Status::residual)
  double max_rotation_step = 0.5;  // [rad] largest nodal rotation increment per iteration
  double max_displacement_step = 0.25;  // [1] largest nodal displacement per iteration / L
  int load_steps = 1;              // initial number of equal load increments
  int max_cuts = 12;               // halvings of a failed load increment before giving up
  bool relax_positions = true;     // re-solve positions at each line-search trial (no constraints)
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
  int line_search_failures = 0;
  const char* error = nullptr;  // bad input (constraint nodes/count), else nullptr
};

// Newton from the current state (the initial guess) at a fixed load factor
Status newton(const RodModel& m, RodData& d, const SolverSettings& s, double load_factor = 1.0);

// load stepping 0 -> 1 with Newton at each step; halves a failed increment and retries.
// The clamp pose is ramped with the load factor too, from node `first`'s pose at entry to
// d.clamp_pos / d.clamp_rot (prescribed displacement is continued like a load).
Status solve(const RodModel& m, RodData& d, const SolverSettings& s);

// the paper's placement without contact (Sec. 5): moves the active nodes rigidly with the
// transform that takes node `first`'s current pose to the clamp pose
void place_rigidly(const RodModel& m, RodData& d);

}  // namespace cathlab::rod
