// index — cutting centrelines into boxed pieces and the hierarchy over them.
#include "index.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

namespace cathlab::vessel::detail {

namespace {

void build_node(Index& ix, int node, int first, int count) {
  Node nd;
  nd.lo = Eigen::Vector3d::Constant(1e300);
  nd.hi = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d clo = nd.lo, chi = nd.hi;
  for (int i = first; i < first + count; ++i) {
    const Piece& pc = ix.pieces[ix.order[i]];
    nd.lo = nd.lo.cwiseMin(pc.lo);
    nd.hi = nd.hi.cwiseMax(pc.hi);
    nd.r_max = std::max(nd.r_max, pc.r_max);
    const Eigen::Vector3d mid = 0.5 * (pc.lo + pc.hi);
    clo = clo.cwiseMin(mid);
    chi = chi.cwiseMax(mid);
  }
  constexpr int kLeaf = 2;
  if (count <= kLeaf) {
    nd.first = first;
    nd.count = count;
    ix.nodes[node] = nd;
    return;
  }
  // median split along the longest axis of the piece centres
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(ix.order.begin() + first, ix.order.begin() + first + half, ix.order.begin() + first + count,
                   [&](int a, int b) {
                     const double ca = ix.pieces[a].lo[axis] + ix.pieces[a].hi[axis];
                     const double cb = ix.pieces[b].lo[axis] + ix.pieces[b].hi[axis];
                     return ca != cb ? ca < cb : a < b;
                   });
  nd.left = static_cast<int>(ix.nodes.size());
  nd.right = nd.left + 1;
  ix.nodes.emplace_back();
  ix.nodes.emplace_back();
  ix.nodes[node] = nd;
  build_node(ix, nd.left, first, half);
  build_node(ix, nd.right, first + half, count - half);
}

// squared distance from p to a box
double box_dist2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d e = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return e.squaredNorm();
}

// true if no point of the box's tubes can beat best: dist(p, box) - r_max > best, without a sqrt
bool prunable(const Eigen::Vector3d& p, const Node& nd, double best) {
  const double t = best + nd.r_max;
  return t < 0.0 || box_dist2(p, nd.lo, nd.hi) > t * t;
}

// g and its first two s-derivatives, with the curve point they came from
struct GEval {
  double g, gp, gpp;
  CurvePoint cp;
};

inline GEval eval_g(const Centreline& line, int seg, double s, const Eigen::Vector3d& p) {
  GEval out;
  out.cp = line.eval_segment(seg, s);
  const CurvePoint& cp = out.cp;
  const Eigen::Vector3d e = p - cp.c;
  const double rho = e.norm();
  out.g = rho - cp.r;
  if (rho < 1e-15) {
    // p on the centreline: n is undefined, the distance term has a kink of slope |c'|
    out.gp = -cp.dr;
    out.gpp = 1e15 * cp.dc.squaredNorm();
    return out;
  }
  const Eigen::Vector3d n = e / rho;
  const double nc = n.dot(cp.dc);
  out.gp = -nc - cp.dr;
  out.gpp = (cp.dc.squaredNorm() - nc * nc) / rho - n.dot(cp.ddc) - cp.ddr;
  return out;
}

// lower bound of g on a piece: distance to its chord less the chord deviation and r_max
double piece_bound(const Eigen::Vector3d& p, const Piece& pc) {
  const Eigen::Vector3d ab = pc.b - pc.a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - pc.a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - pc.a - t * ab).norm() - pc.dev - pc.r_max;
}

// g and g' at a piece end from the stored end values (same numbers eval_g would produce)
struct EndG {
  double g, gp;
};
inline EndG end_g(const Eigen::Vector3d& c, const Eigen::Vector3d& dc, double r, double dr, const Eigen::Vector3d& p) {
  const Eigen::Vector3d e = p - c;
  const double rho = e.norm();
  EndG out;
  out.g = rho - r;
  out.gp = rho < 1e-15 ? -dr : -Eigen::Vector3d(e / rho).dot(dc) - dr;
  return out;
}

// distance between two boxes (0 if they overlap)
double box_box_dist(const Eigen::Vector3d& lo1, const Eigen::Vector3d& hi1, const Eigen::Vector3d& lo2,
                    const Eigen::Vector3d& hi2) {
  return (lo2 - hi1).cwiseMax(lo1 - hi2).cwiseMax(0.0).norm();
}

