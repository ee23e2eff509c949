// query tests: wall distance, potential, gradient and Hessian against finite differences,
// nearest point against brute-force sampling, union semantics, caps, determinism.
#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "cathlab/vessel/tree.hpp"
#include "index.hpp"
#include "random_tree.hpp"

namespace cathlab::vessel {
namespace {

constexpr double kAlpha = 1000.0;  // [N/m^2], any positive value works: P scales with it

VesselDef straight(const std::string& name, Eigen::Vector3d a, Eigen::Vector3d b, double r0, double r1) {
  VesselDef v;
  v.name = name;
  v.points_m = {a, b};
  v.radii_m = {r0, r1};
  return v;
}

// the paper's Y-tube, unit 10 mm: trunk along +z, two branches at +-30 degrees
TreeDef y_tube() {
  TreeDef def;
  const double u = 0.01;
  def.vessels.push_back(straight("trunk", {0, 0, 0}, {0, 0, 6 * u}, u, u));
  const double a = 30.0 * std::numbers::pi / 180.0;
  def.vessels.push_back(straight("left", {0, 0, 6 * u}, {-6 * u * std::sin(a), 0, 6 * u + 6 * u * std::cos(a)}, u, u));
  def.vessels.push_back(straight("right", {0, 0, 6 * u}, {6 * u * std::sin(a), 0, 6 * u + 6 * u * std::cos(a)}, u, u));
  def.vessels[1].parent = def.vessels[2].parent = "trunk";
  def.wall_alpha = kAlpha;
  return def;
}

// a tapering S-bend with varying radius (exercises r' and r'' terms)
TreeDef s_bend() {
  TreeDef def;
  VesselDef v;
  v.name = "s";
  for (int i = 0; i < 9; ++i) {
    const double t = i / 8.0;
    v.points_m.emplace_back(0.08 * t, 0.015 * std::sin(2 * std::numbers::pi * t), 0.004 * t * t);
    v.radii_m.push_back(0.004 - 0.0015 * t + 0.0005 * std::sin(5 * t));
  }
  def.vessels.push_back(v);
  def.wall_alpha = kAlpha;
  return def;
}

// finite-difference check of gradient and Hessian at p; returns false if p was skipped
// because the 5-point stencil crosses a regime boundary (wall d = 0, another vessel, segment
// or a cap), where the potential is only C1 and a difference quotient is meaningless.
struct FdResult {
  bool checked = false;
  double grad_err = 0, grad_tol = 0, hess_err = 0, hess_tol = 0;
};

FdResult fd_check(const Tree& t, const Eigen::Vector3d& p, double R, const QueryOptions& opt, double h) {
  FdResult out;
  const WallQuery q0 = t.query(p, R, nullptr, opt);
  if (std::abs(q0.d_m) < 4 * h) return out;
  const int seg0 = t.vessel(q0.vessel).line.segment_at(q0.s_m);
  Eigen::Vector3d g_fd, g_fd2;
  Eigen::Matrix3d H_fd;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = h;
    WallQuery qs[4] = {t.query(p + e, R, nullptr, opt), t.query(p - e, R, nullptr, opt),
                       t.query(p + 2 * e, R, nullptr, opt), t.query(p - 2 * e, R, nullptr, opt)};
    for (const WallQuery& q : qs)
      if (q.vessel != q0.vessel || q.at_cap != q0.at_cap || q.inside != q0.inside ||
          t.vessel(q.vessel).line.segment_at(q.s_m) != seg0)
        return out;
    g_fd[k] = (qs[0].value - qs[1].value) / (2 * h);
    g_fd2[k] = (qs[2].value - qs[3].value) / (4 * h);
    H_fd.col(k) = (qs[0].gradient - qs[1].gradient) / (2 * h);
    // richardson: the error of the h-quotient is about a third of its change from 2h
    const Eigen::Vector3d H2 = (qs[2].gradient - qs[3].gradient) / (4 * h);
    out.hess_tol = std::max(out.hess_tol, (H_fd.col(k) - H2).norm());
  }
  const double gscale = kAlpha * std::abs(q0.d_m);
  const double hscale = q0.hessian.norm() + kAlpha;
  // tolerance: 2x the richardson estimate of the truncation error (the h-quotient's error is
  // a third of its change from 2h), plus the rounding noise of the differenced quantities
  // divided by h. The noise floor is ~1e-12 relative: p - q cancels digits when |p| >> |p - q|,
  // and the foot point is only good to rounding; measured by sweeping h on failing points.
  out.grad_tol = 2.0 * (g_fd - g_fd2).norm() / 3.0 + 1e-12 * (q0.value + gscale * h) / h + 1e-8 * gscale;
  out.hess_tol = 2.0 * out.hess_tol / 3.0 + 1e-12 * (gscale + hscale * h) / h + 1e-8 * hscale;
  out.grad_err = (g_fd - q0.gradient).norm();
  out.hess_err = (H_fd - q0.hessian).norm();
  out.checked = true;
  return out;
}

// random points in a shell around the tree: inside, near the wall and outside
std::vector<Eigen::Vector3d> points_around(const Tree& t, std::mt19937& rng, int n) {
  std::vector<Eigen::Vector3d> out;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d lo = t.bounds_min(), hi = t.bounds_max();
  const Eigen::Vector3d pad = 0.1 * (hi - lo);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = lo[k] - pad[k] + u(rng) * (hi[k] - lo[k] + 2 * pad[k]);
    out.push_back(p);
  }
  return out;
}

