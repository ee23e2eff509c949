// rotation — exact exp/log on SO(3) and the series-guarded coefficient functions.
#include "cathlab/rod/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace cathlab::rod {

namespace {

// below this angle the closed forms lose digits to cancellation; the series (even powers,
// terms up to t^24) are exact to round-off there
constexpr double kSeriesAngle = 1.0;

constexpr int kTerms = 11;  // t^20/22! < 1e-21 for t < 1

// coefficient tables of F = sum a_k t^2k, F1 = sum 2k a_k t^(2k-2), F2 = sum 2k(2k-2) a_k t^(2k-4)
struct SeriesTable {
  double f[kTerms], f1[kTerms], f2[kTerms];
};
constexpr SeriesTable make_table(int offset) {  // a_k = (-1)^k / (2k + offset)!
  SeriesTable t{};
  for (int k = 0; k < kTerms; ++k) {
    double fact = 1.0;
    for (int i = 2; i <= 2 * k + offset; ++i) fact *= i;
    const double a = ((k % 2 == 0) ? 1.0 : -1.0) / fact;
    t.f[k] = a;
    t.f1[k] = 2.0 * k * a;
    t.f2[k] = 2.0 * k * (2.0 * k - 2.0) * a;
  }
  return t;
}
constexpr SeriesTable kCos = make_table(0), kSin = make_table(1), kVers = make_table(2);

inline void eval_series(const SeriesTable& tb, double t2, double& f, double& f1, double& f2) {
  // horner in t^2; f1 starts at k = 1, f2 at k = 2
  f = 0.0, f1 = 0.0, f2 = 0.0;
  for (int k = kTerms - 1; k >= 0; --k) f = f * t2 + tb.f[k];
  for (int k = kTerms - 1; k >= 1; --k) f1 = f1 * t2 + tb.f1[k];
  for (int k = kTerms - 1; k >= 2; --k) f2 = f2 * t2 + tb.f2[k];
}

}  // namespace

RodriguesCoeffs rodrigues_coeffs(double t) {
  RodriguesCoeffs r{};
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    eval_series(kCos, t2, r.c, r.c1, r.c2);
    eval_series(kSin, t2, r.s, r.s1, r.s2);
    eval_series(kVers, t2, r.b, r.b1, r.b2);
    return r;
  }
  const double st = std::sin(t), ct = std::cos(t);
  const double t2 = t * t, t3 = t2 * t, t4 = t2 * t2, t5 = t4 * t, t6 = t3 * t3;
  r.c = ct;
  r.s = st / t;
  r.b = (1.0 - ct) / t2;
  r.c1 = -st / t;
  r.s1 = (t * ct - st) / t3;
  r.b1 = (t * st - 2.0 * (1.0 - ct)) / t4;
  r.c2 = -r.s1;
  r.s2 = (3.0 * st - 3.0 * t * ct - t2 * st) / t5;
  r.b2 = (t2 * ct - 5.0 * t * st + 8.0 - 8.0 * ct) / t6;
  return r;
}

LogJacobianCoeffs log_jacobian_coeffs(double t) {
  if (t < 0.3) {
    // k = 1/12 + t^2/720 + t^4/30240 + t^6/1209600 + t^8/47900160 (cot series)
    const double t2 = t * t;
    const double k = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
    const double k1 = 1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0 + t2 / 5987520.0));
    return {k, k1};
  }
  const double h = 0.5 * t;
  const double cot = std::cos(h) / std::sin(h);
  const double sh = std::sin(h);
  const double k = 1.0 / (t * t) - cot / (2.0 * t);
  const double dk = -2.0 / (t * t * t) + cot / (2.0 * t * t) + 1.0 / (4.0 * t * sh * sh);
  return {k, dk / t};
}

Mat3 expmap(const Vec3& w) {
  const double t = w.norm();
  const RodriguesCoeffs k = rodrigues_coeffs(t);
  const Mat3 W = hat(w);
  return Mat3::Identity() + k.s * W + k.b * W * W;
}

Vec3 logmap(const Mat3& r) {
  const Vec3 sv = vee_skew(r);  // sin(t) * axis
  const double sn = sv.norm();
  const double cs = 0.5 * (r.trace() - 1.0);
  const double t = std::atan2(sn, cs);
  if (t < 1e-4) {
    // t / sin t = 1 + t^2/6 + 7 t^4/360
    return (1.0 + sn * sn / 6.0 + 7.0 * sn * sn * sn * sn / 360.0) * sv;
  }
  if (t < 3.0) return (t / sn) * sv;
  // near pi: the axis from the symmetric part, r + r^T = 2 cos t I + 2 (1 - cos t) a a^T
  const Mat3 sym = 0.5 * (r + r.transpose()) - cs * Mat3::Identity();
  int j = 0;
  sym.diagonal().maxCoeff(&j);
  Vec3 a = sym.col(j) / std::sqrt(std::max(sym(j, j), 1e-300));
  a.normalize();
  if (a.dot(sv) < 0.0) a = -a;
  return t * a;
}

void rotate_left(Mat3& m, const Vec3& dphi) {
  m = expmap(dphi) * m;
  // m <- m (3 I - m^T m)/2: one Newton step toward the polar factor
  const Mat3 e = m.transpose() * m;
  m = m * (1.5 * Mat3::Identity() - 0.5 * e);
}

Mat3 left_jacobian_inverse(const Vec3& phi) {
  const LogJacobianCoeffs k = log_jacobian_coeffs(phi.norm());
  const Mat3 P = hat(phi);
  return Mat3::Identity() - 0.5 * P + k.k * P * P;
}

}  // namespace cathlab::rod
