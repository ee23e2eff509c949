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

class WallPotential final : public rod::ExternalPotential {
 public:
  explicit WallPotential(const Model& m);
  // sample with an explicit hint (per-node queries)
  void query(const rod::Vec3& p, double radius, const vessel::Hint* hint, WallSample& out) const;
  // rod's interface: warm-started by the previous sample (the rod asks along the catheter)
  void sample(const rod::Vec3& p, double radius, rod::PotentialSample& out) const override;
  void set_alpha(double alpha) { opt_.alpha = alpha; }
  double alpha() const { return opt_.alpha; }
  mutable long long queries = 0;

 private:
  const Model& m_;
  vessel::QueryOptions opt_;
  mutable vessel::Hint last_;
  mutable bool has_last_ = false;
};

}  // namespace cathlab::nav
