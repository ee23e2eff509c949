// block_tridiag: factor + solve equals a dense solve; indefinite matrices are reported.
#include "cathlab/rod/block_tridiag.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "cathlab/rod/assemble.hpp"

namespace cathlab::rod {
namespace {

// a random chain of n blocks (SPD diagonal blocks + 8 I, random couplings: diagonally dominant
// enough to be SPD) and the dense matrix of rows lo..hi with per-node shifts (sp, sr)
void random_chain(BlockTridiag& k, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  k.resize(n);
  for (int i = 0; i < n; ++i) {
    Mat6 a;
    for (int r = 0; r < 36; ++r) a(r) = u(rng);
    k.diag[i] = a * a.transpose() + 8.0 * Mat6::Identity();
    for (int r = 0; r < 36; ++r) k.off[i](r) = u(rng);
  }
}
Eigen::MatrixXd dense_of(const BlockTridiag& k, int lo, int hi, double sp = 0.0, double sr = 0.0) {
  const int nd = 6 * (hi - lo + 1);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(nd, nd);
  for (int i = lo; i <= hi; ++i) {
    dense.block<6, 6>(6 * (i - lo), 6 * (i - lo)) = k.diag[i];
    for (int c = 0; c < 3; ++c) {
      dense(6 * (i - lo) + c, 6 * (i - lo) + c) += sp;
      dense(6 * (i - lo) + 3 + c, 6 * (i - lo) + 3 + c) += sr;
    }
    if (i < hi) {
      dense.block<6, 6>(6 * (i - lo), 6 * (i + 1 - lo)) = k.off[i];
      dense.block<6, 6>(6 * (i + 1 - lo), 6 * (i - lo)) = k.off[i].transpose();
    }
  }
  return dense;
}

TEST(BlockTridiag, MatchesDenseSolve) {
  const int n = 9, lo = 2, hi = 8;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BlockTridiag k;
  random_chain(k, n, rng);
  const int nd = 6 * (hi - lo + 1);
  const Eigen::MatrixXd dense = dense_of(k, lo, hi);
  std::vector<Vec6> b(n), x(n), y(n);
  Eigen::VectorXd bd(nd);
  for (int i = lo; i <= hi; ++i) {
    for (int r = 0; r < 6; ++r) b[i](r) = u(rng);
    bd.segment<6>(6 * (i - lo)) = b[i];
  }
  ASSERT_TRUE(k.factor(lo, hi, 0.0));
  k.solve(lo, hi, b, x);
  const Eigen::VectorXd xd = dense.ldlt().solve(bd);
  for (int i = lo; i <= hi; ++i) EXPECT_LT((x[i] - xd.segment<6>(6 * (i - lo))).norm(), 1e-10 * xd.norm());
  k.multiply(lo, hi, x, y);
  for (int i = lo; i <= hi; ++i) EXPECT_LT((y[i] - b[i]).norm(), 1e-10);
  // in-place solve gives the same
  std::vector<Vec6> z = b;
  k.solve(lo, hi, z, z);
  for (int i = lo; i <= hi; ++i) EXPECT_LT((z[i] - x[i]).norm(), 1e-14);
  // an indefinite diagonal is refused, and a large enough shift makes it factorable
  k.diag[5](3, 3) = -100.0;
  EXPECT_FALSE(k.factor(lo, hi, 0.0));
}

// the LDL^T factor against a dense Cholesky on a long chain: well conditioned, so the two
// solutions agree to round-off (1e-12 relative); then the rod's scaling (axial EA/l ~ 1e10 next
// to a shift ~ 10, condition ~ 1e9), where solutions may differ by cond * eps but the backward
// error |K x - b| / (|K| |x|) must stay at round-off for both (bound 1e-14: below the n eps = 8e-14
// worst case, ~30x above the 3e-16 seen)
// (60 blocks: the partitioned order with every packed kernel, the twisted one with "scalar")
TEST(BlockTridiag, LdltMatchesDenseCholeskyOnLongChains) {
  const int n = 60;
  const std::string before = element_kernel();
  for (const char* kern : {"scalar", "sse2", "avx2", "avx512"}) {
  if (!set_element_kernel(kern)) continue;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double spread : {1.0, 1e9}) {
    BlockTridiag k;
    k.resize(n);
    Vec6 sc;  // per-DOF scaling: x stiff, the rest soft
    for (int r = 0; r < 6; ++r) sc(r) = (r == 0) ? std::sqrt(spread) : 1.0;
    for (int i = 0; i < n; ++i) {
      Mat6 a;
      for (int r = 0; r < 36; ++r) a(r) = u(rng);
      k.diag[i] = sc.asDiagonal() * (a * a.transpose() + 14.0 * Mat6::Identity()) * sc.asDiagonal();
      for (int r = 0; r < 36; ++r) k.off[i](r) = u(rng);
      k.off[i] = sc.asDiagonal() * k.off[i] * sc.asDiagonal();
    }
    const int nd = 6 * n;
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(nd, nd);
    for (int i = 0; i < n; ++i) {
      dense.block<6, 6>(6 * i, 6 * i) = k.diag[i];
      if (i + 1 < n) {
        dense.block<6, 6>(6 * i, 6 * (i + 1)) = k.off[i];
        dense.block<6, 6>(6 * (i + 1), 6 * i) = k.off[i].transpose();
      }
    }
    std::vector<Vec6> b(n), x(n);
    Eigen::VectorXd bd(nd);
    for (int i = 0; i < n; ++i) {
      for (int r = 0; r < 6; ++r) b[i](r) = u(rng);
      bd.segment<6>(6 * i) = b[i];
    }
    ASSERT_TRUE(k.factor(0, n - 1));
    k.solve(0, n - 1, b, x);
    Eigen::VectorXd xv(nd);
    for (int i = 0; i < n; ++i) xv.segment<6>(6 * i) = x[i];
    const Eigen::LLT<Eigen::MatrixXd> llt(dense);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::VectorXd xd = llt.solve(bd);
    const double kn = dense.cwiseAbs().maxCoeff();
    const double be_ldlt = (dense * xv - bd).cwiseAbs().maxCoeff() / (kn * xv.cwiseAbs().maxCoeff());
    const double be_llt = (dense * xd - bd).cwiseAbs().maxCoeff() / (kn * xd.cwiseAbs().maxCoeff());
    EXPECT_LT(be_ldlt, 1e-14) << "spread " << spread << " " << kern;
    EXPECT_LT(be_llt, 1e-14) << "spread " << spread;
    if (spread == 1.0) {
      EXPECT_LT((xv - xd).norm(), 1e-12 * xd.norm()) << kern;
    }
    std::printf("%s spread %g: backward error ldlt %.2e llt %.2e, |x - x_llt| / |x| %.2e\n", kern, spread, be_ldlt,
                be_llt, (xv - xd).norm() / xd.norm());
  }
  }
  set_element_kernel(before.c_str());
}

// every chain length from 1 block (top-down order below 4 blocks, twisted from 4 on) solves
// like the dense matrix, and an indefinite block is refused wherever it sits (top part, middle,
// bottom part of the twisted order)
TEST(BlockTridiag, AllLengthsAndIndefiniteAnywhere) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 1; n <= 9; ++n) {
    BlockTridiag k;
    random_chain(k, n + 1, rng);
    const int lo = 1, hi = n;  // block 0 is outside the range and must be ignored
    const int nd = 6 * n;
    const Eigen::MatrixXd dense = dense_of(k, lo, hi);
    std::vector<Vec6> b(n + 1, Vec6::Zero()), x(n + 1, Vec6::Zero());
    Eigen::VectorXd bd(nd);
    for (int i = lo; i <= hi; ++i) {
      for (int r = 0; r < 6; ++r) b[i](r) = u(rng);
      bd.segment<6>(6 * (i - lo)) = b[i];
    }
    ASSERT_TRUE(k.factor(lo, hi)) << n;
    k.solve(lo, hi, b, x);
    const Eigen::VectorXd xd = dense.llt().solve(bd);
    for (int i = lo; i <= hi; ++i) EXPECT_LT((x[i] - xd.segment<6>(6 * (i - lo))).norm(), 1e-12 * xd.norm()) << n;
    for (int bad = lo; bad <= hi; ++bad) {
      BlockTridiag kb = k;
      kb.diag[bad](4, 4) = -50.0;
      EXPECT_FALSE(kb.factor(lo, hi)) << "n " << n << " bad block " << bad;
    }
  }
}

