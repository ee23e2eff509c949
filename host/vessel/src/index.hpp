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
};

// strict total order used to pick the winner: (g, vessel, s)
inline bool better(const Foot& a, const Foot& b) {
  if (a.g != b.g) return a.g < b.g;
  if (a.vessel != b.vessel) return a.vessel < b.vessel;
  return a.s < b.s;
}

struct Index {
  std::vector<Piece> pieces;      // sorted by vessel, then s
  std::vector<int> vessel_first;  // (nvessel + 1) first piece of each vessel
  std::vector<int> order;         // piece indices in leaf order
  std::vector<Node> nodes;        // nodes[0] is the root

  static Index build(const std::vector<Vessel>& vessels);
  int piece_at(int vessel, double s_m) const;  // piece of a vessel holding s (clamped)
};

// canonical foot point on one piece (depends on the piece and p only)
Foot foot_on_piece(const Centreline& line, const Piece& piece, int vessel, const Eigen::Vector3d& p);

// global minimiser of g over all tubes (best-first branch and bound)
Foot nearest(const std::vector<Vessel>& vessels, const Index& index, const Eigen::Vector3d& p, const Hint* hint);

// minimiser of g over one vessel only (build-time helper; linear in its pieces)
Foot nearest_on_vessel(const std::vector<Vessel>& vessels, const Index& index, int vessel, const Eigen::Vector3d& p);

}  // namespace cathlab::vessel::detail
