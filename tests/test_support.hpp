#pragma once
// Shared helpers for the keepout test suite.
//
// Everything here is an ORACLE or a state generator, written independently of
// the library code under test:
//  * rotations are built from unit quaternions with the explicit
//    quaternion-to-matrix formula (not so3::exp, not Eigen's conversion), so
//    that a perturbation R exp(h e_j^) in a finite-difference stencil never
//    goes through the code it is meant to check;
//  * finite differences on SO(3) follow the library's body-frame convention,
//    R -> R exp(d^): column j of the FD Jacobian of f at R is
//        (f(R exp(h e_j^)) - f(R exp(-h e_j^))) / (2h);
//  * the paper's Example 1 and Example 2 cone sets (Sec. V).
//
// Random numbers: std::mt19937_64 with fixed seeds, so every run sees the
// same states (a failure is reproducible by its index).

#include <numbers>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <utility>

#include "keepout/constraints/cone.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/result.hpp"

namespace kt {

using keepout::ConeSet;
using keepout::Mat3;
using keepout::Vec3;

using Rng = std::mt19937_64;

/// A generator with a fixed, per-test seed.
inline Rng makeRng(std::uint64_t salt) { return Rng(0x6b65'6570'6f75'7400ULL ^ (salt * 0x9E3779B97F4A7C15ULL)); }

/// The value of a Result that the test expects to hold one. A refusal fails
/// the test, with its reason, and stops it: the control layer's tests build
/// without exceptions (tests/CMakeLists.txt), and no value follows.
template <typename T>
T ok(keepout::Result<T> r, const char* what = "") {
  if (!r) {
    ADD_FAILURE() << what << " refused: " << r.error().message;
    std::abort();
  }
  return std::move(r).value();
}
/// A Status that the test expects to be success; a refusal fails the test.
inline void ok(const keepout::Status& s, const char* what = "") {
  if (!s) ADD_FAILURE() << what << " refused: " << s.error().message;
}
/// The keep-out cone (axis, half-angle [rad]), of a test that keeps to the domain.
inline keepout::Cone cone(const Vec3& axis, double half_angle_rad) {
  return ok(keepout::Cone::fromAxisAngle(axis, half_angle_rad), "Cone::fromAxisAngle");
}
/// The keep-in zone (axis, half-angle [rad]).
inline keepout::Cone keepInZone(const Vec3& axis, double half_angle_rad) {
  return ok(keepout::Cone::keepIn(axis, half_angle_rad), "Cone::keepIn");
}
/// An empty set whose sensor 0 is boresight_B (finite, non-zero).
inline ConeSet conesOn(const Vec3& boresight_B) { return ok(ConeSet::withBoresight(boresight_B), "ConeSet::withBoresight"); }
/// Adds c on sensor k; a refusal fails the test.
inline void add(ConeSet& set, const keepout::Cone& c, int sensor = 0) { ok(set.add(c, sensor), "ConeSet::add"); }

/// Prints an achieved accuracy so that the log documents it (grep "[ accuracy ]").
inline void report(const char* what, double value) {
  std::printf("[ accuracy ] %-58s %.3e\n", what, value);
}

inline double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline double normal(Rng& rng) { return std::normal_distribution<double>(0.0, 1.0)(rng); }

/// A matrix with i.i.d. entries uniform in [-1, 1].
inline Mat3 randomMatrix(Rng& rng) {
  Mat3 A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = uniform(rng, -1.0, 1.0);
  return A;
}

/// Uniform on the unit sphere S^2.
inline Vec3 randomUnit(Rng& rng) {
  for (;;) {
    const Vec3 v(normal(rng), normal(rng), normal(rng));
    const double n = v.norm();
    if (n > 1e-6) return v / n;
  }
}

/// Uniform in the ball of radius r.
inline Vec3 randomInBall(Rng& rng, double r) {
  return randomUnit(rng) * (r * std::cbrt(uniform(rng, 0.0, 1.0)));
}

/// The distance of two rotation vectors, with phi and -phi the same rotation
/// at angle pi.
inline double piAwareError(const Vec3& got, const Vec3& want) {
  return std::min((got - want).norm(), (got + want).norm());
}

/// The rotation matrix of the unit quaternion (w, x) (x the vector part),
/// written out explicitly: R = (w^2 - |x|^2) I + 2 x x^T + 2 w x^.
/// Accurate to ~1 ulp at every angle, including near 0 and near pi.
inline Mat3 quatToMatrix(double w, const Vec3& x) {
  const double n = std::sqrt(w * w + x.squaredNorm());
  w /= n;
  const Vec3 q = x / n;
  Mat3 R;
  const double xx = q.x() * q.x(), yy = q.y() * q.y(), zz = q.z() * q.z();
  const double xy = q.x() * q.y(), xz = q.x() * q.z(), yz = q.y() * q.z();
  const double wx = w * q.x(), wy = w * q.y(), wz = w * q.z();
  R << 1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),  //
      2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),    //
      2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy);
  return R;
}