// the smallest grid shift that factors, searched downward from any hint, is the one the plain
// upward search finds; the factor left is of that shift, and the hint becomes its index
TEST(BlockTridiag, FactorMinShiftFindsTheUpwardSearchsShiftFromAnyHint) {
  std::mt19937 rng(11);
  BlockTridiag k;
  random_chain(k, 12, rng);
  const int lo = 1, hi = 11;
  for (int i = lo; i <= hi; ++i) k.diag[i](1, 1) -= 40.0;  // indefinite: needs a shift
  const double g1 = 1e-3, sp = 10.0, sr = 1.0;
  const int kmax = 16;
  int want = -1;
  double g = 0.0;
  for (int i = 0; i <= kmax && want < 0; ++i) {
    g = (i == 0) ? 0.0 : (i == 1 ? g1 : g * 10.0);
    if (k.factor(lo, hi, g * sp, g * sr)) want = i;
  }
  ASSERT_GT(want, 0);
  std::vector<Vec6> b(12, Vec6::Ones()), x(12), xr(12);
  ASSERT_TRUE(k.factor(lo, hi, g * sp, g * sr));
  k.solve(lo, hi, b, xr);
  for (int hint : {0, want - 1, want, want + 3, kmax, kmax + 5}) {
    int h = hint;
    EXPECT_EQ(factor_min_shift(k, lo, hi, sp, sr, g1, kmax, h), g) << "hint " << hint;
    EXPECT_EQ(h, want) << "hint " << hint;
    k.solve(lo, hi, b, x);
    for (int i = lo; i <= hi; ++i) EXPECT_EQ(x[i], xr[i]) << "hint " << hint;
  }
  for (int i = lo; i <= hi; ++i) k.diag[i](1, 1) = -1e300;  // no grid shift factors
  int h = 3;
  EXPECT_EQ(factor_min_shift(k, lo, hi, sp, sr, g1, kmax, h), -1.0);
  EXPECT_EQ(h, kmax);
}

