// index — pieces of centreline boxed for search, and a bounding-volume hierarchy over them
// (private to the library; tests reach it through the private include path).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cathlab/vessel/tree.hpp"

namespace cathlab::vessel::detail {

// a short stretch [s0, s1] of one segment of one vessel
struct Piece {
  Eigen::Vector3d lo, hi;  // box holding the centreline of the stretch [m]
  Eigen::Vector3d a, b;    // chord: c(s0), c(s1) [m]
  double dev = 0;          // bound on the centreline's distance from the chord [m]
  double r_max = 0;        // bound on r(s) over the stretch [m]
  // curve at both ends, so the end tests of a query need no polynomial evaluation
  Eigen::Vector3d dc0, dc1;  // c'(s0), c'(s1)
  double r0 = 0, r1 = 0, dr0 = 0, dr1 = 0;
  int vessel = 0;
  int seg = 0;
  double s0 = 0, s1 = 0;   // [m]
};

struct Node {
  Eigen::Vector3d lo, hi;
  double r_max = 0;
  int left = -1, right = -1;  // children (inner node)
  int first = 0, count = 0;   // range in Index::order (leaf, count > 0)
};

// one local foot point: minimiser of g(s) = |p - c(s)| - r(s) on a piece
struct Foot {
  double g = 0;      // [m]
  double s = 0;      // [m]
  int vessel = -1;
  int seg = 0;
  bool endpoint = false;  // the minimiser is a piece end (no interior stationary point)
  bool has_cp = false;    // cp holds the curve at s (the Newton solve's last evaluation)
  CurvePoint cp = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0};
};

// strict total order used to pick the winner: (g, vessel, s, seg). Two pieces give the same
// (g, vessel, s) only at a shared end; seg settles the one case where that end is a segment
// knot, so the winner is a function of p alone, never of the order pieces are visited in
inline bool better(const Foot& a, const Foot& b) {
  if (a.g != b.g) return a.g < b.g;
  if (a.vessel != b.vessel) return a.vessel < b.vessel;
  if (a.s != b.s) return a.s < b.s;
  return a.seg < b.seg;
}

struct Index {
  std::vector<Piece> pieces;      // sorted by vessel, then s
  std::vector<int> vessel_first;  // (nvessel + 1) first piece of each vessel
  std::vector<int> order;         // piece indices in leaf order
  std::vector<Node> nodes;        // nodes[0] is the root
  // the hinted fast path (see nearest): for piece i, near[near_first[i] .. near_first[i+1]) are
  // the other pieces j with key_ij = dist(box_i, box_j) - r_max_j < reach[i]; every piece not
  // listed has key >= reach[i], so its g at p is at least reach[i] - dist(p, box_i)
  std::vector<int> near_first;    // (npieces + 1)
  std::vector<int> near;          // piece indices, ascending key
  std::vector<double> reach;      // (npieces) [m]

  static Index build(const std::vector<Vessel>& vessels);
  int piece_at(int vessel, double s_m) const;  // piece of a vessel holding s (clamped)
};

// canonical foot point on one piece (depends on the piece and p only)
Foot foot_on_piece(const Centreline& line, const Piece& piece, int vessel, const Eigen::Vector3d& p);

// global minimiser of g over all tubes: the (g, vessel, s, seg)-least foot of all pieces. With a
// hint, the hinted piece and its near list, when the index's reach proves no other piece can
// compete; otherwise (and without a hint) the branch and bound over the hierarchy
Foot nearest(const std::vector<Vessel>& vessels, const Index& index, const Eigen::Vector3d& p, const Hint* hint);
// the fast path alone: folds the hinted piece's foot into best, then returns true (with best the
// winner) if the reach proves that only the near list can compete, after folding that in too
bool nearest_near(const std::vector<Vessel>& vessels, const Index& index, const Eigen::Vector3d& p, int hinted,
                  Foot& best);
// the branch and bound alone, seeded with a foot already found (g = +inf for none) whose piece
// (skip, -1 for none) it need not visit again; the same answer as nearest
Foot nearest_descent(const std::vector<Vessel>& vessels, const Index& index, const Eigen::Vector3d& p, Foot seed,
                     int skip);

// minimiser of g over one vessel only (build-time helper; linear in its pieces)
Foot nearest_on_vessel(const std::vector<Vessel>& vessels, const Index& index, int vessel, const Eigen::Vector3d& p);

}  // namespace cathlab::vessel::detail