// points at a given signed distance band from the wall, near random centreline points
std::vector<Eigen::Vector3d> points_near_wall(const Tree& t, std::mt19937& rng, int n, double d_lo, double d_hi) {
  std::vector<Eigen::Vector3d> out;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  while (static_cast<int>(out.size()) < n) {
    const int v = std::uniform_int_distribution<int>(0, t.size() - 1)(rng);
    // include the ends (caps) with s drawn slightly beyond [0, L]
    const double L = t.vessel(v).line.s_end();
    const double s = std::clamp(-0.1 * L + 1.2 * L * u(rng), 0.0, L);
    const CurvePoint cp = t.vessel(v).line.eval(s);
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double off = cp.r + d_lo + (d_hi - d_lo) * u(rng);
    out.push_back(cp.c + off * dir);
  }
  return out;
}

void check_fd_on(const Tree& t, unsigned seed, int& checked) {
  std::mt19937 rng(seed);
  QueryOptions opt;
  opt.alpha = kAlpha;
  const double rmin = t.vessel(0).r_min_m;
  auto pts = points_near_wall(t, rng, 300, -0.5 * rmin, 1.5 * rmin);
  auto far = points_around(t, rng, 100);
  pts.insert(pts.end(), far.begin(), far.end());
  for (const auto& p : pts) {
    for (double R : {0.0, 0.3 * rmin}) {
      const FdResult r = fd_check(t, p, R, opt, 1e-4 * rmin);
      if (!r.checked) continue;
      ++checked;
      EXPECT_LE(r.grad_err, r.grad_tol) << "p = " << p.transpose() << " R = " << R;
      EXPECT_LE(r.hess_err, r.hess_tol) << "p = " << p.transpose() << " R = " << R;
    }
  }
}

TEST(Query, GradientAndHessianMatchFiniteDifferencesYTube) {
  const Tree t = Tree::build(y_tube());
  int checked = 0;
  check_fd_on(t, 1, checked);
  // bifurcation neighbourhood: points around the junction at z = 60 mm
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  QueryOptions opt;
  opt.alpha = kAlpha;
  int near_junction = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d p(0.02 * u(rng), 0.02 * u(rng), 0.06 + 0.02 * u(rng));
    const FdResult r = fd_check(t, p, 0.002, opt, 1e-6);
    if (!r.checked) continue;
    ++near_junction;
    EXPECT_LE(r.grad_err, r.grad_tol) << p.transpose();
    EXPECT_LE(r.hess_err, r.hess_tol) << p.transpose();
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(near_junction, 100);
}

TEST(Query, GradientAndHessianMatchFiniteDifferencesTaperedBend) {
  const Tree t = Tree::build(s_bend());
  int checked = 0;
  check_fd_on(t, 2, checked);
  EXPECT_GT(checked, 200);
}

TEST(Query, GradientAndHessianMatchFiniteDifferencesRandomTrees) {
  int checked = 0;
  for (unsigned seed = 10; seed < 14; ++seed) {
    TreeDef def = testing::random_tree_def(seed, 6);
    def.wall_alpha = kAlpha;
    check_fd_on(Tree::build(def), seed, checked);
  }
  EXPECT_GT(checked, 800);
}