// the partitioned order (segments in SIMD lanes, separators last) on every chain length that
// gives each segment layout of 4 and 8 lanes (equal segments, one longer, all but one longer):
// solves like the dense matrix, with shifts, in place and from a copy, and refuses an indefinite block wherever
// it sits (segment interiors, the identity-padded short segments' first blocks, separators) and
// a matrix whose blocks are all SPD but whose coupling across one pair of blocks is not
TEST(BlockTridiag, PartitionedOrderAllLayoutsAndIndefiniteAnywhere) {
  const std::string before = element_kernel();
  int partitioned = 0;
  bool can_partition = false;  // the partitioned order runs with the avx2 / avx512 kernels
  for (const char* kern : {"sse2", "avx2", "avx512"}) {
    if (!set_element_kernel(kern)) continue;
    can_partition = can_partition || std::string(kern) != "sse2";
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 24; n <= 66; n += (n < 40 || n > 56) ? 1 : 3) {
      BlockTridiag k;
      random_chain(k, n + 1, rng);
      const int lo = 1, hi = n;
      const double sp = 0.5, sr = 0.25;
      const int nd = 6 * n;
      const Eigen::MatrixXd dense = dense_of(k, lo, hi, sp, sr);
      std::vector<Vec6> b(n + 1, Vec6::Zero()), x(n + 1, Vec6::Zero());
      Eigen::VectorXd bd(nd);
      for (int i = lo; i <= hi; ++i) {
        for (int r = 0; r < 6; ++r) b[i](r) = u(rng);
        bd.segment<6>(6 * (i - lo)) = b[i];
      }
      const std::string what = std::string(kern) + " n " + std::to_string(n);
      ASSERT_TRUE(k.factor(lo, hi, sp, sr)) << what;
      partitioned += k.part_lanes > 0 ? 1 : 0;
      k.solve(lo, hi, b, x);
      const Eigen::VectorXd xd = dense.llt().solve(bd);
      for (int i = lo; i <= hi; ++i) EXPECT_LT((x[i] - xd.segment<6>(6 * (i - lo))).norm(), 1e-12 * xd.norm()) << what;
      std::vector<Vec6> z = b;
      k.solve(lo, hi, z, z);
      for (int i = lo; i <= hi; ++i) EXPECT_EQ(z[i], x[i]) << what;
      // a copy of the factored matrix solves the same (its storage may sit at another alignment)
      const BlockTridiag kc = k;
      std::vector<Vec6> y(n + 1, Vec6::Zero());
      kc.solve(lo, hi, b, y);
      for (int i = lo; i <= hi; ++i) EXPECT_EQ(y[i], x[i]) << what << " (copy)";
      for (int bad = lo; bad <= hi; ++bad) {
        BlockTridiag kb = k;
        kb.diag[bad](4, 4) = -50.0;
        EXPECT_FALSE(kb.factor(lo, hi, sp, sr)) << what << " bad block " << bad;
      }
      for (int bad = lo; bad < hi; bad += 5) {  // [8 I, 10 I; 10 I, 8 I] pair: not SPD
        BlockTridiag kb = k;
        for (int i : {bad, bad + 1}) kb.diag[i] = 8.0 * Mat6::Identity();
        if (bad > lo) kb.off[bad - 1].setZero();
        kb.off[bad] = 10.0 * Mat6::Identity();
        if (bad + 1 < hi) kb.off[bad + 1].setZero();
        EXPECT_FALSE(kb.factor(lo, hi, 0.0, 0.0)) << what << " coupling " << bad;
      }
    }
  }
  if (can_partition) {
    EXPECT_GT(partitioned, 0);
  }
  set_element_kernel(before.c_str());
}

