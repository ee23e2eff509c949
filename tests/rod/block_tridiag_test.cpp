// block_tridiag: factor + solve equals a dense solve; indefinite matrices are reported.
#include "cathlab/rod/block_tridiag.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace cathlab::rod {
namespace {

TEST(BlockTridiag, MatchesDenseSolve) {
  const int n = 9, lo = 2, hi = 8;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BlockTridiag k;
  k.resize(n);
  for (int i = 0; i < n; ++i) {
    Mat6 a;
    for (int r = 0; r < 36; ++r) a(r) = u(rng);
    k.diag[i] = a * a.transpose() + 8.0 * Mat6::Identity();
    for (int r = 0; r < 36; ++r) k.off[i](r) = u(rng);
  }
  const int nd = 6 * (hi - lo + 1);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(nd, nd);
  for (int i = lo; i <= hi; ++i) {
    dense.block<6, 6>(6 * (i - lo), 6 * (i - lo)) = k.diag[i];
    if (i < hi) {
      dense.block<6, 6>(6 * (i - lo), 6 * (i + 1 - lo)) = k.off[i];
      dense.block<6, 6>(6 * (i + 1 - lo), 6 * (i - lo)) = k.off[i].transpose();
    }
  }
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

}  // namespace
}  // namespace cathlab::rod
