// index tests: the hinted fast path (the hinted piece and its near list) gives bit for bit the
// answer of the full branch and bound and of the definition itself (the (g, vessel, s, seg)-least
// foot over every piece), with good, neighbouring, stale and bogus hints, on the builtin scenes
// (Y-tube, aortic arches, the 1.3 m straight tube of the 1 m bench, the torus) and random trees;
// points inside and near every vessel, on centrelines, around junctions and beyond the ends.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/scene.hpp"
#include "index.hpp"
#include "random_tree.hpp"

namespace cathlab::vessel {
namespace {

using detail::Foot;
using detail::Index;

// the tree's vessels and an index built from them exactly as Tree::build does (deterministic)
struct Indexed {
  Tree tree;
  std::vector<Vessel> vessels;
  Index ix;
  explicit Indexed(Tree t) : tree(std::move(t)), vessels(tree.vessels().begin(), tree.vessels().end()) {
    ix = Index::build(vessels);
  }
};

// the definition: the (g, vessel, s, seg)-least foot over every piece, no pruning
Foot brute_force(const Indexed& t, const Eigen::Vector3d& p) {
  Foot best;
  best.g = INFINITY;
  best.vessel = INT32_MAX;
  best.s = INFINITY;
  for (const detail::Piece& pc : t.ix.pieces) {
    const Foot f = detail::foot_on_piece(t.vessels[pc.vessel].line, pc, pc.vessel, p);
    if (detail::better(f, best)) best = f;
  }
  return best;
}

bool same_foot(const Foot& a, const Foot& b) {
  return a.g == b.g && a.s == b.s && a.vessel == b.vessel && a.seg == b.seg && a.endpoint == b.endpoint;
}

bool same_query(const WallQuery& a, const WallQuery& b) {
  return a.d_m == b.d_m && a.value == b.value && a.gradient == b.gradient && a.hessian == b.hessian &&
         a.normal_W == b.normal_W && a.q_W == b.q_W && a.r_m == b.r_m && a.vessel == b.vessel && a.s_m == b.s_m &&
         a.inside == b.inside && a.at_cap == b.at_cap;
}

// test points: inside and near every vessel (0 to 1.3 radii off the axis, some to 2.5, some exactly on it,
// as a catheter centred in a straight tube is), beyond both ends, and around every junction
std::vector<Eigen::Vector3d> points_for(const Tree& t, std::mt19937& rng, int per_vessel) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto dir = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  std::vector<Eigen::Vector3d> out;
  for (int v = 0; v < t.size(); ++v) {
    const Vessel& ves = t.vessel(v);
    const Centreline& line = ves.line;
    for (int i = 0; i < per_vessel; ++i) {
      const CurvePoint cp = line.eval(line.s_end() * u(rng));
      const Eigen::Vector3d n = cp.dc.cross(dir()).normalized();
      const double k = (i % 10 == 0) ? 0.0 : (i % 10 == 1 ? 2.5 : 1.3) * u(rng);  // every tenth on the centreline
      out.push_back(cp.c + k * cp.r * n);
    }
    // beyond and around both ends (caps, buried starts)
    for (double s : {0.0, line.s_end()}) {
      const CurvePoint cp = line.eval(s);
      for (int i = 0; i < per_vessel / 10 + 2; ++i) out.push_back(cp.c + 1.5 * cp.r * u(rng) * dir());
    }
    // around the junction with the parent, where pieces of two vessels overlap
    if (ves.parent >= 0) {
      const CurvePoint cp = t.vessel(ves.parent).line.eval(ves.parent_s_m);
      for (int i = 0; i < per_vessel / 5 + 2; ++i) out.push_back(cp.c + 1.5 * cp.r * u(rng) * dir());
    }
  }
  return out;
}

struct Counts {
  int points = 0, fast = 0, fast_good_hint = 0, good_hints = 0;
};

// every point with no hint, its own answer as hint (the warm start of a Newton loop, moved a
// little), the neighbouring pieces' s, a random s on the same vessel, a random vessel (stale)
// and out-of-range hints: all bit-identical to the definition, Foot and WallQuery alike
void check_tree(const Indexed& t, const std::vector<Eigen::Vector3d>& pts, std::mt19937& rng, const char* name,
                Counts& c) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double radius = 8.3e-4;  // a 5 F catheter
  for (const Eigen::Vector3d& p : pts) {
    ++c.points;
    const Foot ref = brute_force(t, p);
    const Foot cold = detail::nearest(t.vessels, t.ix, p, nullptr);
    ASSERT_TRUE(same_foot(cold, ref)) << name << ": descent differs from the definition at " << p.transpose();
    const WallQuery q0 = t.tree.query(p, radius);

    // the answer at a point nearby: the hint a material point carries to its next query
    const Eigen::Vector3d p_prev = p + 3e-4 * u(rng) * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    const Hint own = t.tree.query(p_prev, radius).hint();
    const int own_piece = t.ix.piece_at(own.vessel, own.s_m);
    std::vector<Hint> hints = {own, ref.vessel >= 0 ? Hint{ref.vessel, ref.s} : own};
    for (int dk : {-2, -1, 1, 2}) {
      const int k = own_piece + dk;
      if (k >= 0 && k < static_cast<int>(t.ix.pieces.size())) {
        const detail::Piece& pc = t.ix.pieces[k];
        hints.push_back({pc.vessel, 0.5 * (pc.s0 + pc.s1)});
      }
    }
    const int rv = std::uniform_int_distribution<int>(0, t.tree.size() - 1)(rng);
    hints.push_back({ref.vessel, t.vessels[ref.vessel].line.s_end() * u(rng)});
    hints.push_back({rv, t.vessels[rv].line.s_end() * u(rng)});
    hints.push_back({rv, -1.0});
    hints.push_back({rv, 1e3});
    hints.push_back({t.tree.size(), 0.0});
    hints.push_back({-7, 0.0});
    for (size_t h = 0; h < hints.size(); ++h) {
      const Hint& hint = hints[h];
      const Foot warm = detail::nearest(t.vessels, t.ix, p, &hint);
      ASSERT_TRUE(same_foot(warm, ref)) << name << ": hint " << h << " (" << hint.vessel << ", " << hint.s_m
                                        << ") changes the foot at " << p.transpose();
      ASSERT_TRUE(same_query(t.tree.query(p, radius, &hint), q0))
          << name << ": hint " << h << " changes the query at " << p.transpose();
      if (hint.vessel >= 0 && hint.vessel < t.tree.size()) {
        Foot near;
        near.g = INFINITY;
        near.vessel = INT32_MAX;
        near.s = INFINITY;
        const bool fast = detail::nearest_near(t.vessels, t.ix, p, t.ix.piece_at(hint.vessel, hint.s_m), near);
        if (fast) {
          ASSERT_TRUE(same_foot(near, ref)) << name << ": the fast path proved a wrong answer at " << p.transpose();
          ++c.fast;
        }
        if (h == 0) {
          ++c.good_hints;
          c.fast_good_hint += fast ? 1 : 0;
        }
      }
    }
  }
}