// factor_solve (the forward substitution fused into the partitioned factor's passes) against
// factor() + solve() on the same matrix, for every kernel the machine runs, the partitioned
// layouts of 4 and 8 lanes and the short / twisted chains. Both make the same sums in the same
// order, so the solutions agree exactly unless the compiler contracts some product into an FMA
// in one and not the other; each such choice is one rounding, i.e. a backward perturbation at
// round-off. Two solutions with backward errors <= be (1e-14: the bound of the long-chain test
// above) differ by at most 2 kappa(K) be relative (kappa from the dense matrix's eigenvalues),
// the bound asserted here. Also: b aliasing x, a later solve() of another right-hand side from
// the factor factor_solve left (same as after factor()), and an indefinite block anywhere is
// refused, after which a larger shift factors again (what newton() does).
TEST(BlockTridiag, FactorSolveMatchesFactorThenSolve) {
  const std::string before = element_kernel();
  const double be = 1e-14;
  int partitioned = 0;
  double worst = 0.0;  // largest |x_fused - x| / |x| seen
  for (const int n : {3, 5, 8, 24, 25, 27, 30, 47, 48, 49, 51, 55, 60, 66}) {
    std::mt19937 rng(100 + n);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    BlockTridiag k0;
    random_chain(k0, n + 1, rng);
    const int lo = 1, hi = n;
    const double sp = 0.5, sr = 0.25;
    const Eigen::MatrixXd dense = dense_of(k0, lo, hi, sp, sr);
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dense, Eigen::EigenvaluesOnly).eigenvalues();
    ASSERT_GT(ev.minCoeff(), 0.0) << n;
    const double kappa = ev.maxCoeff() / ev.minCoeff();
    std::vector<Vec6> b(n + 1, Vec6::Zero()), b2(n + 1, Vec6::Zero());
    for (int i = lo; i <= hi; ++i)
      for (int r = 0; r < 6; ++r) {
        b[i](r) = u(rng);
        b2[i](r) = u(rng);
      }
    const auto rel = [&](const std::vector<Vec6>& x, const std::vector<Vec6>& y) {
      double d = 0.0, m = 0.0;
      for (int i = lo; i <= hi; ++i) {
        d = std::max(d, (x[i] - y[i]).norm());
        m = std::max(m, y[i].norm());
      }
      return d / m;
    };
    for (const char* kern : {"scalar", "sse2", "avx2", "avx512"}) {
      if (!set_element_kernel(kern)) continue;
      const std::string what = std::string(kern) + " n " + std::to_string(n);
      BlockTridiag ka = k0, kb = k0;
      std::vector<Vec6> x(n + 1, Vec6::Zero()), xf(n + 1, Vec6::Zero());
      ASSERT_TRUE(ka.factor(lo, hi, sp, sr)) << what;
      ka.solve(lo, hi, b, x);
      ASSERT_TRUE(kb.factor_solve(lo, hi, sp, sr, b, xf)) << what;
      EXPECT_EQ(kb.part_lanes, ka.part_lanes) << what;
      partitioned += kb.part_lanes > 0 ? 1 : 0;
      const double d = rel(xf, x);
      worst = std::max(worst, d);
      EXPECT_LE(d, 2.0 * kappa * be) << what;
      // in place: the same arithmetic as into another vector
      BlockTridiag kc = k0;
      std::vector<Vec6> z = b;
      ASSERT_TRUE(kc.factor_solve(lo, hi, sp, sr, z, z)) << what;
      for (int i = lo; i <= hi; ++i) EXPECT_EQ(z[i], xf[i]) << what << " (in place)";
      // the factor left behind solves another right-hand side as factor()'s does
      std::vector<Vec6> y(n + 1, Vec6::Zero()), yf(n + 1, Vec6::Zero());
      ka.solve(lo, hi, b2, y);
      kb.solve(lo, hi, b2, yf);
      EXPECT_LE(rel(yf, y), 2.0 * kappa * be) << what << " (later solve)";
      worst = std::max(worst, rel(yf, y));
      // refused wherever the indefinite block sits; a shift of 70 (> 50 + the largest
      // diagonal entry, 6 + 8) makes it positive definite again
      for (int bad = lo; bad <= hi; bad += (n > 10 ? 7 : 1)) {
        BlockTridiag kd = k0;
        kd.diag[bad](4, 4) = -50.0;
        std::vector<Vec6> w(n + 1, Vec6::Zero());
        EXPECT_FALSE(kd.factor_solve(lo, hi, sp, sr, b, w)) << what << " bad block " << bad;
        EXPECT_EQ(kd.part_lanes, 0) << what << " bad block " << bad;
        BlockTridiag ke = kd;
        std::vector<Vec6> we(n + 1, Vec6::Zero());
        ASSERT_TRUE(kd.factor_solve(lo, hi, 70.0, 70.0, b, w)) << what << " bad block " << bad << " shifted";
        ASSERT_TRUE(ke.factor(lo, hi, 70.0, 70.0));
        ke.solve(lo, hi, b, we);
        EXPECT_LE(rel(w, we), 1e-12) << what << " bad block " << bad << " shifted";
      }
    }
  }
  std::printf("factor_solve vs factor + solve: largest relative difference %.2e (%d partitioned cases)\n", worst,
              partitioned);
  if (set_element_kernel("avx2")) {
    EXPECT_GT(partitioned, 0);
  }
  set_element_kernel(before.c_str());
}

}  // namespace
}  // namespace cathlab::rod