TEST(Query, GradientAndHessianMatchFiniteDifferencesBeyondCaps) {
  // points beyond both free ends of the tapered bend: the hemispherical caps
  const Tree t = Tree::build(s_bend());
  const Centreline& line = t.vessel(0).line;
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  QueryOptions opt;
  opt.alpha = kAlpha;
  int caps = 0;
  for (double s_end : {0.0, line.s_end()}) {
    const CurvePoint cp = line.eval(s_end);
    const Eigen::Vector3d out_dir = (s_end == 0.0 ? -1.0 : 1.0) * cp.dc.normalized();
    for (int i = 0; i < 200; ++i) {
      Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      if (dir.dot(out_dir) < 0.2) dir = (dir + out_dir).normalized();
      const Eigen::Vector3d p = cp.c + cp.r * (0.5 + 1.5 * u(rng)) * dir;
      const WallQuery q = t.query(p, 0.0, nullptr, opt);
      if (!q.at_cap) continue;
      EXPECT_NEAR(q.d_m, (p - cp.c).norm() - cp.r, 1e-15);  // the sphere about the end point
      const FdResult r = fd_check(t, p, 0.0, opt, 1e-7);
      if (!r.checked) continue;
      ++caps;
      EXPECT_LE(r.grad_err, r.grad_tol) << p.transpose();
      EXPECT_LE(r.hess_err, r.hess_tol) << p.transpose();
    }
  }
  EXPECT_GT(caps, 100);
}

TEST(Query, PotentialIsC1AcrossTheWall) {
  // on the wall (d = 0) P is C1: the gradient vanishes and a central difference of P across the
  // wall is alpha h / 4 along the normal (half the quadratic side), so |fd - grad| <= alpha h
  const Tree t = Tree::build(s_bend());
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::uniform_real_distribution<double> ang(0.0, 2 * std::numbers::pi);
  QueryOptions opt;
  opt.alpha = kAlpha;
  const double R = 0.0005, h = 1e-7;
  int on_wall = 0;
  for (int i = 0; i < 300; ++i) {
    const Centreline& line = t.vessel(0).line;
    const CurvePoint cp = line.eval(line.s_end() * u(rng));
    const Eigen::Vector3d tan = cp.dc.normalized();
    const Eigen::Vector3d e1 = tan.unitOrthogonal(), e2 = tan.cross(e1);
    const double a = ang(rng);
    // a point at distance r - R from the axis, then projected onto d = 0 by two newton steps
    Eigen::Vector3d p = cp.c + (cp.r - R) * (std::cos(a) * e1 + std::sin(a) * e2);
    for (int k = 0; k < 2; ++k) {
      const WallQuery q = t.query(p, R);
      p -= q.d_m * q.normal_W;
    }
    const WallQuery q = t.query(p, R, nullptr, opt);
    if (std::abs(q.d_m) > 1e-12) continue;
    ++on_wall;
    EXPECT_LE(q.gradient.norm(), kAlpha * 1e-12);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = h;
      const double fd = (t.query(p + e, R, nullptr, opt).value - t.query(p - e, R, nullptr, opt).value) / (2 * h);
      EXPECT_LE(std::abs(fd - q.gradient[k]), kAlpha * h) << p.transpose();
    }
  }
  EXPECT_GT(on_wall, 250);
}

TEST(Query, GaussNewtonHessianIsPositiveSemidefinite) {
  const Tree t = Tree::build(s_bend());
  QueryOptions opt;
  opt.alpha = kAlpha;
  opt.hessian = HessianForm::gauss_newton;
  std::mt19937 rng(4);
  int outside = 0;
  for (const auto& p : points_near_wall(t, rng, 200, 0.0005, 0.004)) {
    const WallQuery q = t.query(p, 0.0, nullptr, opt);
    if (q.inside) continue;  // drawn beside one stretch, inside another
    ++outside;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(q.hessian);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * kAlpha);
    EXPECT_NEAR(es.eigenvalues().maxCoeff(), kAlpha, 1e-9 * kAlpha);
  }
  EXPECT_GT(outside, 150);
}

