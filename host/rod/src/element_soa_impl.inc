// element_soa_impl — the packed element kernel (design note in element_soa.hpp). Included by
// element_soa_{sse2,avx2,avx512}.cpp with CATHLAB_SOA_NS (namespace) and CATHLAB_SOA_W (lanes)
// defined; it includes nothing else on purpose (see the ISA paragraph of the design note).
#include "element_soa.hpp"

namespace cathlab::rod::soa::CATHLAB_SOA_NS {

int width() { return CATHLAB_SOA_W; }

namespace {

constexpr int W = CATHLAB_SOA_W;
typedef double P __attribute__((vector_size(8 * W)));
// in-register transposes for the gathers and the block stores only where a pack is one register
// (AVX): on SSE2 pairs GCC's two-source shuffles of split vectors cost more than the scalar
// moves they replace (measured: packed paper assembly 107 -> 130 us at n = 1 000)
#if defined(__AVX__)
constexpr bool kTransposes = true;
#else
constexpr bool kTransposes = false;
#endif

#define SOA_INL inline __attribute__((always_inline))

SOA_INL P splat(double x) { return P{} + x; }
SOA_INL P ld(const double* p) {
  P r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}
SOA_INL void st(double* p, P v) { __builtin_memcpy(p, &v, sizeof v); }

struct V3 {
  P v[3];
};
struct M3 {
  P m[3][3];  // [row][col]
};

SOA_INL V3 operator+(const V3& a, const V3& b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]}}; }
SOA_INL V3 operator-(const V3& a, const V3& b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]}}; }
SOA_INL V3 operator-(const V3& a) { return {{-a.v[0], -a.v[1], -a.v[2]}}; }
SOA_INL V3 operator*(P s, const V3& a) { return {{s * a.v[0], s * a.v[1], s * a.v[2]}}; }
SOA_INL P dot(const V3& a, const V3& b) { return a.v[0] * b.v[0] + a.v[1] * b.v[1] + a.v[2] * b.v[2]; }
SOA_INL V3 cross(const V3& a, const V3& b) {
  return {{a.v[1] * b.v[2] - a.v[2] * b.v[1], a.v[2] * b.v[0] - a.v[0] * b.v[2], a.v[0] * b.v[1] - a.v[1] * b.v[0]}};
}

#define SOA_FOR3(i) _Pragma("GCC unroll 3") for (int i = 0; i < 3; ++i)

SOA_INL M3 operator+(const M3& a, const M3& b) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[i][j] + b.m[i][j];
  return r;
}
SOA_INL M3 operator-(const M3& a, const M3& b) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[i][j] - b.m[i][j];
  return r;
}
SOA_INL M3 operator*(P s, const M3& a) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = s * a.m[i][j];
  return r;
}
SOA_INL M3 operator*(double s, const M3& a) { return splat(s) * a; }
SOA_INL V3 operator*(double s, const V3& a) { return splat(s) * a; }
SOA_INL M3 transpose(const M3& a) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[j][i];
  return r;
}
SOA_INL M3 sym(const M3& a) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = 0.5 * (a.m[i][j] + a.m[j][i]);
  return r;
}
SOA_INL void add_diag(M3& a, P s) { SOA_FOR3(i) a.m[i][i] += s; }
SOA_INL P trace(const M3& a) { return a.m[0][0] + a.m[1][1] + a.m[2][2]; }
SOA_INL M3 eye(P s) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = (i == j) ? s : P{};
  return r;
}
SOA_INL M3 hat(const V3& w) {
  M3 r;
  r.m[0][0] = P{};
  r.m[0][1] = -w.v[2];
  r.m[0][2] = w.v[1];
  r.m[1][0] = w.v[2];
  r.m[1][1] = P{};
  r.m[1][2] = -w.v[0];
  r.m[2][0] = -w.v[1];
  r.m[2][1] = w.v[0];
  r.m[2][2] = P{};
  return r;
}
SOA_INL M3 outer(const V3& a, const V3& b) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.v[i] * b.v[j];
  return r;
}
SOA_INL V3 mv(const M3& a, const V3& x) {
  V3 r;
  SOA_FOR3(i) r.v[i] = a.m[i][0] * x.v[0] + a.m[i][1] * x.v[1] + a.m[i][2] * x.v[2];
  return r;
}
SOA_INL V3 tmv(const M3& a, const V3& x) {  // a^T x
  V3 r;
  SOA_FOR3(i) r.v[i] = a.m[0][i] * x.v[0] + a.m[1][i] * x.v[1] + a.m[2][i] * x.v[2];
  return r;
}
SOA_INL M3 mul(const M3& a, const M3& b) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}
SOA_INL M3 tmul(const M3& a, const M3& b) {  // a^T b
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[0][i] * b.m[0][j] + a.m[1][i] * b.m[1][j] + a.m[2][i] * b.m[2][j];
  return r;
}
SOA_INL M3 mult(const M3& a, const M3& b) {  // a b^T
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = a.m[i][0] * b.m[j][0] + a.m[i][1] * b.m[j][1] + a.m[i][2] * b.m[j][2];
  return r;
}
// a diag(d) a^T, one triangle computed and mirrored
SOA_INL M3 adat(const M3& a, const V3& d) {
  M3 r;
  SOA_FOR3(i) {
    const P x0 = a.m[i][0] * d.v[0], x1 = a.m[i][1] * d.v[1], x2 = a.m[i][2] * d.v[2];
    for (int j = i; j < 3; ++j) r.m[i][j] = x0 * a.m[j][0] + x1 * a.m[j][1] + x2 * a.m[j][2];
  }
  r.m[1][0] = r.m[0][1];
  r.m[2][0] = r.m[0][2];
  r.m[2][1] = r.m[1][2];
  return r;
}
SOA_INL V3 vee_skew(const M3& m) {
  return {{0.5 * (m.m[2][1] - m.m[1][2]), 0.5 * (m.m[0][2] - m.m[2][0]), 0.5 * (m.m[1][0] - m.m[0][1])}};
}
// hat(w) m without the zero products: column c is w x m.col(c)
SOA_INL M3 hat_mul(const V3& w, const M3& m) {
  M3 r;
  SOA_FOR3(c) {
    r.m[0][c] = w.v[1] * m.m[2][c] - w.v[2] * m.m[1][c];
    r.m[1][c] = w.v[2] * m.m[0][c] - w.v[0] * m.m[2][c];
    r.m[2][c] = w.v[0] * m.m[1][c] - w.v[1] * m.m[0][c];
  }
  return r;
}
// m hat(w): row r is m.row(r) x w... (m [w])_rc = sum_k m_rk [w]_kc, i.e. -(w x m.row(r))
SOA_INL M3 mul_hat(const M3& m, const V3& w) {
  M3 r;
  SOA_FOR3(i) {
    r.m[i][0] = m.m[i][1] * w.v[2] - m.m[i][2] * w.v[1];
    r.m[i][1] = m.m[i][2] * w.v[0] - m.m[i][0] * w.v[2];
    r.m[i][2] = m.m[i][0] * w.v[1] - m.m[i][1] * w.v[0];
  }
  return r;
}

