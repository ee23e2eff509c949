// data — the mutable part of a rod (MuJoCo's mjData): node state, loads, the clamp, linear
// constraints, an optional external potential, and every scratch array the solver uses.
// Sized once by make_data() for a model; nothing in assemble/solve allocates afterwards.
#pragma once

#include <vector>

#include "cathlab/rod/block_tridiag.hpp"
#include "cathlab/rod/model.hpp"

namespace cathlab::rod {

// an external potential sampled at a point of the centreline (e.g. a vessel wall, paper eqs.
// 4-6): value [J/m], gradient [N/m], Hessian [N/m^2]. The rod integrates it along each element
// with Gauss points; `radius` is the catheter's outer radius there.
struct PotentialSample {
  double value = 0.0;
  Vec3 gradient = Vec3::Zero();
  Mat3 hessian = Mat3::Zero();
  // optional dependence on the accumulated rotation at the point (the spin interpolated like
  // the position): e.g. the slip of a rotating section's surface in a friction potential.
  // Only read when has_spin is set.
  bool has_spin = false;
  Vec3 spin_gradient = Vec3::Zero();  // d/dspin [J/m]
  Mat3 hessian_ps = Mat3::Zero();     // d2/(dp dspin), rows p [J/m^2]
  Mat3 hessian_ss = Mat3::Zero();     // d2/dspin2 [J/m]
};
// which of the rod's samples a call is: Gauss point `point` (0 .. points - 1, in order along
// the element) of element `element`. One identity is one material point in every assembly with
// the same Gauss rule, whatever the order or number of the calls, so a potential can keep a
// cache per sample (nav's wall: its distance bounds and warm starts).
struct SampleId {
  int element = 0;
  int point = 0;
  int points = 1;  // Gauss points per element of the assembly (1..4)
  // element * points + point: unique over the rod for one rule
  int flat() const { return element * points + point; }
};
class ExternalPotential {
 public:
  virtual ~ExternalPotential() = default;
  // must write finite numbers; `out` arrives zeroed
  virtual void sample(SampleId at, const Vec3& p, double radius, PotentialSample& out) const = 0;
  // what the rod calls: the same with the accumulated rotation at the point; a potential that
  // depends on it overrides this (and may set out.has_spin)
  virtual void sample_with_spin(SampleId at, const Vec3& p, const Vec3& spin, double radius,
                                PotentialSample& out) const {
    (void)spin;
    sample(at, p, radius, out);
  }
};

// one row of B x = b (eq. 24/25) over at most two nodes. Positions enter by value and
// rotations by increment: the Newton step must satisfy
//   sum over terms  c.head(3) . dp_node + c.tail(3) . dphi_node = value - sum c.head(3) . p_node
// so a row with only a position part holds c . p = value, one with a rotation part forbids
// rotation increments about that axis.
struct LinearConstraint {
  int node_a = -1;
  Vec6 coef_a = Vec6::Zero();
  int node_b = -1;  // -1: single-node row
  Vec6 coef_b = Vec6::Zero();
  double value = 0.0;
};

constexpr int kMaxConstraints = 32;

struct RodData {
  // state, (nnode)
  std::vector<Vec3> pos;    // p_i [m]
  std::vector<Mat3> rot;    // M_i deformation rotation (identity in the reference state)
  std::vector<Vec3> spin;   // accumulated world rotation increments [rad] (work of dead torques)

  // loads (dead), scaled by the load factor in solve(); (nnode)
  std::vector<Vec3> force;   // [N]
  std::vector<Vec3> torque;  // [N m]
  Vec3 gravity = Vec3::Zero();  // [m/s^2] distributed load rho A g per element
  const ExternalPotential* potential = nullptr;  // not owned; not scaled by the load factor
  int gauss_points = 2;                          // per element for the potential (1..4)

  // boundary: node `first` is the insertion node; nodes below it are inactive (outside the body)
  int first = 0;
  bool clamped = true;       // node `first` held at clamp_pos / clamp_rot
  Vec3 clamp_pos = Vec3::Zero();
  Mat3 clamp_rot = Mat3::Identity();
  std::vector<LinearConstraint> constraints;  // capacity kMaxConstraints, never above

  // outputs of the last assembly, (nelem): element strain (y, w) in the element frame
  std::vector<Vec6> strain;
  std::vector<double> elem_energy;  // [J] elastic energy per element
  double elastic_energy = 0.0;      // [J]
  double potential_energy = 0.0;    // [J] external potential
  double load_energy = 0.0;         // [J] minus the work of the scaled dead loads

  // scratch
  std::vector<Vec6> grad;  // (nnode) dE/d(p, phi)
  std::vector<Vec6> step;  // (nnode)
  std::vector<Vec6> rhs;   // (nnode)
  std::vector<std::vector<Vec6>> kinv_bt;  // (kMaxConstraints x nnode) K^{-1} B^T columns
  std::vector<Vec3> trial_pos;
  std::vector<Mat3> trial_rot;
  std::vector<Vec3> trial_spin;
  std::vector<Vec3> saved_trial_pos;
  std::vector<Vec3> saved_pos;  // load-stepping restore point
  std::vector<Mat3> saved_rot;
  std::vector<Vec3> saved_spin;
  BlockTridiag hess;
  double lambda[kMaxConstraints] = {};  // multipliers of the last step
};

// sizes all arrays for the model and puts the rod in its reference state, clamped at node 0
void make_data(const RodModel& m, RodData& d);

// reference state (p = q, M = I, spin = 0) for all nodes; clamp pose set to node `first`'s
void reset_state(const RodModel& m, RodData& d);

// moves the insertion node to `first` (feeding the catheter in when it decreases, pulling it
// back when it increases); newly active nodes are laid out rigidly with the old insertion
// node's frame along the reference, so their elements start unstrained. The clamp is set to the
// new insertion node's pose (the caller then prescribes the sheath pose). No allocation.
// Returns false (and changes nothing) if first is outside 0 .. nnode-2.
bool set_first_active(const RodModel& m, RodData& d, int first);

// the line searches' trial state (rod::newton, nav's relaxation and placement), no allocation:
// trial_* = pos / rot / spin on nodes from .. hi
void copy_to_trial(RodData& d, int from, int hi);
// the same, then moved by t * step on lo .. hi (positions added, rotations by the exact left
// update, spin accumulated)
void set_trial(RodData& d, int from, int lo, int hi, double t);
// pos / rot / spin = trial_* on lo .. hi (the accepted trial)
void take_trial(RodData& d, int lo, int hi);

// elastic work-conjugate helpers for callers: world tangent/material frame of element e
inline Mat3 element_frame(const RodModel& m, const RodData& d, int e) { return d.rot[e] * m.elem[e].frame; }

}  // namespace cathlab::rod
