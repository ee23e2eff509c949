// tridiag_soa_impl — the segments of the partitioned block LDL^T in SIMD lanes (tridiag_soa.hpp).
// Included by element_soa_{sse2,avx2,avx512}.cpp after element_soa_impl.inc, whose pack type P,
// width W and ld/st it uses.
#include "tridiag_soa.hpp"

namespace cathlab::rod::soa::CATHLAB_SOA_NS {

namespace {

typedef decltype(P{} > 0.0) Mask;

struct M6 {
  P a[6][6];  // [row][col]
};
struct V6 {
  P v[6];
};

#define SOA_FOR6(i) _Pragma("GCC unroll 6") for (int i = 0; i < 6; ++i)

// factor storage per step t (in packs): L (36, row-major, strict lower used), 1/D (6), G (36),
// H (36); G_r after the last step
constexpr int kStep = 114, kL = 0, kD = 36, kG = 42, kH = 78;

SOA_INL double* pk(const TriViews& v, int step, int part) { return v.store + (step * kStep + part) * W; }
SOA_INL void st6(double* p, const M6& m) { SOA_FOR6(r) SOA_FOR6(c) st(p + (6 * r + c) * W, m.a[r][c]); }
SOA_INL void ld6(const double* p, M6& m) { SOA_FOR6(r) SOA_FOR6(c) m.a[r][c] = ld(p + (6 * r + c) * W); }

// X with X L^T = K (L unit lower): rows of K forward-substituted, in place
SOA_INL void solve_lt(const M6& l, M6& x) {
  SOA_FOR6(r)
  for (int c = 1; c < 6; ++c) {
    P s = x.a[r][c];
    for (int k = 0; k < c; ++k) s -= x.a[r][k] * l.a[c][k];
    x.a[r][c] = s;
  }
}
// lane j's block of step t: real (and which) or one of the identity blocks in front
SOA_INL bool lane_block(const TriViews& v, int j, int t, int& g) {
  const int pad = v.steps - v.len[j];
  g = v.first[j] + t - pad;
  return t >= pad;
}
SOA_INL const double* blk(const double* base, const TriViews& v, int i) {
  return base + static_cast<long>(i) * v.blk_stride;
}

constexpr double kZero36[36] = {};
constexpr double kIdent36[36] = {1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0,
                                 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1};

// one step's inputs in lanes: the lower triangle of K_tt (by columns), K_{t,t-1} (row-major:
// off[g-1]^T row-major is off[g-1] column-major, the same 36 numbers), the shifts (zero on the
// identity blocks), and on a segment's first block the left separator's coupling
struct StepIn {
  alignas(64) double d[36][W];  // K_tt column-major (the lower triangle is used)
  alignas(64) double k[36][W];
  alignas(64) double c[36][W];
  alignas(64) double sh[2][W];
  bool has_c;
};

// 36 numbers from each lane's pointer into out[36][W]: whole tiles of W by vector loads and a
// transpose, the rest (36 mod W) one by one
SOA_INL void gather36(const double* const* src, double (*out)[W]) {
  constexpr int tiles = 36 / W;
  for (int tl = 0; tl < tiles; ++tl) {
    P r[W], c[W];
    for (int j = 0; j < W; ++j) r[j] = ld(src[j] + tl * W);
    transpose(r, c);
    for (int i = 0; i < W; ++i) st(out[tl * W + i], c[i]);
  }
  for (int i = tiles * W; i < 36; ++i)
    for (int j = 0; j < W; ++j) out[i][j] = src[j][i];
}

SOA_INL void gather_step(const TriViews& v, int t, StepIn& s) {
  s.has_c = false;
  const double* dp[W];
  const double* kp[W];
  for (int j = 0; j < W; ++j) {
    int g;
    const bool real = lane_block(v, j, t, g);
    const int pad = v.steps - v.len[j];
    dp[j] = real ? blk(v.diag, v, g) : kIdent36;
    kp[j] = (real && t > pad) ? blk(v.off, v, g - 1) : kZero36;
    s.sh[0][j] = real ? v.shift_pos : 0.0;
    s.sh[1][j] = real ? v.shift_rot : 0.0;
    s.has_c = s.has_c || (t == pad && j > 0);
  }
  gather36(dp, s.d);
  gather36(kp, s.k);
  if (!s.has_c) return;
  for (int j = 0; j < W; ++j) {
    const bool first = t == v.steps - v.len[j] && j > 0;
    const double* ci = first ? blk(v.off, v, v.first[j] - 1) : kZero36;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) s.c[6 * r + c][j] = ci[r + 6 * c];
  }
}

}  // namespace

