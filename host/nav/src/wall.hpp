// wall — the wall potential the rod integrates: the vessel tree's (paper eqs. 3-6) joined by
// the union rule (eqs. 11-12) with the sheath, a half-infinite cylinder behind the access plane.
#pragma once

#include "cathlab/nav/engine.hpp"
#include "cathlab/rod/data.hpp"

namespace cathlab::nav {

struct WallSample {
  double d = 0.0;                       // signed distance of the union [m]
  double value = 0.0;                   // alpha/2 max(d,0)^2 [J/m]
  rod::Vec3 gradient = rod::Vec3::Zero();
  rod::Mat3 hessian = rod::Mat3::Zero();
  rod::Vec3 normal = rod::Vec3::UnitX();  // outward, grad d
  int vessel = -1;                      // vessel of the tree's answer (-1: none)
  vessel::Hint hint;                    // the tree's answer as a warm start
  bool sheath = false;                  // the sheath won the union
  bool behind = false;                  // behind the access plane (in the sheath, not the body)
};

// Cost: a tree query is ~1 us, and most of the catheter sits well inside the lumen. The union
// distance is 1-Lipschitz in p (a minimum over s of |p - c(s)| - r(s), each 1-Lipschitz), so a
// sample whose cached exact distance d0 at p0 satisfies d0 + |p - p0| < 0 is certainly inside
// and its potential is exactly zero: no query. A second bound survives sliding along the
// vessel, which the Lipschitz one does not (a catheter pushed along a tube moves 0.5 mm per step
// and used to lose it every few steps): every ball B(c(s), r(s)) of a vessel lies in the union,
// so D(p) <= |p - c(s')| - r(s') + R for ANY s' of any vessel; we take s' = s0 + (p - p0).t0
// (s0 the slot's last foot, t0 = c'(s0)/|c'(s0)|^2, clamped to the vessel), one centreline
// evaluation. Both bounds only ever replace a query whose answer would be "inside": zero
// potential, force and stiffness, so every result is bit-identical to querying (the sphere
// bound's margin, 1e-12 m beyond the -1e-9 m of certainly_free, dwarfs its rounding).
// Slots are per material sample, element e's Gauss point g of ng in slot e * ng + g
// (rod::SampleId::flat, the identity the rod passes with each sample), so a slot is the same
// material point across passes, substeps and feeds; a wrong slot would only make a bound fail.
// Behind the access plane the union is at most the sheath's distance, so a sample inside the
// sheath lumen is zero without a tree query.
//
// Friction (Settings::wall_friction = mu > 0; the paper is frictionless). Coulomb friction is
// not a potential, so it enters as a lagged one per substep (the incremental-potential view of
// friction used by IPC): at the substep's start every sample in contact records its anchor p0,
// the wall normal n and its normal load lam = |wall gradient| [N/m]; during the substep the
// sample's slip u = P (p - p0), P = I - n n^T, adds
//   D(u) = mu lam f(|u|),  f(s) = s^2 / (2 eps) for s < eps, s - eps / 2 beyond (eps = friction_slip_m)
// to the wall potential: a tangential force mu lam u / max(|u|, eps), i.e. Coulomb's mu N at
// sliding and a stiff spring (regularised stick) below eps of slip, with the PSD Hessian
// mu lam P / eps (s < eps) or mu lam (P - u u^T / s^2) / s (s >= eps). Energy, gradient and
// Hessian stay consistent, so Newton and its energy line search are unchanged; the lag (normal
// load and contact set of the previous substep) is the price, and it vanishes with the substep.
// The slip includes the section's rotation: the surface point at the contact sits at r n from
// the axis, so a rotation dspin (the rod's accumulated rotation, interpolated like p) since the
// anchor moves it by r dspin x n, and u = P (p - p0) - r [n]x (spin - spin0): twisting against
// the wall costs torque mu lam r per length and the tip lags the hub.
class WallPotential final : public rod::ExternalPotential {
 public:
  explicit WallPotential(const Model& m);
  // true if every Gauss sample of the active rod is certainly inside (zero potential), from the
  // cached bounds and the sheath alone: no tree query
  bool certainly_free(const rod::RodData& d, const rod::RodModel& rod) const;
  // the wall gradient at sample `at` (measure's nodal forces): zero without a query where the
  // slot's bounds prove the sample inside, as the query would say
  rod::Vec3 force_gradient(rod::SampleId at, const rod::Vec3& p, double radius) const;
  // sample with an explicit hint (per-node queries)
  void query(const rod::Vec3& p, double radius, const vessel::Hint* hint, WallSample& out) const;
  // rod's interface: through the sample's slot (its bounds, its warm start for the query)
  void sample(rod::SampleId at, const rod::Vec3& p, double radius, rod::PotentialSample& out) const override;
  // with friction: the slip includes the section's rotation since the anchor (the surface point
  // at the contact, r n from the axis, moves by r dspin x n)
  void sample_with_spin(rod::SampleId at, const rod::Vec3& p, const rod::Vec3& spin, double radius,
                        rod::PotentialSample& out) const override;
  // friction: the anchors of a substep from the state it starts at (d, rod: the active rod);
  // a no-op (anchors off) when mu = 0. Returns the number of anchored samples.
  int anchor_friction(const rod::RodData& d, const rod::RodModel& rod) const;
  void set_alpha(double alpha) { opt_.alpha = alpha; }
  double alpha() const { return opt_.alpha; }
  mutable long long queries = 0;  // tree queries made
  mutable long long skipped = 0;  // samples answered by the bounds

