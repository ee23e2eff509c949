// engine — one navigation run: a const Model and the per-step State, and the step that reads
// top to bottom (paper Sec. 5): feed insertion -> place -> relax -> report.
//
// step(push, twist) / set_target(inserted, twist) move the sheath-side controls; the engine
// cuts the increment into substeps of at most max_push_substep_m / max_twist_substep_rad and
// runs placement + relaxation on each. A substep that does not converge, produces a non-finite
// number, or leaves the catheter more than max_penetration_m outside the wall is undone and
// halved (up to max_halvings times); if it still fails the engine keeps the last good state and
// reports that the target was not reached (the next call tries again). Nothing allocates.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "cathlab/nav/model.hpp"
#include "cathlab/rod/data.hpp"

namespace cathlab::nav {

struct StepReport {
  bool ok = true;                 // every substep converged within the penetration limit
  bool reached = true;            // the commanded target was reached
  double inserted_m = 0.0;        // [m] inserted length now
  double twist_rad = 0.0;         // [rad] twist at the sheath now
  rod::Vec3 tip_W = rod::Vec3::Zero();  // [m] tip position
  int tip_vessel = -1;            // vessel the tip is in (nearest), -1 outside all
  double max_penetration_m = 0.0; // [m] largest signed wall distance over nodes and midpoints (<= 0: inside)
  double max_wall_force_n = 0.0;  // [N] largest nodal wall force
  double total_wall_force_n = 0.0;// [N] sum of nodal wall force magnitudes
  double insertion_force_n = 0.0; // [N] axial force the hand holds at the sheath: > 0 pushing
                                  // (the catheter resists being fed), < 0 pulling; 0 when free
  double insertion_torque_nm = 0.0;  // [N m] torque the hand holds about the access direction
                                     // (> 0 resisting a positive twist); 0 when free
  int friction_samples = 0;       // wall samples held by friction in the last substep
  int contact_nodes = 0;          // nodes with d > -contact_distance
  int newton_iterations = 0;      // all substeps
  int substeps = 0;               // accepted substeps
  int halvings = 0;               // failed substeps that were halved
  int alpha_raises = 0;           // wall stiffened x10 to meet the penetration limit
  bool budget_hit = false;        // the per-call iteration / time budget stopped this call
  double residual = 0.0;          // last relaxation's residual [rod units]
  double solve_time_s = 0.0;      // wall-clock time of this call [s]
};

// the mutable per-run state (MuJoCo's mjData), sized once
struct State {
  rod::RodData rod;
  // the model's rod with the insertion element cut to its part in the body (model.hpp,
  // "Insertion"): every assembly of this state uses this, not Model::rod
  rod::RodModel rodm;
  int cut_elem = -1;              // the element of rodm that differs from Model::rod, -1: none
  double first_u_m = 0.0;         // [m] material coordinate the insertion node stands for
  double inserted_m = 0.0;        // [m]
  double twist_rad = 0.0;         // [rad]
  double target_inserted_m = 0.0;
  double target_twist_rad = 0.0;
  std::vector<vessel::Hint> hint;     // (nnode) last wall answer per node
  std::vector<double> wall_d;         // (nnode) signed wall distance per node [m]
  std::vector<rod::Vec3> wall_n;      // (nnode) wall normal per node
  std::vector<unsigned char> contact; // (nnode) node touches the wall
  std::vector<rod::Vec3> wall_force;  // (nnode) wall force on each node [N]
  std::vector<double> mid_d;          // (nelem) signed distance at element midpoints [m]
  // last exact answers, for the 1-Lipschitz skip (d0 + |p - p0| < -contact distance: no query)
  std::vector<rod::Vec3> node_p0, mid_p0;  // (nnode)
  std::vector<double> node_d0, mid_d0;     // (nnode); +inf = none
  // the last relaxation converged with d.hess holding the Hessian at this state (rows
  // tangent_first + 1 ..): the predictor placement can use it
  bool tangent_ok = false;
  int tangent_first = -1;
  // the last relaxation converged with no wall potential anywhere (stress free)
  bool free_equilibrium = false;
  int shift_hint = 0;                 // grid index of the last relaxation's first Newton shift
  int placement_shift_hint = 0;       // ... and of the last tangential placement's shift
  long long rigid_substeps = 0;       // substeps done by the exact rigid move (no relaxation)
  // why substeps failed (diagnostics): relaxation not converged, converged but too far out
  long long failed_unconverged = 0, failed_outside = 0;
  double max_penetration_from_tip_m = 0.0;  // [m] material distance from the tip of the worst point
  bool max_penetration_at_midpoint = false;  // ... which is an element midpoint (else a node)
  // restore point of a substep
  std::vector<rod::Vec3> save_pos, save_spin;
  std::vector<rod::Mat3> save_rot;
  int save_first = 0;
  double save_first_u = 0.0;
  double save_inserted = 0.0, save_twist = 0.0;
  StepReport report;
  long long warnings = 0;             // failed substeps at the finest subdivision
  long long placement_rejects = 0;    // tangential guesses worse than the trivial one
};

class WallPotential;

class Engine {
 public:
  Engine(std::shared_ptr<const vessel::Scene> scene, const CatheterDef& catheter, const Settings& settings);
  explicit Engine(std::shared_ptr<const Model> model);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // back to the sheath: the catheter straight on the axis with only the tip element out, then
  // fed to `inserted_m` at twist `twist_rad` (the twist also sets the head's roll)
  const StepReport& reset(double inserted_m, double twist_rad = 0.0);
  const StepReport& reset() { return reset(model_->settings.initial_inserted_m, 0.0); }

  // absolute targets (the rig's insertion and twist), clamped to the catheter's range
  const StepReport& set_target(double inserted_m, double twist_rad);
  // increments: push > 0 inserts, < 0 pulls; twist about the insertion direction
  const StepReport& step(double push_m, double twist_rad);

  const Model& model() const { return *model_; }
  const State& state() const { return state_; }
  const StepReport& report() const { return state_.report; }

  // rendering: all node positions (active from first_node()), radius of node i
  int first_node() const { return state_.rod.first; }
  int node_count() const { return model_->nnode(); }
  std::span<const rod::Vec3> positions() const { return state_.rod.pos; }
  std::span<const rod::Mat3> rotations() const { return state_.rod.rot; }
  double node_radius(int i) const;
  std::span<const rod::Vec3> wall_force() const { return state_.wall_force; }
  int tip_vessel() const { return state_.report.tip_vessel; }
  double inserted_m() const { return state_.inserted_m; }
  double twist_rad() const { return state_.twist_rad; }
  // twist (torsion) angle of element e relative to its reference [rad]
  double element_twist(int e) const;

 private:
  bool substep(double inserted_m, double twist_rad, int& iterations);
  void run_to_target();
  std::shared_ptr<const Model> model_;
  std::unique_ptr<WallPotential> wall_;
  State state_;
};

}  // namespace cathlab::nav