// lanes' rows -> entries' packs: r[j] holds W consecutive numbers of lane j, c[i] gets number i
// of every lane (a W x W transpose in registers: log2(W) rounds of W two-source shuffles)
typedef decltype(P{} > 0.0) Idx;
SOA_INL void transpose(const P* r, P* c) {
#if CATHLAB_SOA_W == 4
  {
    const P t0 = __builtin_shufflevector(r[0], r[1], 0, 4, 2, 6), t1 = __builtin_shufflevector(r[0], r[1], 1, 5, 3, 7);
    const P t2 = __builtin_shufflevector(r[2], r[3], 0, 4, 2, 6), t3 = __builtin_shufflevector(r[2], r[3], 1, 5, 3, 7);
    c[0] = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    c[1] = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    c[2] = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    c[3] = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
  }
#elif CATHLAB_SOA_W == 8
  {
    P a[8], b[8];
    for (int p = 0; p < 4; ++p) {
      a[2 * p] = __builtin_shufflevector(r[2 * p], r[2 * p + 1], 0, 8, 2, 10, 4, 12, 6, 14);
      a[2 * p + 1] = __builtin_shufflevector(r[2 * p], r[2 * p + 1], 1, 9, 3, 11, 5, 13, 7, 15);
    }
    // a[2p + e] = numbers e, e + 2, ... of lanes 2p, 2p + 1 interleaved
    for (int q = 0; q < 2; ++q)
      for (int e = 0; e < 2; ++e) {
        b[4 * q + e] = __builtin_shufflevector(a[4 * q + e], a[4 * q + 2 + e], 0, 1, 8, 9, 4, 5, 12, 13);
        b[4 * q + 2 + e] = __builtin_shufflevector(a[4 * q + e], a[4 * q + 2 + e], 2, 3, 10, 11, 6, 7, 14, 15);
      }
    // b[4q + m] = numbers m, m + 4 of lanes 4q .. 4q + 3
    for (int m = 0; m < 4; ++m) {
      c[m] = __builtin_shufflevector(b[m], b[4 + m], 0, 1, 2, 3, 8, 9, 10, 11);
      c[m + 4] = __builtin_shufflevector(b[m], b[4 + m], 4, 5, 6, 7, 12, 13, 14, 15);
    }
  }
#else
  for (int i = 0; i < W; ++i)
    for (int j = 0; j < W; ++j) c[i][j] = r[j][i];
#endif
}

