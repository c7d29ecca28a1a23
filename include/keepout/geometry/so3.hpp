#pragma once
// SO(3) and so(3) primitives on fixed-size Eigen types.
//
// Jacobian convention (used everywhere in keepout): perturbations are
// body-frame, R -> R exp(d^). A Jacobian J_out_wrt_in satisfies
// d(out) = J_out_wrt_in * d for d the body-frame rotation vector [rad].
//
// Hat map: the standard one, x^ v = x cross v (ERRATA E1: the paper prints a
// sign typo in its Notation section).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "keepout/platform.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

// The control path (potential, sliding variable, laws, filter) is templated
// on its scalar T, float or double (docs/precision.md); everything else is
// double. Vec3 and Mat3 are the double types.
template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3T = Eigen::Matrix<T, 3, 3>;
using Vec3 = Vec3T<double>;
using Mat3 = Mat3T<double>;
using Quat = Eigen::Quaterniond;

/// x^ = [0 -x3 x2; x3 0 -x1; -x2 x1 0]. Domain: any x (any scalar).
template <typename Derived>
Mat3T<typename Derived::Scalar> hat(const Eigen::MatrixBase<Derived>& x) {
  using T = typename Derived::Scalar;
  Mat3T<T> m;
  m << T(0), -x.z(), x.y(), x.z(), T(0), -x.x(), -x.y(), x.x(), T(0);
  return m;
}

/// Inverse of hat on the skew part: vee(A) = (A32, A13, A21) for skew A.
/// For a general A it reads the lower-left entries; use vee(A - A^T) / 2 for
/// the skew part of an arbitrary matrix.
inline Vec3 vee(const Mat3& a) { return Vec3(a(2, 1), a(0, 2), a(1, 0)); }

/// (A - A^T)^vee, written out so no temporary matrix is formed.
template <typename Derived>
Vec3T<typename Derived::Scalar> veeAntisym(const Eigen::MatrixBase<Derived>& a) {
  return Vec3T<typename Derived::Scalar>(a(2, 1) - a(1, 2), a(0, 2) - a(2, 0), a(1, 0) - a(0, 1));
}