bool tri_factor(const TriViews& v, TriSep& sep) {
  // Row by row, the 6x6 intermediates (W_t, C_t, V_t) in small local arrays read as memory
  // operands: whole-matrix temporaries do not fit the register file and the compiler's spills
  // of them cost more than the arithmetic (measured: ~2x the factor's time)
  const int ns = v.steps;
  P sl[6][6];  // the left separator's Schur sum, lower triangle
  SOA_FOR6(r) SOA_FOR6(k) sl[r][k] = P{};
  Mask ok = Mask{} - 1;  // all ones
  // double-buffered: step t + 1 is gathered before step t is computed, so that the vector
  // loads never wait on the gather's scalar stores (store-to-load forwarding cannot combine them)
  StepIn buf[2];
  gather_step(v, 0, buf[0]);
  P wb[6][6], cb[6][6], vb[6][6];
  for (int t = 0; t < ns; ++t) {
    if (t + 1 < ns) gather_step(v, t + 1, buf[(t + 1) & 1]);
    const StepIn& in = buf[t & 1];
    P a[6][6];  // S_t, lower triangle
    {
      for (int k = 0; k < 6; ++k)
        for (int r = k; r < 6; ++r) a[r][k] = ld(in.d[r + 6 * k]);
      const P sp = ld(in.sh[0]), sr = ld(in.sh[1]);
      SOA_FOR3(i) {
        a[i][i] += sp;
        a[i + 3][i + 3] += sr;
      }
    }
    if (t > 0) {
      const double* lp = pk(v, t - 1, kL);
      const double* hp = pk(v, t - 1, kH);
      P dp[6];
      SOA_FOR6(q) dp[q] = ld(pk(v, t - 1, kD + q));
      SOA_FOR6(r) {
        // row r of W_t = K_{t,t-1} L_{t-1}^{-T}, of G_t = W_t D_{t-1}^{-1}, of S_t -= G_t W_t^T
        P w[6];
        SOA_FOR6(c) w[c] = ld(in.k[6 * r + c]);
        for (int c = 1; c < 6; ++c)
          for (int q = 0; q < c; ++q) w[c] -= w[q] * ld(lp + (6 * c + q) * W);
        P g[6];
        SOA_FOR6(c) {
          wb[r][c] = w[c];
          g[c] = w[c] * dp[c];
          st(pk(v, t, kG + 6 * r + c), g[c]);
        }
        for (int k = 0; k <= r; ++k) {
          P s = a[r][k];
          SOA_FOR6(q) s -= g[q] * wb[k][q];
          a[r][k] = s;
        }
      }
      // the spike: C_t = C_in - H_{t-1} W_t^T
      SOA_FOR6(r) {
        P h[6];
        SOA_FOR6(q) h[q] = ld(hp + (6 * r + q) * W);
        SOA_FOR6(k) {
          P s = in.has_c ? ld(in.c[6 * r + k]) : P{};
          SOA_FOR6(q) s -= h[q] * wb[k][q];
          cb[r][k] = s;
        }
      }
    } else {
      SOA_FOR6(r) SOA_FOR6(k) cb[r][k] = in.has_c ? ld(in.c[6 * r + k]) : P{};
    }
    // LDL^T of the lower triangle: a -> unit L (strict lower), dinv = 1 / D
    P dinv[6];
    SOA_FOR6(q) {
      const P dq = a[q][q];
      ok &= (dq > 0.0) & (dq < __builtin_inf());
      const P inv = 1.0 / dq;
      dinv[q] = inv;
      for (int r = q + 1; r < 6; ++r) {
        const P lr = a[r][q] * inv;
        for (int k = q + 1; k <= r; ++k) a[r][k] -= lr * a[k][q];
      }
      for (int r = q + 1; r < 6; ++r) a[r][q] *= inv;
    }
    for (int r = 1; r < 6; ++r)
      for (int k = 0; k < r; ++k) st(pk(v, t, kL + 6 * r + k), a[r][k]);
    SOA_FOR6(q) st(pk(v, t, kD + q), dinv[q]);
    // rows of V = C L^{-T}, H = V D^{-1}; the left separator's Schur sum += H V^T
    SOA_FOR6(r) {
      P x[6];
      SOA_FOR6(c) x[c] = cb[r][c];
      for (int c = 1; c < 6; ++c)
        for (int q = 0; q < c; ++q) x[c] -= x[q] * a[c][q];
      P h[6];
      SOA_FOR6(c) {
        vb[r][c] = x[c];
        h[c] = x[c] * dinv[c];
        st(pk(v, t, kH + 6 * r + c), h[c]);
      }
      for (int k = 0; k <= r; ++k) {
        P s = sl[r][k];
        SOA_FOR6(q) s += h[q] * vb[k][q];
        sl[r][k] = s;
      }
    }
  }
  M6 lprev, hprev;
  V6 dprev;
  ld6(pk(v, ns - 1, kL), lprev);
  ld6(pk(v, ns - 1, kH), hprev);
  SOA_FOR6(q) dprev.v[q] = ld(pk(v, ns - 1, kD + q));
  // the right separator: W_r = K_{r,last} L^{-T}, G_r, its Schur term, and the fill to the left one
  alignas(64) double kr[36][W];
  for (int j = 0; j < W; ++j) {
    const double* o = (j < v.lanes - 1) ? blk(v.off, v, v.first[j] + v.len[j] - 1) : nullptr;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) kr[6 * r + c][j] = o ? o[c + 6 * r] : 0.0;
  }
  M6 w, gr, sr, fl;
  SOA_FOR6(r) SOA_FOR6(k) w.a[r][k] = ld(kr[6 * r + k]);
  solve_lt(lprev, w);
  SOA_FOR6(r) SOA_FOR6(k) gr.a[r][k] = w.a[r][k] * dprev.v[k];
  SOA_FOR6(r) SOA_FOR6(k) {
    P s = P{}, f = P{};
    SOA_FOR6(q) {
      s += gr.a[r][q] * w.a[k][q];
      f -= hprev.a[r][q] * w.a[k][q];
    }
    sr.a[r][k] = s;
    fl.a[r][k] = f;
  }
  st6(pk(v, ns, 0), gr);
  // to the separators, per lane, column-major
  alignas(64) double o[3][36][W];
  SOA_FOR6(r) SOA_FOR6(k) {
    st(o[0][r + 6 * k], sr.a[r][k]);
    st(o[1][r + 6 * k], k <= r ? sl[r][k] : sl[k][r]);
    st(o[2][r + 6 * k], fl.a[r][k]);
  }
  for (int j = 0; j < v.lanes; ++j)
    for (int i = 0; i < 36; ++i) {
      sep.schur_right[j][i] = o[0][i][j];
      sep.schur_left[j][i] = o[1][i][j];
      sep.fill[j][i] = o[2][i][j];
    }
  bool all = true;
  for (int j = 0; j < W; ++j) all = all && ok[j] != 0;
  return all;
}

