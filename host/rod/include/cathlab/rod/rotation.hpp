// rotation — SO(3) helpers for the rod: hat/vee, exact exponential and logarithm maps, and the
// scalar coefficient functions (with series near zero) that their derivatives need.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cathlab::rod {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// [w]x: the skew matrix with hat(w) * v = w x v
inline Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

// vector of the skew part of m: vee((m - m^T)/2)
inline Vec3 vee_skew(const Mat3& m) {
  return 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// exp([w]x) by Rodrigues' formula, accurate for all angles
Mat3 expmap(const Vec3& w);

// rotation vector of r (|result| in [0, pi]); robust near 0 and near pi
Vec3 logmap(const Mat3& r);

// m <- exp([dphi]x) m, followed by one first-order polar correction so that ||m^T m - I||
// stays at round-off level however many updates are applied
void rotate_left(Mat3& m, const Vec3& dphi);

// coefficients of exp: a(t) = cos t, s(t) = sin t / t, b(t) = (1 - cos t)/t^2, each with
// F1 = F'(t)/t and F2 = F1'(t)/t (what gradients/Hessians in the rotation vector need)
struct RodriguesCoeffs {
  double c, c1, c2;  // cos
  double s, s1, s2;  // sin t / t
  double b, b1, b2;  // (1 - cos t)/t^2
};
RodriguesCoeffs rodrigues_coeffs(double t);

// coefficient of the inverse left Jacobian J_l^{-1}(phi) = I - [phi]/2 + k(t) [phi]^2,
// k(t) = 1/t^2 - cot(t/2)/(2t), with k1 = k'(t)/t
struct LogJacobianCoeffs {
  double k, k1;
};
LogJacobianCoeffs log_jacobian_coeffs(double t);

// J_l^{-1}(phi): exp(xi) exp(phi) = exp(phi + J_l^{-1}(phi) xi + O(xi^2))
Mat3 left_jacobian_inverse(const Vec3& phi);

}  // namespace cathlab::rod