/// exp(phi^) computed through the unit quaternion (cos(th/2), sin(th/2) u).
/// Independent of keepout::so3::exp; accurate at all angles.
inline Mat3 expq(const Vec3& phi) {
  const double th = phi.norm();
  // sin(th/2)/th, with its series below 1e-4 (error ~th^4/1920 < 1e-19)
  const double k = th < 1e-4 ? 0.5 - th * th / 48.0 : std::sin(0.5 * th) / th;
  return quatToMatrix(std::cos(0.5 * th), k * phi);
}

/// Rotation of angle pi - delta about the unit axis u, built from the
/// quaternion (sin(delta/2), cos(delta/2) u) so that delta is exact (no
/// rounding of std::numbers::pi - delta). 1 + tr R = 4 sin^2(delta/2) exactly.
inline Mat3 nearPi(const Vec3& u, double delta) {
  return quatToMatrix(std::sin(0.5 * delta), std::cos(0.5 * delta) * u.normalized());
}

/// Uniformly distributed rotation (Haar measure): a normalised 4-D Gaussian.
inline Mat3 randomRotation(Rng& rng) {
  for (;;) {
    const double w = normal(rng);
    const Vec3 x(normal(rng), normal(rng), normal(rng));
    const double n = std::sqrt(w * w + x.squaredNorm());
    if (n > 1e-6) return quatToMatrix(w / n, x / n);
  }
}

/// m_i = cos(theta_i) - y_i^T R g, computed here (not with ConeSet::margin).
inline double marginOf(const ConeSet& cones, int i, const Mat3& R) {
  return cones[i].cos_half - cones[i].axis.dot(R * cones.boresight());
}

inline double minMarginOf(const ConeSet& cones, const Mat3& R, int* which = nullptr) {
  double best = INFINITY;
  for (int i = 0; i < cones.size(); ++i) {
    const double m = marginOf(cones, i, R);
    if (m < best) {
      best = m;
      if (which) *which = i;
    }
  }
  return best;
}

/// 1 + tr R (exact enough away from the antipode).
inline double onePlusTrace(const Mat3& R) { return 1.0 + R.trace(); }

/// A uniformly random attitude (error) R_e, conditioned by rejection on
///   every margin m_i > min_margin   (cos units; cones with axes in R_e's frame)
///   1 + tr R_e > min_s2             (distance from the antipode)
///   rotation angle >= min_angle     (distance from the identity) [rad].
inline Mat3 randomAdmissible(Rng& rng, const ConeSet& cones, double min_margin = 1e-3,
                             double min_s2 = 1e-3, double min_angle = 0.0) {
  for (;;) {
    const Mat3 R = randomRotation(rng);
    if (minMarginOf(cones, R) <= min_margin) continue;
    if (onePlusTrace(R) <= min_s2) continue;
    if (min_angle > 0.0 && std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0)) < min_angle) continue;
    return R;
  }
}

/// Rotates R (left, in R's target frame) so that the boresight's margin to
/// cone i becomes m: returns Q R with cos(theta_i) - y_i^T Q R g = m up to
/// ~2e-16. The rotation is the minimal one taking b = R g to
/// b' = (cos theta_i - m) y_i + sqrt(1 - (cos theta_i - m)^2) n, with n the
/// unit component of b perpendicular to y_i. Domain: b not parallel to y_i.
inline Mat3 placeAtMargin(const Mat3& R, const ConeSet& cones, int i, double m) {
  const Vec3 y = cones[i].axis;
  const Vec3 b = R * cones.boresight();
  const Vec3 n = (b - b.dot(y) * y).normalized();
  const double c = cones[i].cos_half - m;
  const Vec3 b2 = c * y + std::sqrt(std::max(0.0, 1.0 - c * c)) * n;
  const Vec3 k = b.cross(b2);
  const double s = k.norm();
  if (s == 0.0) return R;
  const double ang = std::atan2(s, b.dot(b2));
  return expq((ang / s) * k) * R;
}

// --- finite differences -------------------------------------------------------

/// Central difference of a function of one real variable, 2-point (O(h^2)).
template <class F>
auto centralDiff(F f, double h) {
  return ((f(h) - f(-h)) / (2.0 * h)).eval();
}
template <class F>
double centralDiffScalar(F f, double h) {
  return (f(h) - f(-h)) / (2.0 * h);
}