/// The angle between two directions in [0, pi] [rad], atan2(|a x b|, a . b):
/// accurate at every angle, where acos loses half the digits near 0 and pi.
/// Domain: a, b non-zero (any norms; the angle does not depend on them).
template <typename T>
T angleBetween(const Vec3T<T>& a, const Vec3T<T>& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

namespace so3 {

/// exp(phi^) by Rodrigues' formula, series below tol::kSmallAngle.
/// Domain: any finite phi [rad]. The result is orthogonal to ~1 ulp.
KEEPOUT_ALWAYS_INLINE Mat3 exp(const Vec3& phi) {
  const double th2 = phi.squaredNorm();
  double a, b;  // R = I + a phi^ + b phi^2
  // The branch tests th^2, so that the series (the integrator's usual
  // case) takes no square root.
  if (th2 < tol::kSmallAngle * tol::kSmallAngle) {
    // In two halves joined by t^4 (Estrin's scheme), with the coefficients
    // as constants: four dependent operations after t^2, where the nested
    // form took a division and five, on the integrator's critical path.
    const double th4 = th2 * th2;
    a = (1.0 - th2 * (1.0 / 6.0)) + th4 * (1.0 / 120.0 - th2 * (1.0 / 5040.0));    // 1 - t^2/6 + t^4/120 - t^6/5040
    b = (0.5 - th2 * (1.0 / 24.0)) + th4 * (1.0 / 720.0 - th2 * (1.0 / 40320.0));  // 1/2 - t^2/24 + t^4/720 - t^6/40320
  } else {
    const double th = std::sqrt(th2);
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th2;
  }
  // I + a phi^ + b phi^2 entry by entry, with phi^2 = phi phi^T - th^2 I
  // (its diagonal as -(y^2 + z^2) etc., without cancellation). Written out
  // because Eigen's packets over a comma-initialised hat(phi) stall on
  // store forwarding, which made this the costliest line of an RK4 step.
  const double x = phi.x(), y = phi.y(), z = phi.z();
  const double bxy = b * x * y, bxz = b * x * z, byz = b * y * z;
  const double ax = a * x, ay = a * y, az = a * z;
  Mat3 R;
  R << 1.0 - b * (y * y + z * z), bxy - az, bxz + ay,  //
      bxy + az, 1.0 - b * (x * x + z * z), byz - ax,   //
      bxz - ay, byz + ax, 1.0 - b * (x * x + y * y);
  return R;
}

/// log(R)^vee, the rotation vector of angle in [0, pi].
/// Domain: R in SO(3) (orthogonal to ~1e-12). Accurate near 0 (series) and
/// near pi (axis from the symmetric part, sign from the skew part).
inline Vec3 log(const Mat3& R) {
  const Vec3 v = veeAntisym(R);  // 2 sin(th) u
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double sin_th = 0.5 * v.norm();
  if (1.0 + c > tol::kNearPiCos) {
    const double th = std::atan2(sin_th, c);
    if (th < tol::kSmallAngle) {
      // th / (2 sin th) = 1/2 + th^2/12 + 7 th^4/720 + 31 th^6/30240
      const double th2 = th * th;
      return (0.5 + th2 * (1.0 / 12.0 + th2 * (7.0 / 720.0 + th2 * (31.0 / 30240.0)))) * v;
    }
    return (th / (2.0 * sin_th)) * v;
  }
  // Near pi: (R + R^T)/2 = c I + (1 - c) u u^T. Take the column of largest
  // diagonal for the axis, then fix its sign with v.
  const Mat3 B = 0.5 * (R + R.transpose()) - c * Mat3::Identity();
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Vec3 u = B.col(k) / std::sqrt(std::max(B(k, k), 0.0) * (1.0 - c));
  u.normalize();
  if (u.dot(v) < 0.0) u = -u;
  const double th = std::atan2(sin_th, c);
  return th * u;
}

/// Rotation angle of R in [0, pi] [rad], accurate at both ends.
/// Domain: R in SO(3).
inline double angle(const Mat3& R) {
  const double sin_th = 0.5 * veeAntisym(R).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(sin_th, c);
}

/// Inverse right Jacobian applied to w: J_r(u)^-1 w, so that for
/// R(t) = R0 exp(u(t)^) with dR/dt = R w^, du/dt = J_r(u)^-1 w.
/// Domain: |u| < 2 pi (used with |u| = O(dt |omega|) in the integrator).
KEEPOUT_ALWAYS_INLINE Vec3 dexpInvRight(const Vec3& u, const Vec3& w) {
  const double th2 = u.squaredNorm();
  double c;  // 1/th^2 - (1 + cos th) / (2 th sin th)
  if (th2 < tol::kSmallAngle * tol::kSmallAngle) {  // th^2, as in exp: no square root on the series
    // Estrin's scheme, as exp's: the RK4 step calls this three times in a chain.
    c = (1.0 / 12.0 + th2 * (1.0 / 720.0)) + (th2 * th2) * (1.0 / 30240.0 + th2 * (1.0 / 1209600.0));
  } else {
    const double th = std::sqrt(th2);
    c = 1.0 / th2 - (1.0 + std::cos(th)) / (2.0 * th * std::sin(th));
  }
  // u x (u x w) = u (u . w) - |u|^2 w: one cross product instead of two.
  return (1.0 - c * th2) * w + 0.5 * u.cross(w) + (c * u.dot(w)) * u;
}

/// Right Jacobian applied to w: J_r(u) w = w - a u x w + b u x (u x w), with
/// a = (1 - cos th)/th^2 and b = (th - sin th)/th^3 (series below
/// tol::kSmallAngle, the exp branch's quantities). For R(t) = R0 exp(u(t)^),
/// the body rate is J_r(u) du/dt: the inverse of dexpInvRight. ||J_r|| <= 1.
/// Domain: any finite u.
inline Vec3 rightJacobian(const Vec3& u, const Vec3& w) {
  const double th2 = u.squaredNorm();
  double a, b;
  if (th2 < tol::kSmallAngle * tol::kSmallAngle) {
    a = 0.5 - th2 / 24.0 * (1.0 - th2 / 30.0 * (1.0 - th2 / 56.0));   // 1/2 - t^2/24 + t^4/720 - t^6/40320
    b = (1.0 - th2 / 20.0 * (1.0 - th2 / 42.0 * (1.0 - th2 / 72.0))) / 6.0;  // 1/6 - t^2/120 + t^4/5040 - t^6/362880
  } else {
    const double th = std::sqrt(th2);
    a = (1.0 - std::cos(th)) / th2;
    b = (th - std::sin(th)) / (th2 * th);
  }
  const Vec3 uxw = u.cross(w);
  return w - a * uxw + b * u.cross(uxw);
}

/// d/dt[J_r(u(t))] applied to du/dt, so that for omega = J_r(u) du/dt,
/// d omega/dt = J_r(u) d2u/dt2 + rightJacobianRate(u, du/dt). With
/// J_r = I - a u^ + b u^2 it is -a' (u x u') + b' u x (u x u') + b u' x (u x u'),
/// a' = (a_th/th)(u . u'), b' = (b_th/th)(u . u'), where a_th and b_th are the
/// derivatives in th (docs/tracking.md, "Imported profiles").
/// Domain: any finite u, u_dot.
inline Vec3 rightJacobianRate(const Vec3& u, const Vec3& u_dot) {
  const double th2 = u.squaredNorm();
  double b, da, db;  // b, a_th/th, b_th/th
  if (th2 < tol::kJacobianRateSeriesAngle * tol::kJacobianRateSeriesAngle) {
    b = (1.0 - th2 / 20.0 * (1.0 - th2 / 42.0 * (1.0 - th2 / 72.0 * (1.0 - th2 / 110.0)))) / 6.0;
    // a_th/th = -1/12 + t^2/180 - t^4/6720 + t^6/453600; b_th/th = -1/60 + t^2/1260 - t^4/60480 + t^6/4989600
    da = -1.0 / 12.0 + th2 * (1.0 / 180.0 + th2 * (-1.0 / 6720.0 + th2 / 453600.0));
    db = -1.0 / 60.0 + th2 * (1.0 / 1260.0 + th2 * (-1.0 / 60480.0 + th2 / 4989600.0));
  } else {
    const double th = std::sqrt(th2), s = std::sin(th), c = std::cos(th);
    b = (th - s) / (th2 * th);
    da = (th * s - 2.0 * (1.0 - c)) / (th2 * th2);
    db = ((1.0 - c) * th - 3.0 * (th - s)) / (th2 * th2 * th);
  }
  const double ud = u.dot(u_dot);
  const Vec3 uxv = u.cross(u_dot);
  return -(da * ud) * uxv + (db * ud) * u.cross(uxv) + b * u_dot.cross(uxv);
}

/// Nearest rotation to A in the Frobenius norm (polar factor, det = +1).
/// Domain: A with det(A) > 0 (a noisy rotation); otherwise the result is
/// the nearest proper rotation, which may be far from A.
Mat3 project(const Mat3& A);

/// Unit quaternion (w, x, y, z) -> rotation matrix. Domain: q != 0; q is
/// normalised first.
inline Mat3 fromQuaternion(const Quat& q) { return q.normalized().toRotationMatrix(); }

/// Rotation matrix -> unit quaternion with w >= 0 (Shepperd's method via
/// Eigen, then the sign fixed so the output is unique). Domain: R in SO(3).
inline Quat toQuaternion(const Mat3& R) {
  Quat q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

/// || R^T R - I ||_F: distance from orthogonality. Domain: any matrix.
inline double orthogonalityError(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).norm();
}

}  // namespace so3
}  // namespace keepout