 private:
  const Model& m_;
  vessel::QueryOptions opt_;
  struct Slot {
    rod::Vec3 p = rod::Vec3::Zero();
    double d = 0.0;
    vessel::Hint hint;
    rod::Vec3 t = rod::Vec3::Zero();  // c'(s0) / |c'(s0)|^2 at the hint's foot s0 [-]
    int seg = 0;                      // centreline segment holding s0
    bool valid = false;               // d >= the tree distance at p (exact, or a ball's bound)
    bool foot = false;                // hint, t: the tree's foot at p
  };
  // behind the access plane and inside the sheath lumen: the union distance is < 0
  bool in_sheath(const rod::Vec3& p, double radius) const;
  // the slot's cached distance plus the move bounds the distance at p below zero (1-Lipschitz),
  // or p is in the sheath, or in the slot's slid ball: certainly inside, no tree query
  bool certainly_inside(Slot& sl, const rod::Vec3& p, double radius) const {
    return (sl.valid && sl.d + (p - sl.p).norm() < -1e-9) || in_sheath(p, radius) ||
           (sl.foot && in_ball(sl, p, radius));
  }
  // the sphere bound above: p inside the ball of the slot's vessel at the slid parameter; if so
  // the slot moves to p with that ball's value (an upper bound on the tree distance is all the
  // Lipschitz test needs) and the slid foot, so the next nearby sample takes the cheap test
  bool in_ball(Slot& sl, const rod::Vec3& p, double radius) const;
  // the exact query at p, refreshing the slot (samples behind the access plane are not cached:
  // the sheath joins the union only there)
  void query_into(Slot& sl, const rod::Vec3& p, double radius, WallSample& w) const {
    query(p, radius, sl.valid && sl.hint.vessel >= 0 ? &sl.hint : nullptr, w);
    sl.valid = !w.behind;
    sl.p = p;
    sl.d = w.d;
    if (w.vessel >= 0) sl.hint = w.hint;
    refresh_foot(sl, w);
  }
  void refresh_foot(Slot& sl, const WallSample& w) const;
  // the slot (and anchor) index of a sample
  std::size_t slot_of(rod::SampleId at) const { return static_cast<std::size_t>(at.flat()) % slots_.size(); }
  struct Anchor {
    rod::Vec3 p0 = rod::Vec3::Zero();
    rod::Vec3 spin0 = rod::Vec3::Zero();
    rod::Vec3 n = rod::Vec3::UnitX();
    double radius = 0.0;  // [m] catheter radius at the sample
    double lam = 0.0;     // [N/m] normal load density at the anchor; 0: no friction here
    double mu = 0.0;      // the element's coefficient (Model::elem_friction)
  };
  // adds the lagged friction of slot k at (p, spin) to out (nothing when the anchor is off)
  void add_friction(std::size_t k, const rod::Vec3& p, const rod::Vec3& spin, rod::PotentialSample& out) const;
  // the wall part of a sample through its slot (the bounds or a query); returns the slot index
  std::size_t wall_sample(rod::SampleId at, const rod::Vec3& p, double radius, rod::PotentialSample& out) const;
  mutable std::vector<Slot> slots_;  // (4 * nnode)
  mutable std::vector<Anchor> anchors_;  // (4 * nnode), the slots' indices
  double mu_ = 0.0, eps_ = 1.0;  // mu_: the largest element coefficient
  mutable int anchored_ = 0;  // anchors with lam > 0
};

}  // namespace cathlab::nav