// near list of piece i (see Index): candidates from the hierarchy, the nearest kMaxNear kept
// and reach lowered to the first one left out, so that a junction's crowd stays a short list
void build_near(Index& ix, int i, std::vector<std::pair<double, int>>& cand) {
  // reach in radii of the piece: a point up to ~r/2 outside the wall of the hinted piece is
  // still proven (its g + dist(p, box) stays below 2 r)
  constexpr double kReach = 2.0;
  constexpr int kMaxNear = 24;
  const Piece& pc = ix.pieces[i];
  double reach = kReach * pc.r_max;
  cand.clear();
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = ix.nodes[stack[--top]];
    if (box_box_dist(pc.lo, pc.hi, nd.lo, nd.hi) - nd.r_max >= reach) continue;
    if (nd.count > 0) {
      for (int k = nd.first; k < nd.first + nd.count; ++k) {
        const int j = ix.order[k];
        if (j == i) continue;
        const Piece& pj = ix.pieces[j];
        const double key = box_box_dist(pc.lo, pc.hi, pj.lo, pj.hi) - pj.r_max;
        if (key < reach) cand.emplace_back(key, j);
      }
      continue;
    }
    assert(top + 2 <= 128);
    stack[top++] = nd.left;
    stack[top++] = nd.right;
  }
  std::sort(cand.begin(), cand.end());
  if (static_cast<int>(cand.size()) > kMaxNear) {
    reach = cand[kMaxNear].first;
    while (!cand.empty() && cand.back().first >= reach) cand.pop_back();
  }
  ix.reach[i] = reach;
  for (const auto& c : cand) ix.near.push_back(c.second);
  ix.near_first[i + 1] = static_cast<int>(ix.near.size());
}

}  // namespace

Index Index::build(const std::vector<Vessel>& vessels) {
  Index ix;
  ix.vessel_first.push_back(0);
  for (int v = 0; v < static_cast<int>(vessels.size()); ++v) {
    const Centreline& line = vessels[v].line;
    for (int k = 0; k < line.segment_count(); ++k) {
      const Segment& sg = line.segment(k);
      // curvature and radius bounds on the segment: c'' and r'' are linear in s, so their
      // extreme magnitudes sit at the segment ends
      const CurvePoint e0 = line.eval_segment(k, sg.s0), e1 = line.eval_segment(k, sg.s0 + sg.h);
      const double ddc_max = std::max(e0.ddc.norm(), e1.ddc.norm());
      const double ddr_max = std::max(std::abs(e0.ddr), std::abs(e1.ddr));
      double r_min = 1e300;
      constexpr int kProbe = 8;
      for (int i = 0; i <= kProbe; ++i) r_min = std::min(r_min, line.eval_segment(k, sg.s0 + sg.h * i / kProbe).r);
      // piece length: at most the smallest radius, and short enough to turn by < ~20 degrees
      double len = std::min(std::max(r_min, 1e-6), sg.h);
      if (ddc_max > 0) len = std::min(len, 0.35 / ddc_max);
      const int npieces = std::max(1, static_cast<int>(std::ceil(sg.h / len - 1e-9)));
      for (int j = 0; j < npieces; ++j) {
        Piece pc;
        pc.vessel = v;
        pc.seg = k;
        pc.s0 = sg.s0 + sg.h * j / npieces;
        pc.s1 = (j + 1 == npieces) ? sg.s0 + sg.h : sg.s0 + sg.h * (j + 1) / npieces;
        // box the curve by 5 samples; between samples spaced w the cubic leaves the chord by
        // at most w^2/8 max|c''|, and r exceeds the chord value by at most w^2/8 max|r''|
        constexpr int kSamples = 4;
        const double w = (pc.s1 - pc.s0) / kSamples;
        pc.lo = Eigen::Vector3d::Constant(1e300);
        pc.hi = Eigen::Vector3d::Constant(-1e300);
        for (int i = 0; i <= kSamples; ++i) {
          const CurvePoint cp = line.eval_segment(k, pc.s0 + w * i);
          pc.lo = pc.lo.cwiseMin(cp.c);
          pc.hi = pc.hi.cwiseMax(cp.c);
          pc.r_max = std::max(pc.r_max, cp.r);
        }
        // the whole stretch leaves its chord by at most len^2/8 max|c''|
        const CurvePoint q0 = line.eval_segment(k, pc.s0), q1 = line.eval_segment(k, pc.s1);
        pc.a = q0.c;
        pc.b = q1.c;
        pc.dc0 = q0.dc;
        pc.dc1 = q1.dc;
        pc.r0 = q0.r;
        pc.r1 = q1.r;
        pc.dr0 = q0.dr;
        pc.dr1 = q1.dr;
        pc.dev = (pc.s1 - pc.s0) * (pc.s1 - pc.s0) / 8.0 * ddc_max * (1.0 + 1e-9) + 1e-12;
        const double pad = w * w / 8.0 * ddc_max * (1.0 + 1e-9) + 1e-12;
        pc.lo.array() -= pad;
        pc.hi.array() += pad;
        pc.r_max += w * w / 8.0 * ddr_max * (1.0 + 1e-9) + 1e-12;
        ix.pieces.push_back(pc);
      }
    }
    ix.vessel_first.push_back(static_cast<int>(ix.pieces.size()));
  }
  ix.order.resize(ix.pieces.size());
  std::iota(ix.order.begin(), ix.order.end(), 0);
  ix.nodes.reserve(2 * ix.pieces.size() + 1);
  ix.nodes.emplace_back();
  if (!ix.pieces.empty()) build_node(ix, 0, 0, static_cast<int>(ix.pieces.size()));
  const int np = static_cast<int>(ix.pieces.size());
  ix.near_first.assign(np + 1, 0);
  ix.reach.assign(np, -INFINITY);
  std::vector<std::pair<double, int>> cand;
  for (int i = 0; i < np; ++i) build_near(ix, i, cand);
  return ix;
}