// lanes moved up by one, lane 0 from `in`: (in, x[0], .., x[W-2])
SOA_INL P shift_in(P x, double in) {
#if CATHLAB_SOA_W == 4
  return __builtin_shufflevector(x, splat(in), 4, 0, 1, 2);
#elif CATHLAB_SOA_W == 8
  return __builtin_shufflevector(x, splat(in), 8, 0, 1, 2, 3, 4, 5, 6);
#else
  P r;
  r[0] = in;
  for (int j = 1; j < W; ++j) r[j] = x[j - 1];
  return r;
#endif
}

// 36 packs (one 6x6 block per lane, column-major entry order) to the blocks of elements
// e0 .. e0 + W - 1: whole tiles of W entries transposed in registers and stored as vectors
SOA_INL void store36(const P* m, double* base, int stride, int e0) {
  constexpr int tiles = 36 / W;
  for (int tl = 0; tl < tiles; ++tl) {
    P c[W];
    transpose(m + tl * W, c);
    for (int j = 0; j < W; ++j) st(base + static_cast<long>(e0 + j) * stride + tl * W, c[j]);
  }
  for (int i = tiles * W; i < 36; ++i)
    for (int j = 0; j < W; ++j) base[static_cast<long>(e0 + j) * stride + i] = m[i][j];
}

// stiffness pattern of ElementProps::k: diagonal k11 = diag(kd1), k22 = diag(kd2), K(1,5), K(2,4)
struct Kpat {
  V3 kd1, kd2;
  P k15, k24;
};
SOA_INL void kmul(const Kpat& k, const V3& y, const V3& w, V3& fy, V3& fw) {
  fy.v[0] = k.kd1.v[0] * y.v[0];
  fy.v[1] = k.kd1.v[1] * y.v[1] + k.k15 * w.v[2];
  fy.v[2] = k.kd1.v[2] * y.v[2] + k.k24 * w.v[1];
  fw.v[0] = k.kd2.v[0] * w.v[0];
  fw.v[1] = k.k24 * y.v[2] + k.kd2.v[1] * w.v[1];
  fw.v[2] = k.k15 * y.v[1] + k.kd2.v[2] * w.v[2];
}
// k12 m and k12^T m (element.cpp)
SOA_INL M3 k12_times(const Kpat& k, const M3& m) {
  M3 r;
  SOA_FOR3(c) {
    r.m[0][c] = P{};
    r.m[1][c] = k.k15 * m.m[2][c];
    r.m[2][c] = k.k24 * m.m[1][c];
  }
  return r;
}
SOA_INL M3 k12t_times(const Kpat& k, const M3& m) {
  M3 r;
  SOA_FOR3(c) {
    r.m[0][c] = P{};
    r.m[1][c] = k.k24 * m.m[2][c];
    r.m[2][c] = k.k15 * m.m[1][c];
  }
  return r;
}
SOA_INL M3 diag_mul(const V3& d, const M3& m) {
  M3 r;
  SOA_FOR3(i) SOA_FOR3(j) r.m[i][j] = d.v[i] * m.m[i][j];
  return r;
}

// small-angle series of rotation.cpp (the same tables, 7 terms: every lane has t < 0.3)
constexpr int kSeriesTerms = 7;
struct Series {
  double f[kSeriesTerms], f1[kSeriesTerms], f2[kSeriesTerms];
};
constexpr Series make_series(int offset) {  // a_k = (-1)^k / (2k + offset)!
  Series s{};
  for (int k = 0; k < kSeriesTerms; ++k) {
    double fact = 1.0;
    for (int i = 2; i <= 2 * k + offset; ++i) fact *= i;
    const double a = ((k % 2 == 0) ? 1.0 : -1.0) / fact;
    s.f[k] = a;
    s.f1[k] = 2.0 * k * a;
    s.f2[k] = 2.0 * k * (2.0 * k - 2.0) * a;
  }
  return s;
}
constexpr Series kCos = make_series(0), kSin = make_series(1), kVers = make_series(2);
SOA_INL void series(const Series& s, P t2, P& f, P& f1, P& f2) {
  f = P{}, f1 = P{}, f2 = P{};
  for (int k = kSeriesTerms - 1; k >= 0; --k) f = f * t2 + s.f[k];
  for (int k = kSeriesTerms - 1; k >= 1; --k) f1 = f1 * t2 + s.f1[k];
  for (int k = kSeriesTerms - 1; k >= 2; --k) f2 = f2 * t2 + s.f2[k];
}

struct Rc {
  P c, c1, c2, s, s1, s2, b, b1, b2;
};

// per-lane input buffer layout
enum : int { kPa = 0, kPb = 3, kMa = 6, kMb = 15, kFr = 24, kK = 33, kLen = 41, kNin = 42 };

struct Block {
  alignas(64) double in[kNin][W];
  int e[W];   // element of each lane (the tail repeats the last)
  int nlane;  // real lanes
};

