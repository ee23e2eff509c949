// block_tridiag — symmetric block-tridiagonal matrix of 6x6 blocks (one per node) and its
// block LDL^T factorisation, O(n) time and no allocation after resize().
//   diag[i] = K_ii, off[i] = K_{i,i+1}; nodes lo..hi take part, the rest are ignored.
// factor: S_lo = K_lo, W_i = off_{i-1}^T L_{i-1}^{-T}, G_i = W_i D_{i-1}^{-1},
//         S_i = K_ii - G_i W_i^T = L_i D_i L_i^T (L_i unit lower, D_i diagonal; no sqrt),
//         eliminated from both ends toward the middle at once (two independent latency chains),
//         or on long chains in 4 / 8 segments in SIMD lanes with separators last (factor()).
#pragma once

#include <Eigen/LU>
#include <vector>

#include "cathlab/rod/rotation.hpp"

namespace cathlab::rod {

struct BlockTridiag {
  std::vector<Mat6> diag;  // (n)
  std::vector<Mat6> off;   // (n) off[i] couples i and i+1; the last is unused
  std::vector<Mat6> lfac;  // (n) L_i: unit lower, strict lower part (the rest is scratch)
  std::vector<Mat6> cfac;  // (n) G_i (SPD path) / S_i^{-1} off_i (LU path)
  std::vector<Vec6> linv;  // (n) 1 / D_i: the block recurrence is latency-bound, multiply not divide
  // twisted order (factor(), below): the block where the two elimination chains meet, -1 when
  // the last factor() ran top-down (or partitioned), and that block's coupling to the one after it
  int middle_block = -1;
  Mat6 middle_coupling = Mat6::Zero();
  // non-symmetric variant: diag[i] + [0 0; 0 rot_extra[i]] by block LU (Thomas), used when the
  // Newton matrix carries the skew load stiffness of dead torques
  std::vector<Mat3> rot_extra;                     // (n)
  std::vector<Eigen::PartialPivLU<Mat6>> lu;      // (n) LU of the Schur blocks S_i
  bool lu_active = false;
  // partitioned factor (chains of >= 6 blocks per lane with the avx2 / avx512 kernel active,
  // see factor()): segment j is part_first[j] .. + part_len[j] - 1, its right separator the
  // block after it; the segments' factor lives in part_store (structure of arrays), the
  // separators' in lfac / linv / cfac at their own index (cfac: coupling to the previous one)
  int part_lanes = 0;   // 0: not partitioned
  int part_kernel = 0;  // packed kernel (ISA) that made it
  int part_steps = 0;
  int part_first[8] = {}, part_len[8] = {};
  std::vector<double> part_store;
  int part_offset = 0;  // the factor starts at part_store[part_offset] (a cache line at factor())

  void resize(int n);
  int size() const { return static_cast<int>(diag.size()); }
  void set_zero(int lo, int hi);
  // factors rows lo..hi of K + diag(shift_pos I3, shift_rot I3) per node; false if not SPD
  bool factor(int lo, int hi, double shift_pos = 0.0, double shift_rot = 0.0);
  // factor(lo, hi, shift_pos, shift_rot), then x = K^{-1} b as solve() would (b and x may
  // alias); the partitioned order does the forward substitution inside the factor pass (no
  // second read of its store). False if not SPD (x is then unspecified); the factor stays
  // usable by later solve() calls either way it succeeds
  bool factor_solve(int lo, int hi, double shift_pos, double shift_rot, const std::vector<Vec6>& b,
                    std::vector<Vec6>& x);
  // block LU of K + shifts + rot_extra on lo..hi; false if a pivot block is singular
  bool factor_lu(int lo, int hi, double shift_pos = 0.0, double shift_rot = 0.0);
  // x = K^{-1} b on lo..hi (b and x may alias); uses the last successful factor()/factor_lu()
  void solve(int lo, int hi, const std::vector<Vec6>& b, std::vector<Vec6>& x) const;
  // y = K x on lo..hi (uses diag/off, not the factor)
  void multiply(int lo, int hi, const std::vector<Vec6>& x, std::vector<Vec6>& y) const;
};

// factors K + diag(mu sp I3, mu sr I3) with the smallest mu of the grid 0, g1, 10 g1, ...,
// gK (built by repeated products, K = kmax) that is positive definite: the same mu as the plain
// upward search from 0, but searched downward from grid index `hint` (the last call's answer;
// SPD at mu stays SPD at any larger mu), so a persistently indefinite matrix costs ~3
// factorisations instead of one per grid step. Returns the mu used (the factor is of it), or -1
// if none factors; `hint` becomes the index found.
double factor_min_shift(BlockTridiag& k, int lo, int hi, double sp, double sr, double g1, int kmax, int& hint);

}  // namespace cathlab::rod