int Index::piece_at(int vessel, double s_m) const {
  const int a = vessel_first[vessel], b = vessel_first[vessel + 1];
  auto it = std::upper_bound(pieces.begin() + a, pieces.begin() + b, s_m,
                             [](double s, const Piece& pc) { return s < pc.s1; });
  if (it == pieces.begin() + b) return b - 1;
  return static_cast<int>(it - pieces.begin());
}

Foot foot_on_piece(const Centreline& line, const Piece& pc, int vessel, const Eigen::Vector3d& p) {
  Foot f;
  f.vessel = vessel;
  f.seg = pc.seg;
  const EndG a = end_g(pc.a, pc.dc0, pc.r0, pc.dr0, p);
  const EndG b = end_g(pc.b, pc.dc1, pc.r1, pc.dr1, p);
  if (a.gp >= 0.0 || b.gp <= 0.0) {
    // no bracketed stationary point: the minimum of a unimodal stretch is an end
    f.endpoint = true;
    bool take_a;
    if (a.gp >= 0.0 && b.gp <= 0.0) take_a = a.g <= b.g;
    else take_a = a.gp >= 0.0;
    f.s = take_a ? pc.s0 : pc.s1;
    f.g = take_a ? a.g : b.g;
    return f;
  }
  // safeguarded newton on g'(s) = 0 inside the bracket, started from the secant root
  double lo = pc.s0, hi = pc.s1;
  double s = lo - a.gp * (hi - lo) / (b.gp - a.gp);
  GEval e = eval_g(line, pc.seg, s, p);
  // run to rounding level: the normal n (hence eq. 5) is sensitive to s* even where g is not
  const double tiny = 1e-15 + 4e-16 * std::abs(pc.s1);
  for (int it = 0; it < 60; ++it) {
    if (e.gp == 0.0) break;
    if (e.gp < 0.0) lo = s; else hi = s;
    double sn = (e.gpp > 0.0) ? s - e.gp / e.gpp : 0.5 * (lo + hi);
    if (!(sn > lo && sn < hi)) sn = 0.5 * (lo + hi);
    // a newton step below rounding: s is converged (quadratically, so to about that step)
    if (std::abs(sn - s) < tiny || hi - lo < tiny) break;
    s = sn;
    e = eval_g(line, pc.seg, s, p);
  }
  f.s = s;
  f.g = e.g;
  f.has_cp = true;
  f.cp = e.cp;
  return f;
}