void check_scene(Tree tree, unsigned seed, int per_vessel, const char* name, double min_fast_fraction) {
  const Indexed t(std::move(tree));
  std::mt19937 rng(seed);
  const auto pts = points_for(t.tree, rng, per_vessel);
  Counts c;
  check_tree(t, pts, rng, name, c);
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_GT(c.points, 0);
  // the point of the exercise: with a material point's own hint the fast path usually applies
  // (the fraction is a property of the scene, printed; the bound is there so the test covers it)
  const double frac = double(c.fast_good_hint) / c.good_hints;
  std::printf("%s: %d points, %d pieces, fast path for %.0f%% of own hints, %d fast answers checked\n", name,
              c.points, static_cast<int>(t.ix.pieces.size()), 100.0 * frac, c.fast);
  EXPECT_GE(frac, min_fast_fraction) << name;
}

TEST(Index, FastPathIsBitIdenticalYTube) { check_scene(build_scene(y_tube_scene()).tree, 1, 400, "y_tube", 0.5); }

TEST(Index, FastPathIsBitIdenticalAorticArches) {
  check_scene(build_scene(aortic_arch_scene(ArchType::I)).tree, 2, 120, "aortic_arch_I", 0.5);
  check_scene(build_scene(aortic_arch_scene(ArchType::III)).tree, 3, 60, "aortic_arch_III", 0.5);
}

