// model — the constant part of a navigation run (MuJoCo's mjModel): the scene, the catheter,
// the settings, and the rod built for the whole catheter length. Validated once, then read-only.
//
// Design note (paper Sec. 5, eqs. 24-30).
//  * One rod for the whole catheter, hub (node 0) to tip (node n), built once. Material
//    coordinates are fixed: a node is always the same piece of catheter, so a fine head stays
//    fine as it travels. Element length is `head_element_m` over `head_region_m` behind the tip,
//    graded (ratio <= 1.5) to `shaft_element_m` along the shaft.
//  * Insertion (eq. 24): the sheath sits at the scene's access point. With inserted length L_in
//    the material point u* = L - L_in is at the sheath. The insertion node `first` is the last
//    node with u <= u* (see the next point for what it stands for): it is clamped with the
//    rotation that holds the catheter straight along the axis, rolled by the twist. Nodes
//    below `first` are outside the patient and inactive. Pushing lowers `first` (elements fed in
//    at the insertion node), pulling raises it; nothing is allocated.
//  * Insertion (paper Sec. 2: "the insertion point on the catheter, located at the insertion
//    position, is known"): the insertion node stands for the material point u* itself and sits
//    on the access point; its element is cut to u_{first+1} - u*, the part in the body (State
//    holds the rod with that one element's length and stiffness changed). With the material node
//    behind the access point as the insertion node instead, the element straddling the sheath
//    tip would be one straight element cantilevered from up to a shaft element (3 mm) behind it: the
//    free length at the sheath exit would be off by up to one element, with a period of one element
//    in the push (measured: the tip 0.02 / 0.25 / 0.25 mm off the 1.5 mm model in 5 mm pushes of
//    the Cobra C2 at 400 mm). A cut element shorter than the tip element is not made (its
//    stiffness ~1/l^3 would be the stiffest in the rod): then the next node is the insertion
//    node, standing for itself, clamped less than a tip element inside the access point.
//  * The span from `first` to the sheath lies in a sheath tube (a half-infinite cylinder of
//    radius catheter radius + sheath_clearance behind the access plane) joined to the vessel
//    tree by the union rule (min of distances, paper eq. 11-12), so the wall potential there
//    holds the catheter on the axis and stays continuous across the access plane.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cathlab/nav/catheter.hpp"
#include "cathlab/rod/model.hpp"
#include "cathlab/rod/solver.hpp"
#include "cathlab/vessel/scene.hpp"
#include "cathlab/vessel/tree.hpp"