Foot nearest_descent(const std::vector<Vessel>& vessels, const Index& ix, const Eigen::Vector3d& p, Foot best,
                     int skip) {
  // depth-first traversal with an explicit stack, nearer child first; a node is pruned only
  // if its bound strictly exceeds the best g, so ties stay in play for the (g, vessel, s) order
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = ix.nodes[stack[--top]];
    if (prunable(p, nd, best.g)) continue;
    if (nd.count > 0) {
      for (int i = nd.first; i < nd.first + nd.count; ++i) {
        const int pi = ix.order[i];
        if (pi == skip) continue;  // already evaluated, identically
        const Piece& pc = ix.pieces[pi];
        if (piece_bound(p, pc) > best.g) continue;
        const Foot f = foot_on_piece(vessels[pc.vessel].line, pc, pc.vessel, p);
        if (better(f, best)) best = f;
      }
      continue;
    }
    const Node& l = ix.nodes[nd.left];
    const Node& r = ix.nodes[nd.right];
    const double ll = box_dist2(p, l.lo, l.hi), lr = box_dist2(p, r.lo, r.hi);
    assert(top + 2 <= 128);
    if (ll <= lr) {
      stack[top++] = nd.right;
      stack[top++] = nd.left;
    } else {
      stack[top++] = nd.left;
      stack[top++] = nd.right;
    }
  }
  return best;
}

bool nearest_near(const std::vector<Vessel>& vessels, const Index& ix, const Eigen::Vector3d& p, int hinted,
                  Foot& best) {
  const Piece& hp = ix.pieces[hinted];
  const Foot fh = foot_on_piece(vessels[hp.vessel].line, hp, hp.vessel, p);
  if (better(fh, best)) best = fh;
  // every piece off the near list has g >= reach - dist(p, box); if that lies strictly above
  // the best g found here (which only falls while the list is scanned, so one test before it
  // suffices), the winner is among the hinted piece and its list. The margin covers the
  // rounding of the boxes' distances (~1e-16 of the coordinates)
  const double t = std::sqrt(box_dist2(p, hp.lo, hp.hi));
  const double margin = 1e-9 + 1e-12 * p.cwiseAbs().maxCoeff();
  if (!(best.g + t < ix.reach[hinted] - margin)) return false;
  for (int k = ix.near_first[hinted]; k < ix.near_first[hinted + 1]; ++k) {
    const Piece& pc = ix.pieces[ix.near[k]];
    // box first (no root), then the chord; strictly: a tie stays in play, as in the descent
    const double tb = best.g + pc.r_max;
    if (tb < 0.0 || box_dist2(p, pc.lo, pc.hi) > tb * tb) continue;
    if (piece_bound(p, pc) > best.g) continue;
    const Foot f = foot_on_piece(vessels[pc.vessel].line, pc, pc.vessel, p);
    if (better(f, best)) best = f;
  }
  return true;
}

Foot nearest(const std::vector<Vessel>& vessels, const Index& ix, const Eigen::Vector3d& p, const Hint* hint) {
  Foot best;
  best.g = INFINITY;
  best.vessel = INT32_MAX;
  best.s = INFINITY;
  if (ix.pieces.empty()) return best;
  if (!hint || hint->vessel < 0 || hint->vessel >= static_cast<int>(vessels.size()))
    return nearest_descent(vessels, ix, p, best, -1);
  // the hinted piece first: its near list if the reach proves it, else the descent with its
  // foot as the first bound
  const int hinted = ix.piece_at(hint->vessel, hint->s_m);
  if (nearest_near(vessels, ix, p, hinted, best)) return best;
  return nearest_descent(vessels, ix, p, best, hinted);
}

Foot nearest_on_vessel(const std::vector<Vessel>& vessels, const Index& ix, int vessel, const Eigen::Vector3d& p) {
  Foot best;
  best.g = INFINITY;
  best.vessel = vessel;
  for (int i = ix.vessel_first[vessel]; i < ix.vessel_first[vessel + 1]; ++i) {
    const Foot f = foot_on_piece(vessels[vessel].line, ix.pieces[i], vessel, p);
    if (better(f, best)) best = f;
  }
  return best;
}

}  // namespace cathlab::vessel::detail
