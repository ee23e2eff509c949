// tree — a vessel tree: the union of capped tubes, built once, validated, then read-only.
//
// Design note (paper Section 3).
//  * Tube n is the set of points within r_n(s) of its centreline c_n(s), s in [0, L_n], capped by
//    hemispheres of radius r_n(0), r_n(L_n) at both ends (eqs. 7–8). Ends that sit inside a
//    parent tube have their cap buried in it; only free ends show.
//  * Signed wall distance (eq. 3): d(p) = |p - q| + R - r, q = c(s*), r = r(s*), R the catheter
//    radius. We choose s* as the minimiser of g(s) = |p - c(s)| - r(s) over [0, L], i.e. the
//    nearest point of the canal surface (union of spheres of radius r(s) on c). For constant r
//    this is exactly the paper's foot point: g'(s) = 0 is (p - c)·c' = 0, the quintic of eq. 10.
//    With varying r the paper's foot point makes eq. 5 only approximate (it drops an r'·ds*/dp
//    term); with ours, by the envelope theorem, eq. 5 is the exact gradient. Clamping s* to the
//    ends gives the hemispherical caps for free.
//  * Union (eqs. 11–12): D(p) = min over tubes n of d_n(p). A point inside any tube has D <= 0 and
//    zero potential; outside all tubes D is the distance to the nearest tube, "the potential of
//    the nearest tube" of Section 3.2. D is a minimum of continuous functions, so the potential
//    P = alpha/2 max(D, 0)^2 (eq. 4) is continuous everywhere, also on surfaces equidistant from
//    two branches (there its gradient has a kink, as any union's has).
//  * Deterministic rule: the winning foot point is the minimum of (g, vessel index, s, segment)
//    in lexicographic order over ALL pieces (the segment settles the one tie left, a shared
//    segment knot); each piece's foot point is computed from a fixed start that depends on the
//    piece only, never on the hint or on the search order. Any search that skips only pieces
//    whose lower bound lies strictly above the best g so far returns that same minimum, so
//    results are bit-identical with and without a hint, and whichever path answers.
//  * Gradient (eq. 5) alpha d n, n = (p - q)/|p - q|. Hessian: eq. 6 is the Hessian with q held
//    fixed; it is not the derivative of eq. 5 once q moves along a curved or straight centreline
//    (eq. 6 puts alpha d/|p-q| along the tangent, the true value there is smaller). We return the
//    exact Hessian alpha (n n^T + d H_d), H_d = P/rho - a a^T / (rho^2 g''), P = I - n n^T,
//    a = P c', rho = |p - q| (implicit function theorem on g'(s*) = 0), which is what a finite
//    difference of eq. 5 gives; eq. 6 is available as QueryOptions::hessian = paper_eq6. At a
//    cap (s* clamped) H_d = P/rho, and eq. 6 coincides with the exact one.
//  * Spatial index: every segment is cut into short pieces (length <= min radius and <= 0.35/kappa)
//    whose curve is boxed by its samples plus the cubic's chord deviation bound h^2/8 max|c''|; a
//    bounding-volume hierarchy over the pieces gives the lower bound g >= dist(p, box) - r_max,
//    so a best-first branch and bound visits only the pieces near p: cost grows like log(pieces)
//    and the pieces near p, not with the tree size.
//  * Hinted fast path (a solver's material points ask again and again near their last answer):
//    at build every piece i gets a near list, the pieces j with dist(box_i, box_j) - r_max_j
//    below a reach rho_i (2 r_max_i, lowered so that at most 24 are listed), found through the
//    hierarchy. For any p every unlisted piece has g >= rho_i - dist(p, box_i) (triangle
//    inequality). A hinted query solves the hinted piece; if its g + dist(p, box_i) lies below
//    rho_i (less a 1e-9 m rounding margin) only the listed pieces can compete, and they are
//    scanned with the same strict bounds as the descent; otherwise the descent runs, seeded with
//    the hinted foot. Both return the minimum of the rule above, so a stale or wrong hint costs
//    only the descent. A cache of answers by material point was the alternative; it could
//    only answer repeated points bit-identically, and the solver's points always move.
//  * Validity (checked at build, not in the solver): r(s) kappa(s) < 1 (radius below the radius
//    of curvature, eq. 7's condition) and |dr/ds| < 1; a child's first point inside its parent.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cathlab/vessel/centreline.hpp"