/// 5-point central difference (O(h^4)): [8(f(h)-f(-h)) - (f(2h)-f(-2h))]/(12h).
template <class F>
double centralDiff4Scalar(F f, double h) {
  return (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h);
}
template <class F>
auto centralDiff4(F f, double h) {
  return ((8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h)).eval();
}

/// FD Jacobian on SO(3), body-frame perturbations, 2-point central:
///   column j = (f(R exp(h e_j^)) - f(R exp(-h e_j^))) / (2h).
/// f: const Mat3& -> Eigen column vector (fixed size).
template <class F>
auto fdJacobianSO3(F f, const Mat3& R, double h) {
  using V = decltype(f(R));
  Eigen::Matrix<double, V::RowsAtCompileTime, 3> Jfd;
  for (int j = 0; j < 3; ++j) {
    const Vec3 d = h * Vec3::Unit(j);
    Jfd.col(j) = (f(R * expq(d)) - f(R * expq(-d))) / (2.0 * h);
  }
  return Jfd;
}

/// The same with the 5-point stencil (O(h^4)); used where the function varies
/// on a short scale (near a cone) and a larger h must be affordable.
template <class F>
auto fdJacobianSO3_4(F f, const Mat3& R, double h) {
  using V = decltype(f(R));
  Eigen::Matrix<double, V::RowsAtCompileTime, 3> Jfd;
  for (int j = 0; j < 3; ++j) {
    const Vec3 d = h * Vec3::Unit(j);
    Jfd.col(j) = (8.0 * (f(R * expq(d)) - f(R * expq(-d))) - (f(R * expq(2.0 * d)) - f(R * expq(-2.0 * d)))) /
                 (12.0 * h);
  }
  return Jfd;
}

/// FD Jacobian in R^3 (5-point central), f: const Vec3& -> Vec3.
template <class F>
Mat3 fdJacobianR3_4(F f, const Vec3& x, double h) {
  Mat3 Jfd;
  for (int j = 0; j < 3; ++j) {
    const Vec3 d = h * Vec3::Unit(j);
    Jfd.col(j) = (8.0 * (f(x + d) - f(x - d)) - (f(x + 2.0 * d) - f(x - 2.0 * d))) / (12.0 * h);
  }
  return Jfd;
}

/// ||A - B|| / ||B|| (Frobenius), or ||A - B|| when B == 0.
template <class A, class B>
double relErr(const A& a, const B& b) {
  const double nb = b.norm();
  const double e = (a - b).norm();
  return nb > 0.0 ? e / nb : e;
}

// --- the paper's examples (Sec. V) -----------------------------------------------

inline double deg(double d) { return d * std::numbers::pi / 180.0; }

struct Example {
  ConeSet cones_N;  // axes in the inertial frame
  Mat3 R_d;         // desired attitude R_ND
  ConeSet cones_D;  // axes in the desired frame, cones_N.inFrame(R_d)
  Mat3 inertia;     // [kg m^2]
};

/// Example 1: one cone, y'_1 = [0.9276, 0.3736, 0] (normalised), 12 deg,
/// boresight x, R_d = I, I = diag(250, 400, 300).
inline Example example1() {
  Example e;
  e.cones_N = ConeSet();  // sensor 0: body x
  add(e.cones_N, cone(Vec3(0.9276, 0.3736, 0.0), deg(12.0)));
  e.R_d = Mat3::Identity();
  e.cones_D = e.cones_N.inFrame(e.R_d);
  e.inertia = Vec3(250.0, 400.0, 300.0).asDiagonal();
  return e;
}

/// Example 2: three 20-deg cones, boresight x, R_d = exp(0.5 e^) with the
/// LITERAL e = [0, -0.4155, -0.8942] (norm 0.986, ERRATA E8: not normalised).
inline Example example2() {
  Example e;
  e.cones_N = ConeSet();  // sensor 0: body x
  add(e.cones_N, cone(Vec3(-0.7576, -0.5527, 0.3473), deg(20.0)));
  add(e.cones_N, cone(Vec3(-0.4134, -0.5731, 0.7076), deg(20.0)));
  add(e.cones_N, cone(Vec3(-0.2603, -0.6040, -0.7533), deg(20.0)));
  e.R_d = expq(0.5 * Vec3(0.0, -0.4155, -0.8942));
  e.cones_D = e.cones_N.inFrame(e.R_d);
  e.inertia = Vec3(250.0, 400.0, 300.0).asDiagonal();
  return e;
}

/// An asymmetric SPD inertia with products of inertia [kg m^2].
inline Mat3 fullInertia() {
  Mat3 I;
  I << 12.0, 1.3, -0.7,  //
      1.3, 17.0, 0.9,    //
      -0.7, 0.9, 21.0;
  return I;
}

}  // namespace kt