namespace cathlab::nav {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// how the configuration is guessed before relaxation
enum class Placement {
  predictor,   // the last equilibrium's full tangent stiffness (elastic + wall, eq. 25's K) with
               // the insertion increment prescribed: one factor + solve, no assembly; where that
               // matrix is not at hand (after a failed or first substep) the tangential guess
  tangential,  // paper eqs. 26-30: contacting nodes slide in the wall's tangent plane
  rigid,       // all nodes move rigidly with the insertion node (the paper's no-contact case)
  none,        // only the insertion node moves
};

// how the guess is relaxed to equilibrium
enum class Relaxation {
  newton,        // the paper's Newton on elastic + wall energy (rod::newton)
  semi_implicit, // force-penalty relaxation: (K_el + c D) dx = -(g_el + g_wall), wall explicit
};

struct Settings {
  // discretisation
  double head_element_m = 1.5e-3; // [m] element length in the head region
  double tip_element_m = 0.25e-3; // [m] the last element: the wall potential is sampled at Gauss
                                  // points, so a free tip can poke out by ~0.2 of this length
  double head_region_m = 0.04;    // [m] fine region behind the tip, at least; it always covers
                                  // the preformed head plus head_margin_m (where the catheter is
                                  // curved), so a longer head than this is fine all along
  double head_margin_m = 0.01;    // [m] fine length behind the preformed head
  double shaft_element_m = 3e-3;  // [m] element length along the shaft
  rod::Variant variant = rod::Variant::midpoint;
  // wall
  double wall_alpha = 1e8;        // [N/m^2] alpha of eq. 4 (potential per catheter length)
  vessel::HessianForm wall_hessian = vessel::HessianForm::exact;
  int gauss_points = 3;           // per element for the wall potential (1..4)
  double sheath_clearance_m = 0.25e-3;  // [m] sheath lumen radius minus catheter radius
  double contact_distance_m = 0.05e-3;  // [m] a node with d > -this counts as touching (placement)
  // Coulomb friction between catheter and wall (not in the paper, which leaves it out: Sec. 5).
  // mu = 0: frictionless, as the paper. Lagged (wall.hpp): the normal load and the contact
  // set are the previous substep's, the slip is measured from there, and below
  // friction_slip_m of slip the friction is a spring (regularised stick)
  double wall_friction = 0.0;           // [-] mu, tangential / normal force at sliding
  double friction_slip_m = 0.05e-3;     // [m] slip at which the friction reaches mu N
  // steps
  Placement placement = Placement::tangential;
  bool rigid_when_free = true;          // a converged catheter with no wall load anywhere is stress
                                        // free: it moves rigidly with the insertion node, exactly,
                                        // and when every sample stays certainly inside (Lipschitz
                                        // bound) the substep is done without a relaxation
  Relaxation relaxation = Relaxation::newton;
  double max_push_substep_m = 1e-3;     // [m] insertion increment per placement-relaxation
  double max_twist_substep_rad = 0.25;  // [rad] twist increment per placement-relaxation
  int max_halvings = 8;                 // subdivisions of a failed increment before giving up
  double max_penetration_m = 0.1e-3;    // [m] a substep leaving the catheter further out fails
  int max_alpha_raises = 2;             // before that, alpha x10 and relax again, this many times
  // relaxation
  double force_tolerance_n = 1e-5;      // [N] Newton stops when nodal forces are below this
  int max_iterations = 60;              // Newton iterations per substep
  int plain_newton_iterations = 2;      // after this many, each line-search trial also re-solves
                                        // the positions at the trial rotations (slower, robust)
  int step_iteration_budget = 400;      // Newton iterations per call (step / set_target) after which
                                        // the engine keeps the last good state and reports
                                        // reached = false; the next call continues (0: no budget).
                                        // 400: above the worst increment of the hardening walk
                                        // (369), so only a pathological call is cut
  double step_time_budget_s = 0.0;      // the same as a wall-clock budget per call [s] (0: none;
                                        // not reproducible run to run, for the interactive app)
  double max_newton_move_m = 2e-3;      // [m] largest nodal move per Newton iteration
  double max_newton_rotation_rad = 0.5; // [rad] largest nodal rotation per Newton iteration
  int penalty_iterations = 400;         // semi-implicit relaxation: sweeps per substep
  // start
  double initial_inserted_m = 0.02;     // [m] reset() default
};

// "" or a message naming the bad field
std::string validate_settings(const Settings& s);

struct Model {
  std::shared_ptr<const vessel::Scene> scene;
  CatheterDef catheter;
  Settings settings;
  rod::RodModel rod;
  std::vector<double> u_node;      // (nnode) material coordinate from the hub [m]
  std::vector<rod::Mat3> straight_rot;  // (nnode) M_i that holds node i straight on the axis, no twist
  // (nelem) element e is unstrained when fed in straight (its reference frame equals the next
  // one's: not part of a preformed bend); only then is a fed-in element stress free
  std::vector<unsigned char> feeds_unstrained;
  // (nelem) the catheter-wall friction coefficient of element e: its zone's, else the settings'
  std::vector<double> elem_friction;
  rod::Vec3 access_p = rod::Vec3::Zero();  // sheath tip [m]
  rod::Vec3 access_dir = rod::Vec3::UnitZ();
  double sheath_radius_m = 0.0;    // [m] sheath lumen radius
  double min_inserted_m = 0.0;     // [m] at least the tip element is out
  double max_inserted_m = 0.0;     // [m] all but the hub element
  int head_first_node = 0;         // first node of the fine head region
  rod::SolverSettings solver;      // derived from the settings
  double max_radius_m = 0.0;       // largest catheter outer radius [m]

  int nnode() const { return rod.nnode(); }
  // node `first` for an inserted length: last node with u <= L - inserted
  int first_for(double inserted_m) const;
  // the insertion node for an inserted length and the material point it stands for (see
  // "Insertion" in the design note): node first_for(...) standing for u* = L - inserted, whose
  // element is cut to its part in the body; or, when that part would be shorter than the tip
  // element, the next node standing for itself just inside the access point
  struct Insertion {
    int first = 0;
    double u_m = 0.0;  // [m] material coordinate the insertion node stands for
  };
  Insertion insertion_for(double inserted_m) const;
};

// validates the catheter and settings (throws Error naming the field) and builds the rod
std::shared_ptr<const Model> make_model(std::shared_ptr<const vessel::Scene> scene, const CatheterDef& catheter,
                                        const Settings& settings);

// length behind the tip modelled at head_element_m: head_region_m, or the preformed head plus
// head_margin_m if that is longer [m]
double fine_region_m(const CatheterDef& catheter, const Settings& s);

// node material coordinates for a catheter and the discretisation settings (hub -> tip)
std::vector<double> node_coordinates(const CatheterDef& catheter, const Settings& s);

}  // namespace cathlab::nav
