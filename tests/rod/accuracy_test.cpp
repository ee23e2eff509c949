// accuracy against the exact solutions in tests/data/accuracy and closed forms:
// tip-force elastica, pure-bending roll-up (and the paper variant's failure), Euler column
// buckling and a post-buckled point, pure twist, twisted + bent helix. Orders are measured from
// errors at n, 2n, 4n and printed; tolerances follow from the data and the measured orders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "cathlab/rod/solver.hpp"
#include "scenes.hpp"

namespace cathlab::rod {
namespace {

constexpr double kPi = std::numbers::pi;
// EA L^2/EI = 1e8: the extensible answer is within ~k * 1e-8 L of the inextensible table,
// well below the discretisation errors measured here
constexpr double kSlender = 1e8;

const std::vector<double>& row_of(const std::vector<std::vector<double>>& rows, int col, double value) {
  for (const auto& r : rows)
    if (std::abs(r[col] - value) < 1e-6) return r;
  static const std::vector<double> none;
  return none;
}

struct TipResult {
  bool converged;
  Vec3 tip;
  double rot_z;
};

TipResult tip_force(Variant v, int n, double k) {
  RodModel m = test::straight_rod(n, v, 1.0, 1.0, kSlender);
  RodData d;
  make_data(m, d);
  d.force.back() = Vec3(0, -k, 0);
  const Status st = solve(m, d, SolverSettings{});
  return {st.converged, d.pos.back(), d.spin.back().z()};
}

double order(double e1, double e2) { return std::log2(e1 / e2); }

TEST(Accuracy, TipForceElastica) {
  const auto rows = test::read_csv("cantilever_tip_force.csv");
  ASSERT_FALSE(rows.empty());
  std::printf("tip force: variant k | err(8) err(16) err(32) | order\n");
  for (double k : {1.0, 2.0, 5.0, 10.0}) {
    const auto& r = row_of(rows, 0, k);
    ASSERT_FALSE(r.empty());
    const Vec3 exact(r[5], -r[2], 0.0);
    for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
      double e[3];
      for (int j = 0; j < 3; ++j) {
        const TipResult t = tip_force(v, 8 << j, k);
        ASSERT_TRUE(t.converged) << variant_name(v) << " k=" << k;
        e[j] = (t.tip - exact).norm();
        if (j == 2) {
          EXPECT_NEAR(-t.rot_z, r[3], 20.0 * e[j] + 1e-6) << "tip rotation";
        }
      }
      const double p = order(e[1], e[2]);
      std::printf("tip force: %-8s %4.0f | %.3e %.3e %.3e | %.2f\n", variant_name(v), k, e[0], e[1], e[2], p);
      // all three variants with eq. 16's coupled stiffness converge at second order here
      EXPECT_GT(p, 1.8) << variant_name(v) << " k=" << k;
      EXPECT_LT(p, 2.3) << variant_name(v) << " k=" << k;
      if (v == Variant::midpoint) {
        EXPECT_LT(e[2], 1e-3) << "k=" << k;  // the bar for the best variant, L = 1
      }
    }
  }
}

struct RollUp {
  Status st;
  RodData d;
  RodModel m;
};

RollUp roll_up(Variant v, int n, double theta) {
  RollUp r;
  r.m = test::straight_rod(n, v, 1.0, 1.0, kSlender);
  make_data(r.m, r.d);
  r.d.torque.back() = Vec3(0, 0, theta);  // M L / EI = theta
  SolverSettings s;
  s.tolerance = 1e-12;
  r.st = solve(r.m, r.d, s);
  return r;
}

TEST(Accuracy, RollUpRotationsExactAndTipSecondOrder) {
  const auto rows = test::read_csv("cantilever_tip_moment.csv");
  ASSERT_FALSE(rows.empty());
  for (Variant v : {Variant::leftlog, Variant::midpoint}) {
    for (double theta : {kPi / 2, kPi, 1.5 * kPi, 2 * kPi}) {
      const auto& row = row_of(rows, 1, theta);
      ASSERT_FALSE(row.empty());
      const Vec3 exact(row[2], row[3], 0.0);
      double e[3];
      for (int j = 0; j < 3; ++j) {
        const int n = 8 << j;
        const RollUp r = roll_up(v, n, theta);
        ASSERT_TRUE(r.st.converged) << variant_name(v) << " theta=" << theta << " n=" << n;
        // the moment is uniform: every element turns by exactly theta/n (log-map strain)
        for (int i = 0; i <= n; ++i) {
          EXPECT_NEAR(r.d.spin[i].z(), theta * i / n, 1e-9) << variant_name(v) << " node " << i;
          EXPECT_NEAR(logmap(r.d.rot[i] * expmap(Vec3(0, 0, -theta * i / n))).norm(), 0.0, 1e-9);
        }
        e[j] = (r.d.pos.back() - exact).norm();
      }
      std::printf("roll-up:   %-8s %.3f | %.3e %.3e %.3e | %.2f\n", variant_name(v), theta, e[0], e[1], e[2],
                  order(e[1], e[2]));
      if (theta < 2 * kPi - 1e-9) {
        EXPECT_GT(order(e[1], e[2]), 1.9);
        EXPECT_LT(order(e[1], e[2]), 2.1);
      } else {
        // a regular polygon of unit sides closes like the circle does
        EXPECT_LT(e[2], 1e-9);
      }
    }
  }
}

TEST(Accuracy, PaperVariantOverRotatesAndLosesRollUpEquilibrium) {
  // eq. 14's strain is the skew part of M_i^T M_{i+1} - I, i.e. sin of the element angle d, so a
  // uniform moment gives (EI/l) sin d cos d = M: d = asin(2 theta / n) / 2 > theta / n (over-
  // rotation), and no equilibrium at all once 2 theta / n > 1
  for (const auto& [n, theta] : {std::pair{32, kPi / 2}, std::pair{32, kPi}, std::pair{16, 1.5 * kPi}}) {
    const RollUp r = roll_up(Variant::paper, n, theta);
    ASSERT_TRUE(r.st.converged) << n << " " << theta;
    const double predicted = 0.5 * n * std::asin(2.0 * theta / n);
    EXPECT_NEAR(r.d.spin.back().z(), predicted, 1e-9 * predicted);
    EXPECT_GT(r.d.spin.back().z() - theta, 1e-3) << "over-rotation";
  }
  // theta = 2 pi on 8 elements: 2 theta / n = 1.57 > 1, the paper's element cannot carry it
  const RollUp r = roll_up(Variant::paper, 8, 2 * kPi);
  EXPECT_FALSE(r.st.converged);
  EXPECT_LT(r.st.load_factor, 1.0 / (2 * kPi / 8 * 2) + 1e-9);  // stops before 2 theta lf / n = 1
  EXPECT_TRUE(std::isfinite(r.st.residual));
  // the log-map variants solve the same case (rotations exact)
  const RollUp ok = roll_up(Variant::midpoint, 8, 2 * kPi);
  ASSERT_TRUE(ok.st.converged);
  EXPECT_NEAR(ok.d.spin.back().z(), 2 * kPi, 1e-9);
}

// axially compressed straight column: the Hessian at the (straight) equilibrium stops being
// positive definite at the discrete buckling load; bisection on P
double buckling_load(Variant v, int n) {
  RodModel m = test::straight_rod(n, v, 1.0, 1.0, kSlender);
  auto stable = [&](double p) {
    RodData d;
    make_data(m, d);
    d.force.back() = Vec3(-p, 0, 0);
    SolverSettings s;
    s.relax_positions = false;
    const Status st = newton(m, d, s, 1.0);
    if (!st.converged) return false;
    assemble(m, d, 1.0, true);
    return d.hess.factor(1, m.nnode() - 1, 0.0);
  };
  double lo = 0.5 * kPi * kPi / 4, hi = 2.0 * kPi * kPi / 4;
  for (int k = 0; k < 50; ++k) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Accuracy, EulerColumnBucklingLoad) {
  const double pcr = kPi * kPi / 4.0;  // EI = L = 1
  std::printf("buckling:  variant | P(8)/Pcr-1 P(16)/Pcr-1 P(32)/Pcr-1 | order\n");
  for (Variant v : {Variant::paper, Variant::leftlog, Variant::midpoint}) {
    double e[3];
    for (int j = 0; j < 3; ++j) e[j] = buckling_load(v, 8 << j) / pcr - 1.0;
    std::printf("buckling:  %-8s | %+.3e %+.3e %+.3e | %.2f\n", variant_name(v), e[0], e[1], e[2],
                order(std::abs(e[1]), std::abs(e[2])));
    EXPECT_LT(std::abs(e[1]), 5e-3) << variant_name(v) << " at 16 elements";  // the 0.5%
    EXPECT_LT(std::abs(e[2]), std::abs(e[1])) << "converges";
  }
}

TEST(Accuracy, EulerColumnByPerturbationAndContinuation) {
  // a lateral imperfection Q = 1e-6 P at the tip and load stepping from 0: below P_cr the tip
  // stays (nearly) straight, just above it the column takes the post-buckled branch. The table's
  // 20 deg point is at P/P_cr = 1.01539687; near the bifurcation P/P_cr = 1 + theta^2/8, so the
  // 32-element P_cr error (+2.0e-4, measured above) moves theta by ~ 4 * 2e-4 / theta = 0.13 deg
  const double pcr = kPi * kPi / 4.0;
  const int n = 32;
  auto tip_angle = [&](double ratio) {
    RodModel m = test::straight_rod(n, Variant::midpoint, 1.0, 1.0, kSlender);
    RodData d;
    make_data(m, d);
    const double p = ratio * pcr;
    d.force.back() = Vec3(-p, 1e-6 * p, 0);
    SolverSettings s;
    s.load_steps = 20;
    const Status st = solve(m, d, s);
    EXPECT_TRUE(st.converged) << ratio;
    return std::abs(d.spin.back().z());
  };
  EXPECT_LT(tip_angle(0.98), 1e-3);  // pre-buckling: the imperfection alone, amplified ~50x
  const double th = tip_angle(1.01539687);
  std::printf("continuation: midpoint n=32, Q = 1e-6 P: tip angle %.3f deg at P/Pcr = 1.0154 (table 20)\n",
              th * 180.0 / kPi);
  EXPECT_NEAR(th * 180.0 / kPi, 20.0, 0.5);
}

TEST(Accuracy, EulerColumnPostBuckledPoint) {
  // 100 deg tip rotation row: P/Pcr = 1.51838879, lateral w/L = 0.79153950, axial u/L = 0.65101070
  const auto rows = test::read_csv("euler_column_postbuckling.csv");
  const auto& row = row_of(rows, 0, 100.0);
  ASSERT_FALSE(row.empty());
  const double pcr = kPi * kPi / 4.0;
  for (Variant v : {Variant::leftlog, Variant::midpoint}) {
    double e[2];
    for (int j = 0; j < 2; ++j) {
      const int n = 16 << j;
      RodModel m = test::straight_rod(n, v, 1.0, 1.0, kSlender);
      RodData d;
      make_data(m, d);
      // perturbation: start on a circular arc with the tabulated tip angle, then Newton on the
      // full load (the straight state is a saddle there; the line search walks off it)
      const double th = row[1];
      for (int i = 0; i <= n; ++i) {
        const double phi = th * i / n;
        d.pos[i] = Vec3(std::sin(phi) / th, (1.0 - std::cos(phi)) / th, 0.0);
        d.rot[i] = expmap(Vec3(0, 0, phi));
      }
      d.force.back() = Vec3(-row[2] * pcr, 0, 0);
      const Status st = newton(m, d, SolverSettings{}, 1.0);
      ASSERT_TRUE(st.converged) << variant_name(v);
      const double w = std::abs(d.pos.back().y()), u = 1.0 - d.pos.back().x();
      const double tip = logmap(d.rot.back()).norm();
      e[j] = std::hypot(w - row[4], u - row[5]);
      EXPECT_NEAR(tip, th, 40.0 * e[j] + 1e-6) << "tip rotation";
    }
    std::printf("postbuckl: %-8s 100deg | err(16) %.3e err(32) %.3e | %.2f\n", variant_name(v), e[0], e[1],
                order(e[0], e[1]));
    if (v == Variant::midpoint) {
      EXPECT_LT(e[1], 1e-3);  // the bar for the best variant
    }
    EXPECT_GT(order(e[0], e[1]), 1.7);
  }
}

TEST(Accuracy, PureTwistIsExactForLogVariants) {
  const double gj = 1.0 / 1.3;  // section_for: G = E/2.6, J = 2I -> GJ = EI/1.3
  for (Variant v : {Variant::leftlog, Variant::midpoint}) {
    for (double phi : {1e-3, 0.5, 2.0}) {
      RodModel m = test::straight_rod(10, v, 1.0, 1.0, kSlender);
      ASSERT_NEAR(m.elem[0].gj, gj, 1e-12);
      RodData d;
      make_data(m, d);
      d.torque.back() = Vec3(phi * gj, 0, 0);  // T L / GJ = phi
      SolverSettings s;
      s.tolerance = 1e-13;
      const Status st = solve(m, d, s);
      ASSERT_TRUE(st.converged);
      EXPECT_NEAR(d.spin.back().x(), phi, 1e-9 * phi) << variant_name(v);
      EXPECT_NEAR(st.elastic_energy, 0.5 * gj * phi * phi, 1e-9 * 0.5 * gj * phi * phi);
      EXPECT_LT(d.pos.back().tail<2>().norm(), 1e-12);
    }
  }
  // the paper's sin strain: d = asin(2 T l / GJ) / 2 per element, not T l / GJ
  RodModel m = test::straight_rod(10, Variant::paper, 1.0, 1.0, kSlender);
  RodData d;
  make_data(m, d);
  const double phi = 0.5;
  d.torque.back() = Vec3(phi * gj, 0, 0);
  SolverSettings s;
  s.tolerance = 1e-13;
  ASSERT_TRUE(solve(m, d, s).converged);
  const double predicted = 0.5 * 10 * std::asin(2.0 * phi / 10);
  EXPECT_NEAR(d.spin.back().x(), predicted, 1e-9 * predicted);
  EXPECT_GT(d.spin.back().x() - phi, 1e-4);
}

TEST(Accuracy, TwistedAndBentHelixMatchesEnergyAndShape) {
  // dead end moment with twist and bending parts. Kirchhoff, isotropic: the moment is uniform in
  // the world, the tangent precesses about it at |M|/EI, twist stays M_x/GJ:
  //   E = L (Mx^2/(2 GJ) + (|M|^2 - Mx^2)/(2 EI)),
  //   p(L) = L (k.e1) k + sin(wL)/w (e1 - (k.e1) k) + (1 - cos wL)/w k x e1, w = |M|/EI
  const double ei = 1.0, gj = 1.0 / 1.3;
  const Vec3 mo(1.2, 0.0, 2.0);
  const double w = mo.norm() / ei;
  const Vec3 k = mo.normalized(), e1(1, 0, 0);
  const Vec3 tip = k.dot(e1) * k + std::sin(w) / w * (e1 - k.dot(e1) * k) + (1 - std::cos(w)) / w * k.cross(e1);
  const double energy = mo.x() * mo.x() / (2 * gj) + (mo.squaredNorm() - mo.x() * mo.x()) / (2 * ei);
  for (Variant v : {Variant::leftlog, Variant::midpoint}) {
    double ep[3], ee[3];
    for (int j = 0; j < 3; ++j) {
      const int n = 8 << j;
      RodModel m = test::straight_rod(n, v, 1.0, ei, kSlender);
      RodData d;
      make_data(m, d);
      d.torque.back() = mo;
      SolverSettings s;
      s.load_steps = 4;
      const Status st = solve(m, d, s);
      ASSERT_TRUE(st.converged) << variant_name(v) << " n=" << n;
      ep[j] = (d.pos.back() - tip).norm();
      ee[j] = std::abs(st.elastic_energy - energy) / energy;
    }
    std::printf("helix:     %-8s | tip %.2e %.2e %.2e (%.2f) | energy %.2e %.2e %.2e (%.2f)\n", variant_name(v), ep[0],
                ep[1], ep[2], order(ep[1], ep[2]), ee[0], ee[1], ee[2], order(ee[1], ee[2]));
    EXPECT_GT(order(ep[1], ep[2]), 1.8);
    EXPECT_LT(ep[2], 1e-3);
    EXPECT_LT(ee[2], 1e-3);
  }
}

}  // namespace
}  // namespace cathlab::rod