// W lanes' 3x3 column-major matrices into b.in[at + 3 r + c]: whole tiles of W numbers by
// vector loads and an in-register transpose, the rest one by one
SOA_INL void gather33(const double* const* src, Block& b, int at) {
  constexpr int tiles = kTransposes ? 9 / W : 0;
  for (int tl = 0; tl < tiles; ++tl) {
    P r[W], c[W];
    for (int j = 0; j < W; ++j) r[j] = ld(src[j] + tl * W);
    transpose(r, c);
    for (int i = 0; i < W; ++i) {
      const int m = tl * W + i;
      st(b.in[at + 3 * (m % 3) + m / 3], c[i]);
    }
  }
  for (int m = tiles * W; m < 9; ++m)
    for (int j = 0; j < W; ++j) b.in[at + 3 * (m % 3) + m / 3][j] = src[j][m];
}

SOA_INL void gather(const Views& vw, int e0, int hi, Block& b) {
  b.nlane = (hi - e0 < W) ? hi - e0 : W;
  const double* ma[W];
  const double* mb[W];
  const double* fr[W];
  for (int j = 0; j < W; ++j) {
    const int e = (j < b.nlane) ? e0 + j : hi - 1;
    b.e[j] = e;
    const double* pa = vw.pos + static_cast<long>(e) * vw.pos_stride;
    const double* pb = pa + vw.pos_stride;
    ma[j] = vw.rot + static_cast<long>(e) * vw.rot_stride;
    mb[j] = ma[j] + vw.rot_stride;
    const double* pr = vw.props + static_cast<long>(e) * vw.props_stride;
    fr[j] = pr + vw.off_frame;
    const double* k = pr + vw.off_k;
    SOA_FOR3(i) {
      b.in[kPa + i][j] = pa[i];
      b.in[kPb + i][j] = pb[i];
    }
    for (int i = 0; i < 6; ++i) b.in[kK + i][j] = k[i * 7];  // K(i, i)
    b.in[kK + 6][j] = k[1 + 6 * 5];                           // K(1, 5)
    b.in[kK + 7][j] = k[2 + 6 * 4];                           // K(2, 4)
    b.in[kLen][j] = pr[vw.off_length];
  }
  gather33(ma, b, kMa);
  gather33(mb, b, kMb);
  gather33(fr, b, kFr);
}
SOA_INL V3 ld3(const Block& b, int at) { return {{ld(b.in[at]), ld(b.in[at + 1]), ld(b.in[at + 2])}}; }
SOA_INL M3 ld33(const Block& b, int at) {
  M3 m;
  SOA_FOR3(r) SOA_FOR3(c) m.m[r][c] = ld(b.in[at + 3 * r + c]);
  return m;
}
SOA_INL Kpat ldk(const Block& b) {
  return {ld3(b, kK), ld3(b, kK + 3), ld(b.in[kK + 6]), ld(b.in[kK + 7])};
}

// asin(s) / s = sum_k a_k s^2k, a_k = a_{k-1} (2k-1)^2 / (2k (2k+1)): 15 terms leave < 1e-17 for
// s^2 < 0.0841 (0.29^2 = 1.25e-13 per 12 powers of s^2, a_14 ~ 0.005)
constexpr int kAsinTerms = 15;
struct AsinSeries {
  double a[kAsinTerms];
};
constexpr AsinSeries make_asin() {
  AsinSeries s{};
  s.a[0] = 1.0;
  for (int k = 1; k < kAsinTerms; ++k) s.a[k] = s.a[k - 1] * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (2.0 * k * (2.0 * k + 1.0));
  return s;
}
constexpr AsinSeries kAsin = make_asin();