void tri_forward(const TriViews& v, const double* b, double* x, int vs, double (*left)[6], double (*right)[6]) {
  const int ns = v.steps;
  V6 zp{}, acc{};
  for (int t = 0; t < ns; ++t) {
    alignas(64) double in[6][W];
    for (int j = 0; j < W; ++j) {
      int g;
      const bool real = lane_block(v, j, t, g);
      for (int i = 0; i < 6; ++i) in[i][j] = real ? b[static_cast<long>(g) * vs + i] : 0.0;
    }
    V6 r;
    SOA_FOR6(i) r.v[i] = ld(in[i]);
    if (t > 0) {
      const double* gp = pk(v, t, kG);
      SOA_FOR6(i) SOA_FOR6(k) r.v[i] -= ld(gp + (6 * i + k) * W) * zp.v[k];
    }
    const double* lp = pk(v, t, kL);
    for (int i = 1; i < 6; ++i)
      for (int k = 0; k < i; ++k) r.v[i] -= ld(lp + (6 * i + k) * W) * r.v[k];
    const double* hp = pk(v, t, kH);
    SOA_FOR6(i) SOA_FOR6(k) acc.v[i] += ld(hp + (6 * i + k) * W) * r.v[k];
    SOA_FOR6(i) st(in[i], r.v[i]);
    for (int j = 0; j < W; ++j) {
      int g;
      if (lane_block(v, j, t, g))
        for (int i = 0; i < 6; ++i) x[static_cast<long>(g) * vs + i] = in[i][j];
    }
    zp = r;
  }
  V6 accr{};
  const double* gr = pk(v, ns, 0);
  SOA_FOR6(i) SOA_FOR6(k) accr.v[i] += ld(gr + (6 * i + k) * W) * zp.v[k];
  alignas(64) double o[2][6][W];
  SOA_FOR6(i) {
    st(o[0][i], acc.v[i]);
    st(o[1][i], accr.v[i]);
  }
  for (int j = 0; j < v.lanes; ++j)
    for (int i = 0; i < 6; ++i) {
      left[j][i] = o[0][i][j];
      right[j][i] = o[1][i][j];
    }
}