TEST(Query, ConcurrentQueriesMatchSerialOnes) {
  // the tree has no mutable state: two threads querying at once get the serial answers
  const Tree t = Tree::build(testing::random_tree_def(51, 12));
  std::mt19937 rng(51);
  const auto pts = points_near_wall(t, rng, 4000, -0.003, 0.003);
  std::vector<double> serial(pts.size()), par(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) serial[i] = t.query(pts[i], 0.0005).d_m;
  auto work = [&](size_t first) {
    for (size_t i = first; i < pts.size(); i += 2) par[i] = t.query(pts[i], 0.0005).d_m;
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(serial, par);
}

TEST(Query, PaperHessianIsTheFrozenFootPointOneAndDiffersFromFd) {
  // negative control: eq. 6 differs from the finite difference of eq. 5 along the tangent,
  // so the finite-difference test above can fail
  const Tree t = Tree::build(s_bend());
  QueryOptions opt;
  opt.alpha = kAlpha;
  opt.hessian = HessianForm::paper_eq6;
  const CurvePoint cp = t.vessel(0).line.eval(0.04);
  const Eigen::Vector3d n = cp.dc.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d p = cp.c + (cp.r + 0.001) * n;
  const FdResult r = fd_check(t, p, 0.0, opt, 1e-6);
  ASSERT_TRUE(r.checked);
  EXPECT_GT(r.hess_err, 100 * r.hess_tol);
  // and eq. 6 itself: alpha d/|p-q| I - alpha (R - r) (p-q)(p-q)^T / |p-q|^3
  const WallQuery q = t.query(p, 0.0, nullptr, opt);
  const Eigen::Vector3d e = p - q.q_W;
  const double rho = e.norm();
  const Eigen::Matrix3d eq6 =
      kAlpha * q.d_m / rho * Eigen::Matrix3d::Identity() - kAlpha * (0.0 - q.r_m) * e * e.transpose() / (rho * rho * rho);
  EXPECT_LT((q.hessian - eq6).norm(), 1e-9 * eq6.norm());
}

TEST(Query, NearestPointMatchesBruteForceOnRandomCurvedTrees) {
  int compared = 0;
  for (unsigned seed = 20; seed < 26; ++seed) {
    const Tree t = Tree::build(testing::random_tree_def(seed, 8));
    std::mt19937 rng(seed);
    auto pts = points_around(t, rng, 150);
    auto near = points_near_wall(t, rng, 150, -0.003, 0.003);
    pts.insert(pts.end(), near.begin(), near.end());
    constexpr int kSamples = 6000;
    for (const auto& p : pts) {
      // brute force: g = |p - c(s)| - r(s) on kSamples uniform s per vessel
      double best = INFINITY, best_g2 = 0;
      int best_v = -1;
      for (int v = 0; v < t.size(); ++v) {
        const Centreline& line = t.vessel(v).line;
        const double ds = line.s_end() / kSamples;
        double prev2 = NAN, prev1 = NAN;
        for (int i = 0; i <= kSamples; ++i) {
          const double s = line.s_end() * i / kSamples;
          const double g = (p - line.position(s)).norm() - line.radius(s);
          if (g < best) {
            best = g;
            best_v = v;
            best_g2 = 0;
          }
          // curvature of the sampled g next to the current best, for the sampling error bound
          if (i >= 2 && std::abs(prev1 - best) < 1e-300 && best_v == v)
            best_g2 = std::max(best_g2, std::abs(prev2 - 2 * prev1 + g) / (ds * ds));
          prev2 = prev1;
          prev1 = g;
        }
        (void)ds;
      }
      const WallQuery q = t.query(p, 0.0);
      // the nearest sample is within ds/2 of the minimiser: its g exceeds the minimum by at
      // most g'' (ds/2)^2 / 2; allow 4x that (g'' varies across the stencil)
      const double ds_max = [&] {
        double m = 0;
        for (int v = 0; v < t.size(); ++v) m = std::max(m, t.vessel(v).line.s_end() / kSamples);
        return m;
      }();
      const double tol = 4.0 * best_g2 * ds_max * ds_max / 8.0 + 1e-12;
      EXPECT_LE(q.d_m, best + 1e-12) << "query worse than a sample at " << p.transpose();
      EXPECT_GE(q.d_m, best - tol) << "query better than the bound at " << p.transpose();
      ++compared;
    }
  }
  EXPECT_EQ(compared, 6 * 300);
}

TEST(Query, UnionPointInsideAnyTubeHasZeroPotential) {
  TreeDef def = testing::random_tree_def(31, 8);
  def.wall_alpha = kAlpha;
  const Tree t = Tree::build(def);
  // one-vessel trees give each tube's own distance
  std::vector<Tree> singles;
  for (const VesselDef& v : def.vessels) {
    TreeDef one;
    one.vessels.push_back(v);
    one.vessels.back().parent.clear();
    one.wall_alpha = kAlpha;
    singles.push_back(Tree::build(one));
  }
  std::mt19937 rng(31);
  auto pts = points_near_wall(t, rng, 3000, -0.004, 0.002);
  int inside_some = 0, outside_all = 0;
  const double R = 0.0005;
  for (const auto& p : pts) {
    double dmin = INFINITY;
    for (const Tree& s : singles) dmin = std::min(dmin, s.query(p, R).d_m);
    const WallQuery q = t.query(p, R);
    EXPECT_NEAR(q.d_m, dmin, 1e-14);
    if (dmin <= 0) {
      ++inside_some;
      EXPECT_TRUE(q.inside);
      EXPECT_EQ(q.value, 0.0);
      EXPECT_EQ(q.gradient.norm(), 0.0);
      EXPECT_EQ(q.hessian.norm(), 0.0);
    } else {
      ++outside_all;
      EXPECT_NEAR(q.value, 0.5 * kAlpha * dmin * dmin, 1e-12 * kAlpha * dmin * dmin);
    }
  }
  EXPECT_GT(inside_some, 500);
  EXPECT_GT(outside_all, 500);
}

TEST(Query, YTubeBranchPointInsideOnlyTheBranchIsFree) {
  const Tree t = Tree::build(y_tube());
  // 40 mm up the right branch, on its axis: 20 mm outside the trunk's capped tube
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d p(0.04 * std::sin(a), 0, 0.06 + 0.04 * std::cos(a));
  const WallQuery q = t.query(p, 0.001);
  EXPECT_EQ(q.vessel, 2);
  EXPECT_TRUE(q.inside);
  EXPECT_NEAR(q.d_m, -0.009, 1e-12);
  EXPECT_EQ(q.value, 0.0);
}

TEST(Query, StraightTubeDistanceAndCap) {
  TreeDef def;
  def.vessels.push_back(straight("tube", {0, 0, 0}, {0.1, 0, 0}, 0.005, 0.005));
  def.wall_alpha = kAlpha;
  const Tree t = Tree::build(def);
  // side wall: d = rho + R - r
  WallQuery q = t.query({0.03, 0.006, 0.002}, 0.001);
  EXPECT_NEAR(q.d_m, std::hypot(0.006, 0.002) + 0.001 - 0.005, 1e-15);
  EXPECT_NEAR(q.s_m, 0.03, 1e-13);
  EXPECT_FALSE(q.at_cap);
  EXPECT_NEAR(q.value, 0.5 * kAlpha * q.d_m * q.d_m, 1e-18);
  EXPECT_LT((q.gradient - kAlpha * q.d_m * Eigen::Vector3d(0, 0.006, 0.002).normalized()).norm(), 1e-14 * kAlpha * q.d_m);
  // beyond the end: hemispherical cap about c(L)
  q = t.query({0.104, 0.003, 0.0}, 0.0);
  EXPECT_TRUE(q.at_cap);
  EXPECT_EQ(q.s_m, 0.1);
  EXPECT_NEAR(q.d_m, 0.005 - 0.005, 1e-15);
  q = t.query({-0.006, 0.0, 0.0}, 0.0);
  EXPECT_TRUE(q.at_cap);
  EXPECT_NEAR(q.d_m, 0.001, 1e-15);
  EXPECT_LT((q.normal_W - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
}

TEST(Query, ConstantCurvatureTubeMatchesTorusDistance) {
  // a 3/4 circle of radius 50 mm through 37 points; the torus distance is exact up to the
  // spline's deviation from the circle, measured by dense sampling
  TreeDef def;
  VesselDef v;
  v.name = "torus";
  const double rc = 0.05, r = 0.006;
  for (int i = 0; i < 37; ++i) {
    const double th = 1.5 * std::numbers::pi * i / 36;
    v.points_m.emplace_back(rc * std::cos(th), rc * std::sin(th), 0);
    v.radii_m.push_back(r);
  }
  def.vessels.push_back(v);
  const Tree t = Tree::build(def);
  double dev = 0;
  for (int i = 0; i <= 20000; ++i)
    dev = std::max(dev, std::abs(t.vessel(0).line.position(t.vessel(0).line.s_end() * i / 20000).norm() - rc));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const double th = (0.05 + 1.4 * u(rng)) * std::numbers::pi;  // keep clear of the caps
    const double rad = rc + (2 * u(rng) - 1) * 0.015, z = (2 * u(rng) - 1) * 0.01;
    const Eigen::Vector3d p(rad * std::cos(th), rad * std::sin(th), z);
    const double exact = std::hypot(rad - rc, z) - r;
    EXPECT_NEAR(t.query(p, 0.0).d_m, exact, dev + 1e-12);
  }
}

TEST(Query, EquidistantSurfaceIsContinuousAndDeterministic) {
  const Tree t = Tree::build(y_tube());
  // the plane x = 0 above the junction is equidistant from the two branches
  for (double z : {0.09, 0.1, 0.12}) {
    const Eigen::Vector3d p(0, 0.001, z);
    const WallQuery q0 = t.query(p, 0.0);
    ASSERT_FALSE(q0.inside);
    const WallQuery ql = t.query(p + Eigen::Vector3d(-1e-7, 0, 0), 0.0);
    const WallQuery qr = t.query(p + Eigen::Vector3d(1e-7, 0, 0), 0.0);
    EXPECT_EQ(ql.vessel, 1);
    EXPECT_EQ(qr.vessel, 2);
    // continuity: P changes by at most |grad| |dx| across the kink
    const double lip = std::max(ql.gradient.norm(), qr.gradient.norm()) * 1e-7 * 1.01;
    EXPECT_LE(std::abs(ql.value - q0.value), lip);
    EXPECT_LE(std::abs(qr.value - q0.value), lip);
    // on the surface: the rule picks by (g, vessel, s), the same answer with any hint
    for (int hv : {0, 1, 2}) {
      const Hint h{hv, 0.03};
      const WallQuery qh = t.query(p, 0.0, &h);
      EXPECT_EQ(qh.vessel, q0.vessel);
      EXPECT_EQ(qh.s_m, q0.s_m);
      EXPECT_EQ(qh.d_m, q0.d_m);
    }
  }
}

TEST(Query, HintGivesBitIdenticalResults) {
  const Tree t = Tree::build(testing::random_tree_def(41, 10));
  std::mt19937 rng(41);
  auto pts = points_near_wall(t, rng, 500, -0.003, 0.003);
  Hint hint;
  for (const auto& p : pts) {
    const WallQuery a = t.query(p, 0.0005);
    const WallQuery b = t.query(p, 0.0005, &hint);
    EXPECT_EQ(a.vessel, b.vessel);
    EXPECT_EQ(a.s_m, b.s_m);
    EXPECT_EQ(a.d_m, b.d_m);
    EXPECT_EQ(a.hessian, b.hessian);
    hint = b.hint();  // a stale hint from the previous, unrelated point
  }
  // a bogus hint is ignored safely
  const Hint bad{99, 1e9};
  EXPECT_EQ(t.query(pts[0], 0.0, &bad).d_m, t.query(pts[0], 0.0).d_m);
}

TEST(Query, NonFinitePointIsReportedNotCrashed) {
  const Tree t = Tree::build(y_tube());
  const WallQuery q = t.query(Eigen::Vector3d(NAN, 0, 0), 0.001);
  EXPECT_EQ(q.vessel, -1);
  EXPECT_FALSE(q.inside);
  EXPECT_EQ(q.value, 0.0);
  EXPECT_EQ(q.gradient.norm(), 0.0);
  EXPECT_EQ(t.distance(Eigen::Vector3d(0, INFINITY, 0), 0.0), INFINITY);
}

TEST(Query, NoNaNOnTheCentreline) {
  TreeDef def;
  def.vessels.push_back(straight("tube", {0, 0, 0}, {0.1, 0, 0}, 0.002, 0.002));
  const Tree t = Tree::build(def);
  // catheter thicker than the vessel: on the axis d > 0 with an undefined direction
  const WallQuery q = t.query({0.05, 0, 0}, 0.003);
  EXPECT_NEAR(q.d_m, 0.001, 1e-15);
  EXPECT_TRUE(q.gradient.allFinite());
  EXPECT_TRUE(q.hessian.allFinite());
  EXPECT_NEAR(q.normal_W.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace cathlab::vessel
