// block_tridiag — block Cholesky of a block-tridiagonal SPD matrix with fixed-size 6x6 blocks.
#include "cathlab/rod/block_tridiag.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace cathlab::rod {

void BlockTridiag::resize(int n) {
  diag.assign(n, Mat6::Zero());
  off.assign(n, Mat6::Zero());
  lfac.assign(n, Mat6::Zero());
  cfac.assign(n, Mat6::Zero());
  rot_extra.assign(n, Mat3::Zero());
  lu.assign(n, Eigen::PartialPivLU<Mat6>(Mat6::Identity()));
}

void BlockTridiag::set_zero(int lo, int hi) {
  for (int i = lo; i <= hi; ++i) {
    diag[i].setZero();
    off[i].setZero();
  }
}

namespace {

// in-place lower Cholesky of a 6x6; false on a non-positive or non-finite pivot
inline bool chol6(Mat6& a) {
  for (int j = 0; j < 6; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double ljj = std::sqrt(d);
    a(j, j) = ljj;
    const double inv = 1.0 / ljj;
    for (int i = j + 1; i < 6; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= a(i, k) * a(j, k);
      a(i, j) = s * inv;
    }
  }
  for (int j = 1; j < 6; ++j)
    for (int i = 0; i < j; ++i) a(i, j) = 0.0;
  return true;
}

}  // namespace

bool BlockTridiag::factor(int lo, int hi, double shift_pos, double shift_rot) {
  lu_active = false;
  for (int i = lo; i <= hi; ++i) {
    Mat6 s = diag[i];
    for (int k = 0; k < 3; ++k) {
      s(k, k) += shift_pos;
      s(k + 3, k + 3) += shift_rot;
    }
    if (i > lo) {
      // C_i^T = L_{i-1}^{-1} off_{i-1}
      Mat6 ct = off[i - 1];
      lfac[i - 1].triangularView<Eigen::Lower>().solveInPlace(ct);
      cfac[i] = ct.transpose();
      s.noalias() -= cfac[i] * ct;
    }
    if (!chol6(s)) return false;
    lfac[i] = s;
  }
  return true;
}

bool BlockTridiag::factor_lu(int lo, int hi, double shift_pos, double shift_rot) {
  // S_lo = D_lo; W_{i-1} = S_{i-1}^{-1} off_{i-1} (kept in cfac); S_i = D_i - off_{i-1}^T W_{i-1}
  lu_active = true;
  for (int i = lo; i <= hi; ++i) {
    Mat6 s = diag[i];
    s.bottomRightCorner<3, 3>() += rot_extra[i];
    for (int k = 0; k < 3; ++k) {
      s(k, k) += shift_pos;
      s(k + 3, k + 3) += shift_rot;
    }
    if (i > lo) s.noalias() -= off[i - 1].transpose() * cfac[i - 1];
    lu[i].compute(s);
    const double piv = lu[i].matrixLU().diagonal().cwiseAbs().minCoeff();
    const double big = s.cwiseAbs().maxCoeff();
    if (!(piv > 1e-14 * big) || !std::isfinite(big)) return false;
    if (i < hi) cfac[i] = lu[i].solve(off[i]);
  }
  return true;
}

void BlockTridiag::solve(int lo, int hi, const std::vector<Vec6>& b, std::vector<Vec6>& x) const {
  if (lu_active) {
    for (int i = lo; i <= hi; ++i) {
      Vec6 r = b[i];
      if (i > lo) r.noalias() -= off[i - 1].transpose() * x[i - 1];
      x[i] = lu[i].solve(r);
    }
    for (int i = hi - 1; i >= lo; --i) x[i] -= cfac[i] * x[i + 1];
    return;
  }
  // forward: L z = b
  for (int i = lo; i <= hi; ++i) {
    Vec6 r = b[i];
    if (i > lo) r.noalias() -= cfac[i] * x[i - 1];
    lfac[i].triangularView<Eigen::Lower>().solveInPlace(r);
    x[i] = r;
  }
  // backward: L^T x = z
  for (int i = hi; i >= lo; --i) {
    Vec6 r = x[i];
    if (i < hi) r.noalias() -= cfac[i + 1].transpose() * x[i + 1];
    lfac[i].transpose().triangularView<Eigen::Upper>().solveInPlace(r);
    x[i] = r;
  }
}

void BlockTridiag::multiply(int lo, int hi, const std::vector<Vec6>& x, std::vector<Vec6>& y) const {
  for (int i = lo; i <= hi; ++i) {
    Vec6 r = diag[i] * x[i];
    if (i > lo) r.noalias() += off[i - 1].transpose() * x[i - 1];
    if (i < hi) r.noalias() += off[i] * x[i + 1];
    y[i] = r;
  }
}

}  // namespace cathlab::rod