// rotation vector of r per lane (rotation.cpp's logmap) and its squared norm; `small` if every
// lane's angle is in the packed series range (t < 0.3). Packed when every lane has cos t > 0 and
// sin t < 0.29: t = asin(sin t) < 0.2942, phi = (asin(s) / s) * sin-axis by the series (no
// atan2 / sqrt per lane; for an orthonormal r it is the same angle); else logmap per lane
SOA_INL void logmap_lanes(const M3& r, V3& phi, P& t2, bool& small) {
  {
    const V3 sv = vee_skew(r);
    const P sn2 = dot(sv, sv), cs = 0.5 * (trace(r) - 1.0);
    const Idx fast = (sn2 < 0.0841) & (cs > 0.0);
    bool all = true;
    for (int j = 0; j < W; ++j) all = all && fast[j] != 0;
    if (all) {
      P f = splat(kAsin.a[kAsinTerms - 1]);
      for (int k = kAsinTerms - 2; k >= 0; --k) f = f * sn2 + kAsin.a[k];
      phi = f * sv;
      t2 = dot(phi, phi);
      small = true;
      return;
    }
  }
  alignas(64) double rb[9][W], ph[3][W], tb[W];
  SOA_FOR3(i) SOA_FOR3(j) st(rb[3 * i + j], r.m[i][j]);
  small = true;
  for (int j = 0; j < W; ++j) {
    const double sv0 = 0.5 * (rb[7][j] - rb[5][j]), sv1 = 0.5 * (rb[2][j] - rb[6][j]),
                 sv2 = 0.5 * (rb[3][j] - rb[1][j]);
    const double sn = __builtin_sqrt(sv0 * sv0 + sv1 * sv1 + sv2 * sv2);
    const double cs = 0.5 * (rb[0][j] + rb[4][j] + rb[8][j] - 1.0);
    const double a = __builtin_atan2(sn, cs);
    double p[3];
    if (a < 1e-4) {
      const double c = 1.0 + sn * sn / 6.0 + 7.0 * sn * sn * sn * sn / 360.0;
      p[0] = c * sv0, p[1] = c * sv1, p[2] = c * sv2;
    } else if (a < 3.0) {
      const double c = a / sn;
      p[0] = c * sv0, p[1] = c * sv1, p[2] = c * sv2;
    } else {
      double rr[9];
      for (int i = 0; i < 9; ++i) rr[i] = rb[i][j];
      logmap_lane(rr, p);
    }
    ph[0][j] = p[0], ph[1][j] = p[1], ph[2][j] = p[2];
    tb[j] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    small = small && tb[j] < 0.09;
  }
  SOA_FOR3(i) phi.v[i] = ld(ph[i]);
  t2 = ld(tb);
}

// Rodrigues coefficients at t/2 (half_rotation) and the log-Jacobian k, k1 at t (from t^2)
SOA_INL void coeffs(P t2, bool small, Rc& rc, P& kk, P& k1) {
  if (small) {
    const P h2 = 0.25 * t2;
    series(kCos, h2, rc.c, rc.c1, rc.c2);
    series(kSin, h2, rc.s, rc.s1, rc.s2);
    series(kVers, h2, rc.b, rc.b1, rc.b2);
    kk = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
    k1 = 1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 / 5987520.0));
    return;
  }
  alignas(64) double o[11][W];
  for (int j = 0; j < W; ++j) {
    double r9[9], k2[2];
    const double t = __builtin_sqrt(t2[j]);
    rodrigues_lane(0.5 * t, r9);
    log_jacobian_lane(t, k2);
    for (int i = 0; i < 9; ++i) o[i][j] = r9[i];
    o[9][j] = k2[0], o[10][j] = k2[1];
  }
  rc = {ld(o[0]), ld(o[1]), ld(o[2]), ld(o[3]), ld(o[4]), ld(o[5]), ld(o[6]), ld(o[7]), ld(o[8])};
  kk = ld(o[9]);
  k1 = ld(o[10]);
}