void tri_backward(const TriViews& v, double* x, int vs) {
  const int ns = v.steps;
  alignas(64) double in[2][6][W];
  for (int j = 0; j < W; ++j) {
    const bool hl = j > 0 && j < v.lanes, hr = j < v.lanes - 1;
    for (int i = 0; i < 6; ++i) {
      in[0][i][j] = hl ? x[static_cast<long>(v.first[j] - 1) * vs + i] : 0.0;
      in[1][i][j] = hr ? x[static_cast<long>(v.first[j] + v.len[j]) * vs + i] : 0.0;
    }
  }
  V6 xl, xn;
  SOA_FOR6(i) {
    xl.v[i] = ld(in[0][i]);
    xn.v[i] = ld(in[1][i]);
  }
  const double* gn = pk(v, ns, 0);
  for (int t = ns - 1; t >= 0; --t) {
    alignas(64) double z[6][W];
    for (int j = 0; j < W; ++j) {
      int g;
      const bool real = lane_block(v, j, t, g);
      for (int i = 0; i < 6; ++i) z[i][j] = real ? x[static_cast<long>(g) * vs + i] : 0.0;
    }
    const double* dp = pk(v, t, kD);
    const double* hp = pk(v, t, kH);
    V6 r;
    SOA_FOR6(i) r.v[i] = ld(z[i]) * ld(dp + i * W);
    SOA_FOR6(i) SOA_FOR6(k) r.v[k] -= ld(gn + (6 * i + k) * W) * xn.v[i] + ld(hp + (6 * i + k) * W) * xl.v[i];
    const double* lp = pk(v, t, kL);
    for (int i = 4; i >= 0; --i)
      for (int k = i + 1; k < 6; ++k) r.v[i] -= ld(lp + (6 * k + i) * W) * r.v[k];
    SOA_FOR6(i) st(z[i], r.v[i]);
    for (int j = 0; j < W; ++j) {
      int g;
      if (lane_block(v, j, t, g))
        for (int i = 0; i < 6; ++i) x[static_cast<long>(g) * vs + i] = z[i][j];
    }
    xn = r;
    gn = pk(v, t, kG);
  }
}

}  // namespace cathlab::rod::soa::CATHLAB_SOA_NS
