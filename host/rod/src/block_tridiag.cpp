// block_tridiag — block Cholesky of a block-tridiagonal SPD matrix with fixed-size 6x6 blocks.
#include "cathlab/rod/block_tridiag.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "element.hpp"
#include "tridiag_soa.hpp"

namespace cathlab::rod {

void BlockTridiag::resize(int n) {
  diag.assign(n, Mat6::Zero());
  off.assign(n, Mat6::Zero());
  lfac.assign(n, Mat6::Zero());
  cfac.assign(n, Mat6::Zero());
  linv.assign(n, Vec6::Zero());
  rot_extra.assign(n, Mat3::Zero());
  lu.assign(n, Eigen::PartialPivLU<Mat6>(Mat6::Identity()));
  // (steps * kTriStep + 36) * lanes doubles, steps <= n / lanes + 1, lanes <= 8, and 8 more
  // to start it on a cache line (tri_views); then 8 to the fused forward's buffer's cache
  // line and its steps * kTriZy * lanes
  constexpr std::size_t per = soa::kTriStep + soa::kTriZy;
  part_store.assign(per * static_cast<std::size_t>(n) + per * 8 + 36 * 8 + 16, 0.0);
  part_lanes = 0;
}

void BlockTridiag::set_zero(int lo, int hi) {
  for (int i = lo; i <= hi; ++i) {
    diag[i].setZero();
    off[i].setZero();
  }
}

namespace {

// in-place LDL^T of a symmetric 6x6 (lower triangle read): on return the strict lower part
// holds the unit L (the upper part is scratch), dinv[j] = 1 / D_j. False on a non-positive or
// non-finite pivot (the same pivots as Cholesky: D_j = L_jj^2). Right-looking on whole
// 6-columns (fixed size: 3 SSE2 pairs, no masks). No sqrt: the block recurrence is a serial
// chain through these pivots, and each costs one division of latency instead of sqrt + division.
inline bool ldlt6(Mat6& a, Vec6& dinv) {
  for (int j = 0; j < 6; ++j) {
    const double d = a(j, j);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double inv = 1.0 / d;
    dinv[j] = inv;
    for (int c = j + 1; c < 6; ++c) a.col(c) -= (a(c, j) * inv) * a.col(j);
    a.col(j) *= inv;
  }
  return true;
}

// S_cur = K_cur + shift (lower triangle is what ldlt6 reads)
inline void shifted(const Mat6& k, double sp, double sr, Mat6& s) {
  s = k;
  for (int c = 0; c < 3; ++c) {
    s(c, c) += sp;
    s(c + 3, c + 3) += sr;
  }
}

// one elimination step onto S_cur from an already factored neighbour `prev`:
// W = K_{cur,prev} L_prev^{-T} (column r of W is row r of L_prev^{-1} K_{prev,cur}, so a unit
// forward substitution on contiguous 6-columns), G = W D_prev^{-1}, S_cur -= G W^T
inline void eliminate(const Mat6& k_cur_prev, const Mat6& l, const Vec6& dinv, Mat6& g, Mat6& s) {
  Mat6 w = k_cur_prev;
  for (int r = 1; r < 6; ++r)
    for (int c = 0; c < r; ++c) w.col(r) -= l(r, c) * w.col(c);
  g = w * dinv.asDiagonal();
  s.noalias() -= g * w.transpose();
}

// unit lower solve L r = r, and unit upper L^T r = r (strict lower part of l)
inline void unit_lower(const Mat6& l, Vec6& r) {
  for (int j = 1; j < 6; ++j) {
    double v = r[j];
    for (int k = 0; k < j; ++k) v -= l(j, k) * r[k];
    r[j] = v;
  }
}
inline void unit_upper(const Mat6& l, Vec6& r) {
  for (int j = 4; j >= 0; --j) {
    double v = r[j];
    for (int k = j + 1; k < 6; ++k) v -= l(k, j) * r[k];
    r[j] = v;
  }
}

constexpr int kTwistMin = 4;  // blocks below which the plain top-down order is used
constexpr int kPartitionMin = 6;  // blocks per lane from which the partitioned order is used

struct TriFns {
  int lanes;
  soa::TriFactorFn factor;
  soa::TriForwardFn forward;
  soa::TriBackwardFn backward;
  soa::TriFactorForwardFn factor_forward;
  soa::TriBackwardZyFn backward_zy;
};
TriFns tri_fns(int kernel) {
#if defined(CATHLAB_ROD_X86_KERNELS)
  if (kernel == 3)
    return {8, soa::avx512::tri_factor, soa::avx512::tri_forward, soa::avx512::tri_backward,
            soa::avx512::tri_factor_forward, soa::avx512::tri_backward_zy};
  if (kernel == 2)
    return {4, soa::avx2::tri_factor, soa::avx2::tri_forward, soa::avx2::tri_backward, soa::avx2::tri_factor_forward,
            soa::avx2::tri_backward_zy};
#endif
  (void)kernel;
  return {4, soa::sse2::tri_factor, soa::sse2::tri_forward, soa::sse2::tri_backward, soa::sse2::tri_factor_forward,
          soa::sse2::tri_backward_zy};
}

// the fused forward's buffer: after the factor, on the next cache line (doubles from the
// factor's start)
long tri_zy_offset(int steps, int lanes) { return ((static_cast<long>(steps) * soa::kTriStep + 36) * lanes + 7) & ~7L; }

soa::TriViews tri_views(const BlockTridiag& t, double sp, double sr) {
  soa::TriViews v;
  v.diag = t.diag.data()->data();
  v.off = t.off.data()->data();
  v.blk_stride = static_cast<int>(sizeof(Mat6) / sizeof(double));
  v.shift_pos = sp;
  v.shift_rot = sr;
  v.lanes = t.part_lanes;
  v.steps = t.part_steps;
  for (int j = 0; j < 8; ++j) {
    v.first[j] = t.part_first[j];
    v.len[j] = t.part_len[j];
  }
  v.store = const_cast<double*>(t.part_store.data()) + t.part_offset;  // written by factor only
  v.zy = v.store + tri_zy_offset(t.part_steps, t.part_lanes);
  return v;
}

Mat6 col_major(const double* p) { return Eigen::Map<const Mat6>(p); }

// the partitioned order of factor() on lo..hi: 1 factored, 0 not SPD, -1 not used here (a
// short chain, no packed kernel, or the storage of a BlockTridiag not made by resize()).
// With b: the fused forward substitution of b in the same pass (tri_factor_forward), and the
// separators' terms from the segments into left / right (as tri_forward gives them).
// (AVX2 / AVX-512 only: with SSE2 pairs the lanes spill so much that the twisted order is
// faster; measured in docs/rod.md)
int tri_partitioned(BlockTridiag& t, int lo, int hi, double sp, double sr, const double* b, double (*left)[6],
                    double (*right)[6]) {
  const int kern = detail::active_packed_kernel();
  if (kern < 2) return -1;
  const TriFns fns = tri_fns(kern);
  const int nb = hi - lo + 1, nl = fns.lanes;
  if (nb < kPartitionMin * nl) return -1;
  const int interior = nb - (nl - 1), base = interior / nl, extra = interior % nl;
  const int steps = base + (extra > 0 ? 1 : 0);
  // the factor from a cache line (<= 7 doubles in), then the fused forward's buffer
  const long need = 7 + tri_zy_offset(steps, nl) + (b ? long{soa::kTriZy} * steps * nl : 0);
  if (static_cast<long>(t.part_store.size()) < need) return -1;
  t.part_steps = steps;
  for (int j = 0, at = lo; j < nl; ++j) {
    t.part_len[j] = base + (j < extra ? 1 : 0);
    t.part_first[j] = at;
    at += t.part_len[j] + 1;
  }
  t.part_lanes = nl;
  t.part_kernel = kern;
  // on a 64-byte boundary: every pack of the factor one aligned vector access, none split
  // across cache lines (std::vector gives 16 bytes); kept, so that a copy solves from the
  // same place
  const auto a = reinterpret_cast<std::uintptr_t>(t.part_store.data());
  t.part_offset = static_cast<int>(((64 - a % 64) % 64) / sizeof(double));
  soa::TriSep sep;
  const soa::TriViews v = tri_views(t, sp, sr);
  constexpr int vs = static_cast<int>(sizeof(Vec6) / sizeof(double));
  const bool seg_ok = b ? fns.factor_forward(v, sep, b, vs, left, right) : fns.factor(v, sep);
  if (!seg_ok) {
    t.part_lanes = 0;
    return 0;
  }
  // the separators' chain: S_q = K_qq + shift - (segment left of q) - (segment right of q)
  for (int j = 0; j + 1 < nl; ++j) {
    const int q = t.part_first[j] + t.part_len[j];
    shifted(t.diag[q], sp, sr, t.lfac[q]);
    t.lfac[q] -= col_major(sep.schur_right[j]);
    t.lfac[q] -= col_major(sep.schur_left[j + 1]);
    if (j > 0) {
      const int qp = t.part_first[j] - 1;
      eliminate(col_major(sep.fill[j]).transpose(), t.lfac[qp], t.linv[qp], t.cfac[q], t.lfac[q]);
    }
    if (!ldlt6(t.lfac[q], t.linv[q])) {
      t.part_lanes = 0;
      return 0;
    }
  }
  return 1;
}

// the separators' forward and backward substitution, between the segments' forward (which
// gave left / right) and backward passes
void tri_separators_solve(const BlockTridiag& t, const std::vector<Vec6>& b, std::vector<Vec6>& x,
                          const double (*left)[6], const double (*right)[6]) {
  const int nsep = t.part_lanes - 1;
  for (int j = 0; j < nsep; ++j) {
    const int q = t.part_first[j] + t.part_len[j];
    Vec6 r = b[q] - Eigen::Map<const Vec6>(right[j]) - Eigen::Map<const Vec6>(left[j + 1]);
    if (j > 0) r.noalias() -= t.cfac[q] * x[t.part_first[j] - 1];
    unit_lower(t.lfac[q], r);
    x[q] = r;
  }
  for (int j = nsep - 1; j >= 0; --j) {
    const int q = t.part_first[j] + t.part_len[j];
    Vec6 r = x[q].cwiseProduct(t.linv[q]);
    if (j + 1 < nsep) {
      const int qn = t.part_first[j + 1] + t.part_len[j + 1];
      r.noalias() -= t.cfac[qn].transpose() * x[qn];
    }
    unit_upper(t.lfac[q], r);
    x[q] = r;
  }
}

}  // namespace

bool BlockTridiag::factor(int lo, int hi, double shift_pos, double shift_rot) {
  // block LDL^T, K = L D L^T with L block-bidiagonal (unit lower L_i on the diagonal, G_i
  // beside it): S_i = K_ii - G_i W_i^T = L_i D_i L_i^T (see eliminate()). lfac[i] = L_i (strict
  // lower part), linv[i] = 1/D_i, cfac[i] = G_i.
  // Twisted order ("burn at both ends"): the chain is eliminated top-down from lo and bottom-up
  // from hi at once, meeting at the middle block k, which takes both Schur updates. Each
  // step's pivots are a serial chain of divisions (latency-bound); two independent chains let
  // the core overlap them. It is a symmetric permutation of K, so the pivots are all positive
  // exactly when K is SPD, as in the top-down order. Top part: cfac[i] couples i to i-1
  // (lo < i <= k); bottom part: cfac[j] couples j to j+1 (k < j < hi); the middle's coupling to
  // k+1 is middle_coupling.
  // Hand-written fixed-size loops: Eigen's triangular solves on a 6x6 right-hand side go
  // through its dynamic trsm kernels (packing).
  // Partitioned order (chains of >= kPartitionMin * lanes blocks, a packed kernel active):
  // the one elimination chain is issue-bound (~1 300 instructions per block as compiled, few
  // of them full-width), so the chain is cut into `lanes` segments by lanes - 1 separator
  // blocks and the segments are eliminated at once, one per SIMD lane (tridiag_soa.hpp), the
  // separators last (a short chain of their Schur complements, here). A segment's first block
  // couples to its left separator, so the elimination carries that coupling along (the spike,
  // C_{t+1} = -H_t W_{t+1}^T): ~1 000 flops per block instead of ~470, in 4 / 8 lanes. Still a
  // symmetric permutation of K: every pivot positive exactly when K is SPD, as before. The
  // lanes' factor is 93 packs per step (L, 1/D, G, V = H D; tridiag_soa_impl.inc, round 2).
  lu_active = false;
  middle_block = -1;
  part_lanes = 0;
  if (const int pr = tri_partitioned(*this, lo, hi, shift_pos, shift_rot, nullptr, nullptr, nullptr); pr >= 0)
    return pr == 1;
  if (hi - lo + 1 < kTwistMin) {
    for (int i = lo; i <= hi; ++i) {
      shifted(diag[i], shift_pos, shift_rot, lfac[i]);
      if (i > lo) eliminate(off[i - 1].transpose(), lfac[i - 1], linv[i - 1], cfac[i], lfac[i]);
      if (!ldlt6(lfac[i], linv[i])) return false;
    }
    return true;
  }
  const int k = lo + (hi - lo + 1) / 2;
  for (int i = lo, j = hi; i < k || j > k; ++i, --j) {
    if (i < k) {
      shifted(diag[i], shift_pos, shift_rot, lfac[i]);
      if (i > lo) eliminate(off[i - 1].transpose(), lfac[i - 1], linv[i - 1], cfac[i], lfac[i]);
      if (!ldlt6(lfac[i], linv[i])) return false;
    }
    if (j > k) {
      shifted(diag[j], shift_pos, shift_rot, lfac[j]);
      if (j < hi) eliminate(off[j], lfac[j + 1], linv[j + 1], cfac[j], lfac[j]);
      if (!ldlt6(lfac[j], linv[j])) return false;
    }
  }
  shifted(diag[k], shift_pos, shift_rot, lfac[k]);
  eliminate(off[k - 1].transpose(), lfac[k - 1], linv[k - 1], cfac[k], lfac[k]);
  eliminate(off[k], lfac[k + 1], linv[k + 1], middle_coupling, lfac[k]);
  if (!ldlt6(lfac[k], linv[k])) return false;
  middle_block = k;
  return true;
}

bool BlockTridiag::factor_solve(int lo, int hi, double shift_pos, double shift_rot, const std::vector<Vec6>& b,
                                std::vector<Vec6>& x) {
  // the partitioned order with the forward substitution inside the factor's passes: z of
  // the segments stays in lanes beside the factor (tri_factor_forward), the
  // separators are solved as in solve(), and the backward pass reads z from there. The same
  // sums in the same order as factor() + solve(). Elsewhere factor() then solve().
  lu_active = false;
  middle_block = -1;
  part_lanes = 0;
  double left[8][6], right[8][6];
  const int pr = tri_partitioned(*this, lo, hi, shift_pos, shift_rot, b.data()->data(), left, right);
  if (pr == 0) return false;
  if (pr < 0) {
    if (!factor(lo, hi, shift_pos, shift_rot)) return false;
    solve(lo, hi, b, x);
    return true;
  }
  tri_separators_solve(*this, b, x, left, right);
  const TriFns fns = tri_fns(part_kernel);
  constexpr int vs = static_cast<int>(sizeof(Vec6) / sizeof(double));
  fns.backward_zy(tri_views(*this, 0.0, 0.0), x.data()->data(), vs);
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
  if (part_lanes > 0) {
    // segments forward (lanes), separators forward and backward, segments backward
    const TriFns fns = tri_fns(part_kernel);
    const soa::TriViews v = tri_views(*this, 0.0, 0.0);
    double left[8][6], right[8][6];
    const int vs = static_cast<int>(sizeof(Vec6) / sizeof(double));
    fns.forward(v, b.data()->data(), x.data()->data(), vs, left, right);
    tri_separators_solve(*this, b, x, left, right);
    fns.backward(v, x.data()->data(), vs);
    return;
  }
  if (middle_block < 0) {
    // forward: L z = b (unit blocks); backward: L^T x = D^{-1} z
    for (int i = lo; i <= hi; ++i) {
      Vec6 r = b[i];
      if (i > lo) r.noalias() -= cfac[i] * x[i - 1];
      unit_lower(lfac[i], r);
      x[i] = r;
    }
    for (int i = hi; i >= lo; --i) {
      Vec6 r = x[i].cwiseProduct(linv[i]);
      if (i < hi) r.noalias() -= cfac[i + 1].transpose() * x[i + 1];
      unit_upper(lfac[i], r);
      x[i] = r;
    }
    return;
  }
  // twisted: forward from both ends to the middle, the middle, then outward from it
  const int k = middle_block;
  for (int i = lo, j = hi; i < k || j > k; ++i, --j) {
    if (i < k) {
      Vec6 r = b[i];
      if (i > lo) r.noalias() -= cfac[i] * x[i - 1];
      unit_lower(lfac[i], r);
      x[i] = r;
    }
    if (j > k) {
      Vec6 r = b[j];
      if (j < hi) r.noalias() -= cfac[j] * x[j + 1];
      unit_lower(lfac[j], r);
      x[j] = r;
    }
  }
  {
    Vec6 r = b[k];
    r.noalias() -= cfac[k] * x[k - 1];
    r.noalias() -= middle_coupling * x[k + 1];
    unit_lower(lfac[k], r);
    r = r.cwiseProduct(linv[k]);
    unit_upper(lfac[k], r);
    x[k] = r;
  }
  for (int i = k - 1, j = k + 1; i >= lo || j <= hi; --i, ++j) {
    if (i >= lo) {
      Vec6 r = x[i].cwiseProduct(linv[i]);
      r.noalias() -= cfac[i + 1].transpose() * x[i + 1];
      unit_upper(lfac[i], r);
      x[i] = r;
    }
    if (j <= hi) {
      Vec6 r = x[j].cwiseProduct(linv[j]);
      r.noalias() -= (j - 1 == k ? middle_coupling : cfac[j - 1]).transpose() * x[j - 1];
      unit_upper(lfac[j], r);
      x[j] = r;
    }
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

double factor_min_shift(BlockTridiag& k, int lo, int hi, double sp, double sr, double g1, int kmax, int& hint) {
  auto grid = [g1](int i) {
    if (i <= 0) return 0.0;
    double g = g1;
    for (int j = 1; j < i; ++j) g *= 10.0;
    return g;
  };
  auto try_at = [&](int i) { return k.factor(lo, hi, grid(i) * sp, grid(i) * sr); };
  int i = std::clamp(hint, 0, kmax);
  if (try_at(i)) {
    int good = i;
    bool last_ok = true;
    while (good > 0) {
      if (try_at(good - 1)) {
        --good;
      } else {
        last_ok = false;
        break;
      }
    }
    // the factor arrays hold the last attempt: redo the good one if that attempt failed
    if (!last_ok && !try_at(good)) return -1.0;
    hint = good;
    return grid(good);
  }
  for (++i; i <= kmax; ++i) {
    if (try_at(i)) {
      hint = i;
      return grid(i);
    }
  }
  hint = kmax;
  return -1.0;
}

}  // namespace cathlab::rod