namespace cathlab::vessel {

// blood-flow direction relative to increasing s
enum class Flow { along_s, against_s };

// what a tree is built from (mutable; SI units)
struct VesselDef {
  std::string name;
  std::vector<Eigen::Vector3d> points_m;  // control points in world frame W [m] (n >= 2)
  std::vector<double> radii_m;            // (n) lumen radius at each control point [m]
  std::optional<Eigen::Vector3d> tangent_start;  // optional unit direction at the first point
  std::optional<Eigen::Vector3d> tangent_end;    // optional unit direction at the last point
  std::string parent;                     // name of the parent vessel, empty for a root
  Flow flow = Flow::along_s;
};

// bounds checked at build: no human vessel is longer, none a catheter enters is thinner; they also
// bound the spatial index (its pieces number about length / smallest radius)
constexpr double kMaxVesselLength_m = 2.0;  // [m] control-polygon length of one vessel
constexpr double kMinRadius_m = 1e-5;       // [m] 10 um

// what to do when a radius exceeds the local radius of curvature
enum class RadiusPolicy {
  reject,  // build fails with the vessel, control points and s named
  clamp,   // control radii are reduced until r kappa <= clamp_ratio; each change is a warning
};

struct TreeDef {
  std::vector<VesselDef> vessels;
  RadiusPolicy radius_policy = RadiusPolicy::reject;
  double clamp_ratio = 0.9;        // target r kappa for RadiusPolicy::clamp [-]
  double warn_ratio = 0.9;         // r kappa above this is a warning [-]
  double wall_alpha = 1.0;         // default alpha of eq. 4 for Tree::query [N/m^2]
};

// one vessel of a built tree
struct Vessel {
  std::string name;
  Centreline line;
  int parent = -1;           // index into Tree::vessels(), -1 for a root
  double parent_s_m = 0;     // parameter on the parent nearest to this vessel's first point [m]
  std::vector<int> children;
  Flow flow = Flow::along_s;
  double length_m = 0;       // arc length [m]
  double r_min_m = 0, r_max_m = 0;
  double max_r_kappa = 0;    // largest r(s) kappa(s) along the vessel [-]
};

// warm start for a query: the vessel and parameter of a previous answer near this point. With
// it the query usually skips the tree descent (see the design note); the answer never depends on it
struct Hint {
  int vessel = -1;
  double s_m = 0;
};

// which Hessian the query returns for d > 0
enum class HessianForm {
  exact,         // alpha (n n^T + d H_d): the derivative of eq. 5 (finite-difference exact)
  paper_eq6,     // eq. 6: foot point held fixed, alpha (n n^T + d (I - n n^T)/|p - q|)
  gauss_newton,  // alpha n n^T: always positive semidefinite (for a solver that needs it)
};

struct QueryOptions {
  double alpha = 1.0;  // [N/m^2] (potential per unit catheter length: [J/m])
  HessianForm hessian = HessianForm::exact;
};

// everything a solver needs about one point against the wall
struct WallQuery {
  double d_m = 0;             // signed wall distance eq. 3 for the union (<= 0: inside) [m]
  double value = 0;           // P = alpha/2 d^2 if d > 0 else 0 (eq. 4)
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // dP/dp (eq. 5)
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();   // d2P/dp2 (see design note)
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();  // (p - q)/|p - q| = grad d
  Eigen::Vector3d q_W = Eigen::Vector3d::Zero();       // nearest centreline point [m]
  double r_m = 0;             // vessel radius at q [m]
  int vessel = -1;            // winning vessel
  double s_m = 0;             // its centreline parameter at q [m]
  bool inside = true;         // d <= 0
  bool at_cap = false;        // q is a clamped end: p is beyond a free or buried end
  Hint hint() const { return {vessel, s_m}; }
};

// a centreline sample for drawing
struct CentrelineSample {
  Eigen::Vector3d p_W;        // [m]
  Eigen::Vector3d tangent_W;  // unit, towards increasing s
  double r_m = 0;
  double s_m = 0;
  double arc_m = 0;           // arc length from s = 0
};

namespace detail {
struct Index;
}

class Tree {
 public:
  // validates and builds; throws vessel::Error naming the vessel (and field) on bad input;
  // warnings (near-limit radii, clamped radii) are appended to *warnings if given
  static Tree build(const TreeDef& def, std::vector<std::string>* warnings = nullptr);

  Tree();
  ~Tree();
  Tree(Tree&&) noexcept;
  Tree& operator=(Tree&&) noexcept;
  Tree(const Tree&);
  Tree& operator=(const Tree&);

  // the wall query (thread-safe, allocation-free); hint may be null. A non-finite p returns
  // vessel = -1, d_m = +inf, inside = false and zero value / gradient / Hessian.
  WallQuery query(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint = nullptr) const;
  WallQuery query(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint,
                  const QueryOptions& options) const;
  // the union's signed distance only (value of WallQuery::d_m)
  double distance(const Eigen::Vector3d& p_W, double catheter_radius_m, const Hint* hint = nullptr) const;

  std::span<const Vessel> vessels() const { return vessels_; }
  const Vessel& vessel(int i) const { return vessels_[i]; }
  int size() const { return static_cast<int>(vessels_.size()); }
  int find(std::string_view name) const;  // -1 if absent
  const QueryOptions& default_options() const { return options_; }

  // centreline points roughly every spacing_m of arc length, ends included
  std::vector<CentrelineSample> sample(int vessel, double spacing_m) const;
  // axis-aligned bounds of all tubes [m]
  Eigen::Vector3d bounds_min() const { return lo_; }
  Eigen::Vector3d bounds_max() const { return hi_; }
  int piece_count() const;  // pieces in the spatial index

 private:
  std::vector<Vessel> vessels_;
  std::unique_ptr<detail::Index> index_;
  QueryOptions options_;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();
};

}  // namespace cathlab::vessel