TEST(Index, FastPathIsBitIdenticalLongStraightTube) {
  // the 1.3 m tube of the 1 m bench (bench_states.hpp): one 1.3 m segment cut into 4 mm pieces
  check_scene(build_scene(straight_tube_scene(1.3, 0.004)).tree, 4, 1500, "straight_1.3m", 0.5);
}

TEST(Index, FastPathIsBitIdenticalTorusAndRandomTrees) {
  check_scene(build_scene(torus_tube_scene()).tree, 5, 400, "torus", 0.5);
  for (unsigned seed = 60; seed < 63; ++seed) check_scene(Tree::build(testing::random_tree_def(seed, 8)), seed, 60, "random", 0.3);
}

TEST(Index, NearListsHoldEveryPieceBelowTheReach) {
  // the invariant the fast path rests on, against the O(n^2) definition
  for (const Tree& tree : {build_scene(aortic_arch_scene(ArchType::II)).tree, build_scene(y_tube_scene()).tree,
                           Tree::build(testing::random_tree_def(70, 10))}) {
    const Indexed t(tree);
    const int np = static_cast<int>(t.ix.pieces.size());
    ASSERT_EQ(static_cast<int>(t.ix.near_first.size()), np + 1);
    for (int i = 0; i < np; ++i) {
      const detail::Piece& a = t.ix.pieces[i];
      std::vector<bool> listed(np, false);
      for (int k = t.ix.near_first[i]; k < t.ix.near_first[i + 1]; ++k) listed[t.ix.near[k]] = true;
      EXPECT_FALSE(listed[i]);
      for (int j = 0; j < np; ++j) {
        if (j == i || listed[j]) continue;
        const detail::Piece& b = t.ix.pieces[j];
        const double gap = (b.lo - a.hi).cwiseMax(a.lo - b.hi).cwiseMax(0.0).norm();
        ASSERT_GE(gap - b.r_max, t.ix.reach[i]) << "piece " << j << " left off the near list of " << i;
      }
      // neighbours along the vessel always make the list (their boxes touch)
      if (i + 1 < np && t.ix.pieces[i + 1].vessel == a.vessel) {
        EXPECT_TRUE(listed[i + 1]) << i;
      }
    }
  }
}

TEST(Index, MovingPointsWithTheirOwnHintsMatchColdQueries) {
  // a catheter-like walk: each material point carries its last answer as hint while it moves
  // in small steps along and across the vessels, crossing pieces, junctions and ends
  const Tree tree = build_scene(aortic_arch_scene(ArchType::I)).tree;
  std::mt19937 rng(9);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts = points_for(tree, rng, 20);
  std::vector<Hint> hints(pts.size());
  int compared = 0;
  for (int step = 0; step < 40; ++step) {
    for (size_t i = 0; i < pts.size(); ++i) {
      pts[i] += 1e-3 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      const WallQuery warm = tree.query(pts[i], 8.3e-4, hints[i].vessel >= 0 ? &hints[i] : nullptr);
      const WallQuery cold = tree.query(pts[i], 8.3e-4);
      ASSERT_TRUE(same_query(warm, cold)) << "step " << step << " point " << i;
      EXPECT_EQ(tree.distance(pts[i], 8.3e-4, &hints[i]), tree.distance(pts[i], 8.3e-4));
      hints[i] = warm.hint();
      ++compared;
    }
  }
  EXPECT_EQ(compared, 40 * static_cast<int>(pts.size()));
}

}  // namespace
}  // namespace cathlab::vessel
