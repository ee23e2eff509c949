// element — strain variants (layer 2) and the shared chain rule to node DOFs (layer 1).
// Derivations are in element.hpp; every block is checked against finite differences in
// tests/rod/element_test.cpp.
#include "element.hpp"

#include <cmath>

#include "element_soa.hpp"

namespace cathlab::rod::detail {

namespace {

inline Mat3 sym(const Mat3& m) { return 0.5 * (m + m.transpose()); }

// k12 m and k12^T m for that pattern (k12 = K's top-right block: (1,2) = K(1,5), (2,1) = K(2,4))
inline Mat3 k12_times(const Mat6& k, const Mat3& m) {
  Mat3 r;
  r.row(0).setZero();
  r.row(1) = k(1, 5) * m.row(2);
  r.row(2) = k(2, 4) * m.row(1);
  return r;
}
inline Mat3 k12t_times(const Mat6& k, const Mat3& m) {
  Mat3 r;
  r.row(0).setZero();
  r.row(1) = k(2, 4) * m.row(2);
  r.row(2) = k(1, 5) * m.row(1);
  return r;
}

// D(g) = d(J_l^{-1}(phi)^T g)/dphi, J_l^{-T} g = g + phi x g / 2 + k (phi (phi.g) - t^2 g)
inline Mat3 dinvjac(const Vec3& phi, const Vec3& g, const LogJacobianCoeffs& kc) {
  const double pg = phi.dot(g), t2 = phi.squaredNorm();
  Mat3 d = -0.5 * hat(g);
  d += kc.k * (pg * Mat3::Identity() + phi * g.transpose() - 2.0 * g * phi.transpose());
  d += kc.k1 * (phi * pg - t2 * g) * phi.transpose();
  return d;
}

struct Layer2 {
  Vec6 s;
  Mat3 s_yu, s_yx, s_wx;  // Jacobian blocks (s_wu = 0)
  Mat3 h_ux, h_xx;        // contracted Hessian blocks (h_uu = 0)
};

// exp([psi]) u and its first/second derivatives in psi contracted as needed
struct HalfRot {
  Mat3 e;       // exp([psi])
  Vec3 eu;      // exp([psi]) u
  Mat3 jpsi;    // d(exp([psi]) u)/dpsi
};

inline HalfRot half_rotation(const Vec3& psi, const Vec3& u, const RodriguesCoeffs& rc) {
  HalfRot h;
  const Mat3 P = hat(psi);
  // [psi]^2 = psi psi^T - |psi|^2 I (no 3x3 product)
  h.e = Mat3::Identity() + rc.s * P + rc.b * (psi * psi.transpose() - psi.squaredNorm() * Mat3::Identity());
  h.eu = h.e * u;
  const Vec3 pxu = psi.cross(u);
  const double pu = psi.dot(u);
  h.jpsi = rc.c1 * u * psi.transpose() + rc.s1 * pxu * psi.transpose() - rc.s * hat(u) +
           rc.b1 * pu * psi * psi.transpose() + rc.b * (psi * u.transpose() + pu * Mat3::Identity());
  return h;
}

// Hessians of h = f . exp([psi]) u: (psi, psi) and (psi, u)
inline void half_rotation_hessian(const Vec3& psi, const Vec3& u, const Vec3& f, const RodriguesCoeffs& rc,
                                  Mat3& hpp, Mat3& hpu) {
  const Mat3 I = Mat3::Identity();
  const Mat3 pp = psi * psi.transpose();
  const Vec3 uxf = u.cross(f);
  const double fu = f.dot(u), pw = psi.dot(uxf), pu = psi.dot(u), pf = psi.dot(f);
  const Vec3 q = pf * u + pu * f;
  hpp = fu * (rc.c1 * I + rc.c2 * pp) + pw * (rc.s1 * I + rc.s2 * pp) +
        rc.s1 * (psi * uxf.transpose() + uxf * psi.transpose()) + pu * pf * (rc.b1 * I + rc.b2 * pp) +
        rc.b1 * (psi * q.transpose() + q * psi.transpose()) + rc.b * (u * f.transpose() + f * u.transpose());
  hpu = rc.c1 * psi * f.transpose() + rc.s1 * psi * f.cross(psi).transpose() - rc.s * hat(f) +
        rc.b1 * pf * pp + rc.b * (pf * I + f * psi.transpose());
}

// layer 2: strain, Jacobian, and (if f != nullptr) Hessian of f . s
void layer2(Variant v, double l, const Vec3& u, const Mat3& r, const Mat6* k, Layer2& o, bool hessian) {
  const Mat3 I = Mat3::Identity();
  const Vec3 d(l, 0.0, 0.0);
  if (v == Variant::paper) {
    o.s.head<3>() = u - d;
    o.s.tail<3>() = vee_skew(r);
    if (!hessian) return;
    o.s_yu = I;
    o.s_yx.setZero();
    o.s_wx = 0.5 * (r.trace() * I - r);
    const Vec6 f = kmul(*k, o.s);
    const Mat3 p = 0.5 * hat(f.tail<3>()) * r.transpose();
    o.h_ux.setZero();
    o.h_xx = sym(p) - p.trace() * I;
    return;
  }
  const Vec3 phi = logmap(r);
  const double t = phi.norm();
  if (v == Variant::leftlog) {
    o.s.head<3>() = u - d;
    o.s.tail<3>() = phi;
    if (!hessian) return;
    const LogJacobianCoeffs kc = log_jacobian_coeffs(t);
    const Mat3 jinv = I - 0.5 * hat(phi) + kc.k * (phi * phi.transpose() - t * t * I);
    o.s_yu = I;
    o.s_yx.setZero();
    o.s_wx = jinv;
    const Vec6 f = kmul(*k, o.s);
    const Vec3 gw = f.tail<3>();
    o.h_ux.setZero();
    o.h_xx = sym(0.5 * hat(jinv.transpose() * gw) + dinvjac(phi, gw, kc) * jinv);
    return;
  }
  // midpoint: y = exp(-[phi]/2) u - d
  const Vec3 psi = -0.5 * phi;
  const RodriguesCoeffs rc = rodrigues_coeffs(0.5 * t);
  const HalfRot hr = half_rotation(psi, u, rc);
  o.s.head<3>() = hr.eu - d;
  o.s.tail<3>() = phi;
  if (!hessian) return;
  const LogJacobianCoeffs kc = log_jacobian_coeffs(t);
  const Mat3 jinv = I - 0.5 * hat(phi) + kc.k * (phi * phi.transpose() - t * t * I);
  const Mat3 dy_dphi = -0.5 * hr.jpsi;
  o.s_yu = hr.e;
  o.s_yx = dy_dphi * jinv;
  o.s_wx = jinv;
  const Vec6 f = kmul(*k, o.s);
  const Vec3 fy = f.head<3>(), fw = f.tail<3>();
  Mat3 hpp, hpu;
  half_rotation_hessian(psi, u, fy, rc, hpp, hpu);
  const Mat3 hphiphi = 0.25 * hpp;
  const Mat3 hphiu = -0.5 * hpu;
  const Vec3 gphi = fw + dy_dphi.transpose() * fy;
  o.h_ux = (jinv.transpose() * hphiu).transpose();
  o.h_xx = sym(jinv.transpose() * hphiphi * jinv + 0.5 * hat(jinv.transpose() * gphi) + dinvjac(phi, gphi, kc) * jinv);
}

}  // namespace

Vec6 kmul(const Mat6& k, const Vec6& s) {
  Vec6 f;
  f[0] = k(0, 0) * s[0];
  f[1] = k(1, 1) * s[1] + k(1, 5) * s[5];
  f[2] = k(2, 2) * s[2] + k(2, 4) * s[4];
  f[3] = k(3, 3) * s[3];
  f[4] = k(4, 2) * s[2] + k(4, 4) * s[4];
  f[5] = k(5, 1) * s[1] + k(5, 5) * s[5];
  return f;
}

Vec6 element_strain(Variant v, const ElementProps& ep, const Vec3& pa, const Vec3& pb, const Mat3& ma,
                    const Mat3& mb) {
  const Mat3 a = ma * ep.frame;
  const Mat3 b = mb * ep.frame;
  Layer2 o;
  layer2(v, ep.length, a.transpose() * (pb - pa), a.transpose() * b, nullptr, o, false);
  return o.s;
}

void element_eval(Variant v, const ElementProps& ep, const Vec3& pa, const Vec3& pb, const Mat3& ma,
                  const Mat3& mb, bool hessian, ElementEval& out, bool geometric) {
  const Mat3 a = ma * ep.frame;
  const Mat3 b = mb * ep.frame;
  const Vec3 u = a.transpose() * (pb - pa);
  const Mat3 r = a.transpose() * b;
  Layer2 o;
  layer2(v, ep.length, u, r, &ep.k, o, true);
  const Vec6 f = kmul(ep.k, o.s);
  out.strain = o.s;
  out.energy = 0.5 * o.s.dot(f);
  // gradient wrt (u, xi)
  const Vec3 fy = f.head<3>(), fw = f.tail<3>();
  const Vec3 gu = o.s_yu.transpose() * fy;
  const Vec3 gx = o.s_yx.transpose() * fy + o.s_wx.transpose() * fw;
  // layer 1: gradient wrt (w, alpha, beta)
  const Vec3 g_w = gu;
  const Vec3 g_al = gu.cross(u) - gx;
  const Vec3 g_be = gx;
  out.grad_a.head<3>() = -(a * g_w);
  out.grad_a.tail<3>() = a * g_al;
  out.grad_b.head<3>() = a * g_w;
  out.grad_b.tail<3>() = a * g_be;
  if (!hessian) return;
  // M = S^T K S + H2 in (u, xi), by 3x3 blocks (S_wu = 0; paper/leftlog have S_yu = I, S_yx = 0),
  // with K's pattern: k11 = diag(kd1), k22 = diag(kd2), k12 two entries (kmul above)
  const Vec3 kd1(ep.k(0, 0), ep.k(1, 1), ep.k(2, 2)), kd2(ep.k(3, 3), ep.k(4, 4), ep.k(5, 5));
  Mat3 mux, mxx, Muu;
  if (v == Variant::midpoint) {
    const Mat3 t1 = kd1.asDiagonal() * o.s_yx + k12_times(ep.k, o.s_wx);
    mux.noalias() = o.s_yu.transpose() * t1;
    mxx.noalias() = o.s_yx.transpose() * t1 + o.s_wx.transpose() * (k12t_times(ep.k, o.s_yx) + kd2.asDiagonal() * o.s_wx);
    const Mat3 bm = a * o.s_yu.transpose();  // A S_yu^T: Muu = A S_yu^T k11 S_yu A^T
    Muu.noalias() = (bm * kd1.asDiagonal()) * bm.transpose();
  } else {
    mux = k12_times(ep.k, o.s_wx);
    mxx.noalias() = o.s_wx.transpose() * (kd2.asDiagonal() * o.s_wx);
    Muu.noalias() = (a * kd1.asDiagonal()) * a.transpose();
  }
  const double gk = geometric ? 1.0 : 0.0;
  if (geometric) {
    mux += o.h_ux;
    mxx += o.h_xx;
  }
  // to world first: w = A^T (dp_b - dp_a), alpha = A^T a, beta = A^T b, so every layer-1 block
  // is A (.) A^T of one built from muu, mux, mxx, hat(u), gu, gx; conjugating those three and
  // the vectors (A u = p_b - p_a) and combining in world costs 9 3x3 products instead of 18
  const Mat3 Mux = a * mux * a.transpose();
  const Mat3 Mxx = a * mxx * a.transpose();
  const Vec3 uw = a * u, guw = a * gu, gxw = a * gx;
  const Mat3 U = hat(uw);
  const Mat3 I = Mat3::Identity();
  const Mat3 Q = Muu * U;                // muu U
  const Mat3 P = U.transpose() * Mux;    // U^T mux (and its transpose mxu U)
  // layer 1 blocks in (w, alpha, beta)
  const Mat3 Hww = Muu;
  const Mat3 Hwa = Q - Mux + gk * hat(guw).transpose();
  const Mat3 Hwb = Mux;
  const Mat3 Haa = sym(Mat3(U.transpose() * Q - P - P.transpose() + Mxx)) +
                   gk * (0.5 * (guw * uw.transpose() + uw * guw.transpose()) - gu.dot(u) * I);
  const Mat3 Hab = P - Mxx + gk * 0.5 * hat(gxw);
  const Mat3 Hbb = sym(Mxx);
  // straight into the caller's matrix blocks when given (assembly), else into out.h_*
  Mat6& haa = out.add_aa ? *out.add_aa : out.h_aa;
  Mat6& hab = out.set_ab ? *out.set_ab : out.h_ab;
  Mat6& hbb = out.set_bb ? *out.set_bb : out.h_bb;
  if (out.add_aa) {
    haa.topLeftCorner<3, 3>() += Hww;
    haa.topRightCorner<3, 3>() -= Hwa;
    haa.bottomLeftCorner<3, 3>() -= Hwa.transpose();
    haa.bottomRightCorner<3, 3>() += Haa;
  } else {
    haa.topLeftCorner<3, 3>() = Hww;
    haa.topRightCorner<3, 3>() = -Hwa;
    haa.bottomLeftCorner<3, 3>() = -Hwa.transpose();
    haa.bottomRightCorner<3, 3>() = Haa;
  }
  hab.topLeftCorner<3, 3>() = -Hww;
  hab.topRightCorner<3, 3>() = -Hwb;
  hab.bottomLeftCorner<3, 3>() = Hwa.transpose();
  hab.bottomRightCorner<3, 3>() = Hab;
  hbb.topLeftCorner<3, 3>() = Hww;
  hbb.topRightCorner<3, 3>() = Hwb;
  hbb.bottomLeftCorner<3, 3>() = Hwb.transpose();
  hbb.bottomRightCorner<3, 3>() = Hbb;
}

}  // namespace cathlab::rod::detail

namespace cathlab::rod::soa {

// the packed kernel's per-lane fallbacks: the scalar reference functions themselves
void logmap_lane(const double* r, double* phi) {
  Mat3 m;
  m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  const Vec3 p = logmap(m);
  phi[0] = p[0], phi[1] = p[1], phi[2] = p[2];
}
void rodrigues_lane(double t, double* o) {
  const RodriguesCoeffs c = rodrigues_coeffs(t);
  const double v[9] = {c.c, c.c1, c.c2, c.s, c.s1, c.s2, c.b, c.b1, c.b2};
  for (int i = 0; i < 9; ++i) o[i] = v[i];
}
void log_jacobian_lane(double t, double* o) {
  const LogJacobianCoeffs c = log_jacobian_coeffs(t);
  o[0] = c.k, o[1] = c.k1;
}

}  // namespace cathlab::rod::soa