// per-lane outputs: the element's energy, strain, gradient and the 6 distinct 3x3 blocks
enum : int {
  oE = 0, oS = 1, oGw = 7, oGal = 10, oGx = 13,  // grad_a = (-Gw, Gal), grad_b = (Gw, Gx) (world)
  oHww = 16, oHaa = 22, oHbb = 28,               // symmetric: 00 01 02 11 12 22
  oHwa = 34, oHwb = 43, oHab = 52,               // row-major
  kNout = 61
};
constexpr int kSymIdx[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

SOA_INL void st_sym(double (*o)[W], int at, const M3& m) {
  st(o[at + 0], m.m[0][0]);
  st(o[at + 1], m.m[0][1]);
  st(o[at + 2], m.m[0][2]);
  st(o[at + 3], m.m[1][1]);
  st(o[at + 4], m.m[1][2]);
  st(o[at + 5], m.m[2][2]);
}
SOA_INL void st33(double (*o)[W], int at, const M3& m) { SOA_FOR3(r) SOA_FOR3(c) st(o[at + 3 * r + c], m.m[r][c]); }
SOA_INL void st3(double (*o)[W], int at, const V3& v) { SOA_FOR3(i) st(o[at + i], v.v[i]); }

// element e-1's h_bb and grad_b, not yet written: diag[e] and grad[e] are stored once, as
// (h_bb(e-1) + h_aa(e)), the sums assemble made when it assigned and then added in memory
struct Carry {
  double hbb[36];
  double gb[6];
};

template <bool kMid, bool kHess>
SOA_INL double element_block(const Views& vw, const Block& b, Carry& cy) {
  const M3 A = mul(ld33(b, kMa), ld33(b, kFr));
  const M3 Bm = mul(ld33(b, kMb), ld33(b, kFr));
  const V3 u = tmv(A, ld3(b, kPb) - ld3(b, kPa));
  const M3 r = tmul(A, Bm);
  const P len = ld(b.in[kLen]);
  const Kpat K = ldk(b);

  // layer 2: strain s = (y, w), gradient wrt (u, xi) and the blocks mux, mxx, Muu (world)
  V3 y, w, fy, fw, gu, gx;
  M3 mux, mxx, Muu;
  if constexpr (!kMid) {
    y = u;
    y.v[0] -= len;
    w = vee_skew(r);
    kmul(K, y, w, fy, fw);
    M3 swx = eye(0.5 * trace(r)) - 0.5 * r;  // s_wx; s_yu = I, s_yx = 0
    gu = fy;
    gx = tmv(swx, fw);
    if constexpr (kHess) {
      // p = hat(fw) r^T / 2, h_xx = sym(p) - tr(p) I
      const M3 p = 0.5 * hat_mul(fw, transpose(r));
      mux = k12_times(K, swx);
      mxx = tmul(swx, diag_mul(K.kd2, swx)) + sym(p);
      add_diag(mxx, -trace(p));
      Muu = adat(A, K.kd1);
    }
  } else {
    V3 phi;
    P t;
    bool small;
    logmap_lanes(r, phi, t, small);
    Rc rc;
    P kk, k1;
    coeffs(t, small, rc, kk, k1);
    const V3 psi = splat(-0.5) * phi;
    // half rotation e = exp([psi]), eu = e u, jpsi = d(e u)/dpsi
    const P pp2 = dot(psi, psi);
    M3 e = rc.s * hat(psi) + rc.b * outer(psi, psi);
    add_diag(e, 1.0 - rc.b * pp2);
    const V3 eu = mv(e, u);
    y = eu;
    y.v[0] -= len;
    w = phi;
    kmul(K, y, w, fy, fw);
    const V3 pxu = cross(psi, u);
    const P pu = dot(psi, u);
    M3 jpsi = rc.c1 * outer(u, psi) + rc.s1 * outer(pxu, psi) - rc.s * hat(u) + (rc.b1 * pu) * outer(psi, psi) +
              rc.b * outer(psi, u);
    add_diag(jpsi, rc.b * pu);
    const P t2 = dot(phi, phi);
    M3 jinv = kk * outer(phi, phi) - 0.5 * hat(phi);
    add_diag(jinv, 1.0 - kk * t2);
    const M3 dy = -0.5 * jpsi;  // dy/dphi
    const M3 syx = mul(dy, jinv);
    gu = tmv(e, fy);
    gx = tmv(syx, fy) + tmv(jinv, fw);
    if constexpr (kHess) {
      // Hessians of fy . exp([psi]) u (half_rotation_hessian)
      const M3 pp = outer(psi, psi);
      const V3 uxf = cross(u, fy);
      const P fu = dot(fy, u), pw = dot(psi, uxf), pf = dot(psi, fy);
      const V3 q = pf * u + pu * fy;
      M3 hpp = (fu * rc.c2 + pw * rc.s2 + (pu * pf) * rc.b2) * pp + rc.s1 * (outer(psi, uxf) + outer(uxf, psi)) +
               rc.b1 * (outer(psi, q) + outer(q, psi)) + rc.b * (outer(u, fy) + outer(fy, u));
      add_diag(hpp, fu * rc.c1 + pw * rc.s1 + (pu * pf) * rc.b1);
      M3 hpu = rc.c1 * outer(psi, fy) + rc.s1 * outer(psi, cross(fy, psi)) - rc.s * hat(fy) + (rc.b1 * pf) * pp +
               rc.b * outer(fy, psi);
      add_diag(hpu, rc.b * pf);
      const V3 gphi = fw + tmv(dy, fy);
      // dinvjac(phi, gphi) = -hat(g)/2 + k (pg I + phi g^T - 2 g phi^T) + k1 (phi pg - t2 g) phi^T
      const P pg = dot(phi, gphi);
      M3 dj = kk * (outer(phi, gphi) - 2.0 * outer(gphi, phi)) + k1 * outer(pg * phi - t2 * gphi, phi) -
              0.5 * hat(gphi);
      add_diag(dj, kk * pg);
      const M3 hxx = tmul(jinv, mul(0.25 * hpp, jinv)) + 0.5 * hat(tmv(jinv, gphi)) + mul(dj, jinv);
      // h_ux = hphiu^T jinv with hphiu = -hpu / 2 (and hphiphi = hpp / 4 above)
      const M3 hux = tmul(-0.5 * hpu, jinv);
      const M3 t1 = diag_mul(K.kd1, syx) + k12_times(K, jinv);
      mux = tmul(e, t1) + hux;
      mxx = tmul(syx, t1) + tmul(jinv, k12t_times(K, syx) + diag_mul(K.kd2, jinv)) + sym(hxx);
      Muu = adat(mult(A, e), K.kd1);  // (A e^T) diag(kd1) (A e^T)^T
    }
  }

  alignas(64) double o[kNout][W];
  {
    const P energy = 0.5 * (y.v[0] * fy.v[0] + y.v[1] * fy.v[1] + y.v[2] * fy.v[2] + w.v[0] * fw.v[0] +
                            w.v[1] * fw.v[1] + w.v[2] * fw.v[2]);
    st(o[oE], energy);
    st3(o, oS, y);
    st3(o, oS + 3, w);
  }
  // layer 1 in world: g_w = gu, g_alpha = gu x u - gx, g_beta = gx
  const V3 guw = mv(A, gu), gxw = mv(A, gx);
  st3(o, oGw, guw);
  st3(o, oGal, mv(A, cross(gu, u) - gx));
  st3(o, oGx, gxw);
  if constexpr (kHess) {
    const M3 Mux = mult(mul(A, mux), A);
    const M3 Mxx = mult(mul(A, mxx), A);
    const V3 uw = mv(A, u);
    const M3 Q = mul_hat(Muu, uw);      // Muu U
    const M3 Pm = -1.0 * hat_mul(uw, Mux);  // U^T Mux
    const M3 Hwa = Q - Mux - hat(guw);
    M3 Haa = sym(-1.0 * hat_mul(uw, Q) - Pm - transpose(Pm) + Mxx) + 0.5 * (outer(guw, uw) + outer(uw, guw));
    add_diag(Haa, -dot(gu, u));
    const M3 Hab = Pm - Mxx + 0.5 * hat(gxw);
    if (kTransposes && b.nlane == W) {
      // whole block: the three 6x6 blocks per lane built as packs, diag[e] = h_bb(e-1) + h_aa(e)
      // with h_bb(e-1) from the lane below (lane 0: the carry), transposed to the elements
      const M3 Hbb = sym(Mxx);
      P am[36], om[36], bm[36], dm[36];
      SOA_FOR3(c) SOA_FOR3(rr) {
        const int lo3 = rr < c ? rr : c, hi3 = rr < c ? c : rr;  // symmetric blocks: upper triangle
        const P hww = Muu.m[lo3][hi3];
        am[rr + 6 * c] = hww;
        am[rr + 6 * (c + 3)] = -Hwa.m[rr][c];
        am[rr + 3 + 6 * c] = -Hwa.m[c][rr];
        am[rr + 3 + 6 * (c + 3)] = Haa.m[lo3][hi3];
        om[rr + 6 * c] = -hww;
        om[rr + 6 * (c + 3)] = -Mux.m[rr][c];
        om[rr + 3 + 6 * c] = Hwa.m[c][rr];
        om[rr + 3 + 6 * (c + 3)] = Hab.m[rr][c];
        bm[rr + 6 * c] = hww;
        bm[rr + 6 * (c + 3)] = Mux.m[rr][c];
        bm[rr + 3 + 6 * c] = Mux.m[c][rr];
        bm[rr + 3 + 6 * (c + 3)] = Hbb.m[lo3][hi3];
      }
      for (int i = 0; i < 36; ++i) {
        dm[i] = shift_in(bm[i], cy.hbb[i]) + am[i];
        cy.hbb[i] = bm[i][W - 1];
      }
      store36(dm, vw.diag, vw.blk_stride, b.e[0]);
      store36(om, vw.off, vw.blk_stride, b.e[0]);
    } else {
      st_sym(o, oHww, Muu);
      st_sym(o, oHaa, Haa);
      st_sym(o, oHbb, sym(Mxx));
      st33(o, oHwa, Hwa);
      st33(o, oHwb, Mux);
      st33(o, oHab, Hab);
    }
  }

  // scatter in element order (the sums of element_eval + assemble)
  double esum = 0.0;
  for (int j = 0; j < b.nlane; ++j) {
    const int e = b.e[j];
    esum += o[oE][j];
    vw.energy[e] = o[oE][j];
    double* sv = vw.strain + static_cast<long>(e) * vw.vec_stride;
    for (int i = 0; i < 6; ++i) sv[i] = o[oS + i][j];
    double* ga = vw.grad + static_cast<long>(e) * vw.vec_stride;
    SOA_FOR3(i) {
      ga[i] = cy.gb[i] - o[oGw + i][j];
      ga[i + 3] = cy.gb[i + 3] + o[oGal + i][j];
      cy.gb[i] = o[oGw + i][j];
      cy.gb[i + 3] = o[oGx + i][j];
    }
    if (kHess && !(kTransposes && b.nlane == W)) {
      double* da = vw.diag + static_cast<long>(e) * vw.blk_stride;
      double* of = vw.off + static_cast<long>(e) * vw.blk_stride;
      SOA_FOR3(c) SOA_FOR3(rr) {
        const double hww = o[oHww + kSymIdx[rr][c]][j];
        const double hwa = o[oHwa + 3 * rr + c][j], hwa_t = o[oHwa + 3 * c + rr][j];
        const double hwb = o[oHwb + 3 * rr + c][j], hwb_t = o[oHwb + 3 * c + rr][j];
        da[rr + 6 * c] = cy.hbb[rr + 6 * c] + hww;
        da[rr + 6 * (c + 3)] = cy.hbb[rr + 6 * (c + 3)] - hwa;
        da[rr + 3 + 6 * c] = cy.hbb[rr + 3 + 6 * c] - hwa_t;
        da[rr + 3 + 6 * (c + 3)] = cy.hbb[rr + 3 + 6 * (c + 3)] + o[oHaa + kSymIdx[rr][c]][j];
        of[rr + 6 * c] = -hww;
        of[rr + 6 * (c + 3)] = -hwb;
        of[rr + 3 + 6 * c] = hwa_t;
        of[rr + 3 + 6 * (c + 3)] = o[oHab + 3 * rr + c][j];
        cy.hbb[rr + 6 * c] = hww;
        cy.hbb[rr + 6 * (c + 3)] = hwb;
        cy.hbb[rr + 3 + 6 * c] = hwb_t;
        cy.hbb[rr + 3 + 6 * (c + 3)] = o[oHbb + kSymIdx[rr][c]][j];
      }
    }
  }
  return esum;
}

template <bool kMid>
SOA_INL double energy_block(const Views& vw, int e0, int hi) {
  Block b;
  gather(vw, e0, hi, b);
  const M3 A = mul(ld33(b, kMa), ld33(b, kFr));
  const M3 Bm = mul(ld33(b, kMb), ld33(b, kFr));
  const V3 u = tmv(A, ld3(b, kPb) - ld3(b, kPa));
  const M3 r = tmul(A, Bm);
  const P len = ld(b.in[kLen]);
  const Kpat K = ldk(b);
  V3 y, w, fy, fw;
  if constexpr (!kMid) {
    y = u;
    w = vee_skew(r);
  } else {
    P t;
    bool small;
    logmap_lanes(r, w, t, small);
    P s, bb;
    if (small) {
      const P h2 = 0.25 * t;  // t holds t^2
      P d1, d2;
      series(kSin, h2, s, d1, d2);
      series(kVers, h2, bb, d1, d2);
    } else {
      alignas(64) double o[2][W];
      for (int j = 0; j < W; ++j) {
        double r9[9];
        rodrigues_lane(0.5 * __builtin_sqrt(t[j]), r9);
        o[0][j] = r9[3], o[1][j] = r9[6];
      }
      s = ld(o[0]);
      bb = ld(o[1]);
    }
    const V3 psi = splat(-0.5) * w;
    M3 e = s * hat(psi) + bb * outer(psi, psi);
    add_diag(e, 1.0 - bb * dot(psi, psi));
    y = mv(e, u);
  }
  y.v[0] -= len;
  kmul(K, y, w, fy, fw);
  alignas(64) double o[W];
  st(o, 0.5 * (dot(y, fy) + dot(w, fw)));
  double esum = 0.0;
  for (int j = 0; j < b.nlane; ++j) esum += o[j];
  return esum;
}

}  // namespace

double assemble(const Views& v, int midpoint, int lo, int hi, int hessian) {
  double e = 0.0;
  Carry cy;
  const double* g0 = v.grad + static_cast<long>(lo) * v.vec_stride;
  for (int i = 0; i < 6; ++i) cy.gb[i] = g0[i];
  if (hessian) {
    const double* d0 = v.diag + static_cast<long>(lo) * v.blk_stride;
    for (int i = 0; i < 36; ++i) cy.hbb[i] = d0[i];
  }
  // double-buffered gather: block k + 1 is gathered before block k is computed, so that its
  // vector loads never wait on the gather's scalar stores (store forwarding cannot combine them)
  Block b[2];
  gather(v, lo, hi, b[0]);
  for (int e0 = lo, k = 0; e0 < hi; e0 += W, ++k) {
    if (e0 + W < hi) gather(v, e0 + W, hi, b[(k + 1) & 1]);
    const Block& cur = b[k & 1];
    if (midpoint)
      e += hessian ? element_block<true, true>(v, cur, cy) : element_block<true, false>(v, cur, cy);
    else
      e += hessian ? element_block<false, true>(v, cur, cy) : element_block<false, false>(v, cur, cy);
  }
  double* gh = v.grad + static_cast<long>(hi) * v.vec_stride;
  for (int i = 0; i < 6; ++i) gh[i] = cy.gb[i];
  if (hessian) {
    double* dh = v.diag + static_cast<long>(hi) * v.blk_stride;
    for (int i = 0; i < 36; ++i) dh[i] = cy.hbb[i];
  }
  return e;
}

double energy(const Views& v, int midpoint, int lo, int hi) {
  double e = 0.0;
  for (int e0 = lo; e0 < hi; e0 += W) e += midpoint ? energy_block<true>(v, e0, hi) : energy_block<false>(v, e0, hi);
  return e;
}

}  // namespace cathlab::rod::soa::CATHLAB_SOA_NS
