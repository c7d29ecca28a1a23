// SO(3) as a manifold: the contract a Ceres-style manifold kit checks
// (ceres::ManifoldTest, EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD), on keepout's
// body-frame convention
//   plus(R, d)    = R exp(d^)          (the retraction)
//   minus(R2, R1) = log(R1^T R2)       (its inverse, |minus| <= pi)
// built from so3::exp / so3::log, with the Jacobians so3.hpp provides: the
// inverse right Jacobian of exp (dexpInvRight). so3.hpp has no right Jacobian
// J_r itself; it is taken here as the inverse of the matrix of dexpInvRight and
// also written out in closed form (rightJacobian below) as an oracle.
//
// test_so3.cpp proves the primitives; this file checks the manifold identities
// on random base points R, with independent oracles (quaternion rotations from
// test_support.hpp, a Hamilton product and a small-angle log written here) and
// central differences with justified steps.

#include <numbers>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "keepout/geometry/so3.hpp"
#include "keepout/tolerances.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

Mat3 plus(const Mat3& R, const Vec3& d) { return R * so3::exp(d); }
Vec3 minus(const Mat3& R2, const Mat3& R1) { return so3::log(R1.transpose() * R2); }

/// J_r(u)^-1 as a matrix: columns dexpInvRight(u, e_j).
Mat3 jrInv(const Vec3& u) {
  Mat3 J;
  for (int j = 0; j < 3; ++j) J.col(j) = so3::dexpInvRight(u, Vec3::Unit(j));
  return J;
}

/// Oracle: J_r(u) = I - (1 - cos th)/th^2 u^ + (th - sin th)/th^3 u^2, with
/// its series below 1e-2 (first dropped terms ~th^6/40320 < 3e-17).
Mat3 rightJacobian(const Vec3& u) {
  const double th2 = u.squaredNorm(), th = std::sqrt(th2);
  double a, b;
  if (th < 1e-2) {
    a = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
    b = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0;
  } else {
    a = (1.0 - std::cos(th)) / th2;
    b = (th - std::sin(th)) / (th2 * th);
  }
  const Mat3 K = hat(u);
  return Mat3::Identity() - a * K + b * K * K;
}

/// Oracle log within pi/2 of I: asin(|v|)/|v| v, v the skew part's vector.
/// Independent of so3::log; used on the O(h) displacements of a stencil.
Vec3 smallLog(const Mat3& A) {
  const Vec3 v = 0.5 * veeAntisym(A);
  const double s = v.norm();
  return s > 0.0 ? (std::asin(s) / s) * v : v;
}

/// Unit quaternions (w, v), Hamilton product: R(p q) = R(p) R(q) (kt::quatToMatrix).
struct Q { double w; Vec3 v; };
Q mul(const Q& p, const Q& q) { return {p.w * q.w - p.v.dot(q.v), p.w * q.v + q.w * p.v + p.v.cross(q.v)}; }
Q conj(const Q& q) { return {q.w, -q.v}; }
Q quatOf(const Vec3& d) {  // exp of the rotation vector d, as a quaternion
  const double th = d.norm();
  return {std::cos(0.5 * th), th > 0.0 ? (std::sin(0.5 * th) / th) * d : Vec3(0.5 * d)};
}
Vec3 rotvecOf(Q q) {  // the rotation vector of angle in [0, pi]
  if (q.w < 0.0) q = {-q.w, -q.v};
  const double n = q.v.norm();
  return n > 0.0 ? Vec3((2.0 * std::atan2(n, q.w) / n) * q.v) : Vec3::Zero();
}
Q randomQuat(kt::Rng& rng) {
  Eigen::Vector4d c(kt::normal(rng), kt::normal(rng), kt::normal(rng), kt::normal(rng));
  return {c(0) / c.norm(), c.tail<3>() / c.norm()};
}


// --- named edge cases ----------------------------------------------------------
const double kS = tol::kSmallAngle;
/// Rotation angles near 0, on both sides of the series branch of exp/log [rad].
const std::vector<double> kNearZero = {0.0,        1e-300, 1e-16,      1e-12,  1e-8, 0.5 * kS,
                                       0.999 * kS, kS,     1.001 * kS, 2 * kS, 1e-3};
/// pi - angle near the antipode (tr R = -1), on both sides of log's axis
/// branch (which starts at 1 + cos = kNearPiCos, pi - angle ~ 1.41e-3).
const double kPiBranch = std::acos(1.0 - tol::kNearPiCos);
const std::vector<double> kNearPi = {1e-12, 1e-9, 1e-6, 1e-4, 0.99 * kPiBranch, 1.01 * kPiBranch, 1e-2};

/// A rotation vector of each named kind: k cycles through near-zero, near-pi,
/// exactly pi (then *at_pi is set: the sign of minus is ill-posed) and
/// uniform in the ball of radius pi.
Vec3 edgeVector(kt::Rng& rng, int k, bool* at_pi) {
  const Vec3 u = kt::randomUnit(rng);
  const int nz = static_cast<int>(kNearZero.size()), np = static_cast<int>(kNearPi.size());
  const int i = k % (nz + np + 2);
  *at_pi = i == nz + np;
  if (i < nz) return kNearZero[static_cast<std::size_t>(i)] * u;
  if (i < nz + np) return (std::numbers::pi - kNearPi[static_cast<std::size_t>(i - nz)]) * u;
  if (i == nz + np) return std::numbers::pi * u;
  return kt::randomInBall(rng, std::numbers::pi);
}

// --- accuracy models (measured values are reported by each test) -------------
/// Absolute error of log (so of minus) at angle th: a few ulp, except in log's
/// skew-part branch near pi, where the ~1e-15 rounding of R's skew part is
/// amplified by th / (2 sin th), ~1e3 just above the switch to the axis branch
/// at pi - th = kPiBranch = 1.41e-3 (measured ~2e-12 there, ~2e-15 below it).
double logTol(double th) {
  if (std::numbers::pi - th <= kPiBranch) return 1e-14;  // axis branch: a few ulp at every angle
  return 1e-14 + 4e-15 * (th > 1e-3 ? th / (2.0 * std::sin(th)) : 0.5);
}

/// |dexpInvRight(u, .) - J_r(u)^-1| at |u| = th: its 1 + cos th ~ (pi - th)^2/2
/// keeps the ~1.1e-16 rounding of cos, divided by 2 th sin th ~ 2 pi |pi - th|
/// and multiplied by |u|^2 ~ 10: ~2e-16 / |pi - th| (3e-16 with margin), ~1e-8
/// at |pi - th| ~ 1e-8. (At exactly std::numbers::pi, cos = -1 and the term is exact.)
double dexpInvTol(double th) {
  const double gap = std::abs(std::numbers::pi - th);
  return 1e-13 + (gap > 0.0 ? 3e-16 / gap : 0.0);
}

}  // namespace

// --- zero tangent vector and the identity --------------------------------------

TEST(So3Manifold, XPlusZeroIsXAndXMinusXIsZero) {
  kt::Rng rng = kt::makeRng(101);
  double worst_tiny = 0.0, worst_mm = 0.0;
  for (int k = 0; k < 2000; ++k) {
    Mat3 R = kt::randomRotation(rng);
    if (k % 5 == 1) R = kt::nearPi(kt::randomUnit(rng), kNearPi[static_cast<std::size_t>(k) % kNearPi.size()]);
    if (k % 5 == 2) R = kt::expq(std::numbers::pi * kt::randomUnit(rng));  // exactly pi (to rounding)
    EXPECT_EQ(plus(R, Vec3::Zero()), R) << k;                   // exp(0) = I exactly
    // a tiny delta moves R by |d| (to rounding): plus is continuous at 0
    for (double r : {1e-300, 1e-16, 1e-12}) {
      const Vec3 d = r * kt::randomUnit(rng);
      worst_tiny = std::max(worst_tiny, std::abs((plus(R, d) - R).norm() - std::sqrt(2.0) * r));
    }
    worst_mm = std::max(worst_mm, minus(R, R).norm());
  }
  EXPECT_EQ(minus(Mat3::Identity(), Mat3::Identity()), Vec3::Zero());
  kt::report("||plus(R, d) - R|| - sqrt(2)|d|, |d| <= 1e-12", worst_tiny);
  kt::report("|minus(R, R)| (R^T R = I to rounding)", worst_mm);
  EXPECT_LE(std::max(worst_tiny, worst_mm), 1e-15);
}

// --- exp/log round trips: log(exp(d)) = d for |d| < pi, exp(log(R)) = R ------

TEST(So3Manifold, ExpLogRoundTripOverTheWholeChart) {
  kt::Rng rng = kt::makeRng(102);
  double worst_d = 0.0, worst_R = 0.0, worst_wrap = 0.0;
  for (int k = 0; k < 20000; ++k) {
    // angle log-uniform in its distance to 0 (k even) or to pi (k odd), 1e-14 .. 1
    const double t = std::pow(10.0, kt::uniform(rng, -14.0, 0.0));
    const double th = k % 2 == 0 ? t : std::numbers::pi - t;
    const Vec3 d = th * kt::randomUnit(rng);
    const double e = (so3::log(so3::exp(d)) - d).norm();
    worst_d = std::max(worst_d, e);
    ASSERT_LE(e, logTol(th)) << "k = " << k << ", pi - |d| = " << std::numbers::pi - th;
    // exp(log(R)) = R for R built without so3::exp (quaternion formula, Haar
    // measure and the same near-0 / near-pi angles)
    const Mat3 R = k % 3 == 0 ? kt::randomRotation(rng) : kt::expq(d);
    const double eR = (so3::exp(so3::log(R)) - R).norm();
    worst_R = std::max(worst_R, eR);
    ASSERT_LE(eR, logTol(so3::angle(R))) << "k = " << k;
    // the chart is the ball |d| <= pi: beyond it log wraps to d (1 - 2 pi/|d|)
    const Vec3 u = kt::randomUnit(rng);
    const double big = kt::uniform(rng, std::numbers::pi + 1e-3, 2.0 * std::numbers::pi - 1e-3);
    const double ew = (so3::log(so3::exp(big * u)) - (big - 2.0 * std::numbers::pi) * u).norm();
    worst_wrap = std::max(worst_wrap, ew);
    ASSERT_LE(ew, logTol(2.0 * std::numbers::pi - big) + 1e-15 * big) << "k = " << k << ", |d| = " << big;  // + 2 pi's rounding
  }
  double worst_pi = 0.0;
  for (int k = 0; k < 1000; ++k) {  // exactly pi: log(exp(pi u)) = +/- pi u, exp(log) = R
    const Vec3 u = kt::randomUnit(rng);
    const Mat3 R = 2.0 * u * u.transpose() - Mat3::Identity();
    worst_pi = std::max({worst_pi, kt::piAwareError(so3::log(so3::exp(std::numbers::pi * u)), std::numbers::pi * u),
                         (so3::exp(so3::log(R)) - R).norm()});
  }
  kt::report("|log(exp(d)) - d|, |d| in [1e-14, pi)", worst_d);
  kt::report("||exp(log(R)) - R||, Haar + near 0 + near pi", worst_R);
  kt::report("|log(exp(d)) - wrapped d|, |d| in (pi, 2 pi)", worst_wrap);
  kt::report("exactly pi: log(exp(pi u)) -/+ pi u, exp(log(R)) - R", worst_pi);
  EXPECT_LE(worst_pi, 1e-14);  // the axis branch: a few ulp
}

// --- plus/minus consistency at random base points ---------------------------

TEST(So3Manifold, MinusPlusIsIdentity) {  // minus(plus(R, d), R) = d
  kt::Rng rng = kt::makeRng(103);
  double worst = 0.0, worst_pi = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Mat3 R = kt::randomRotation(rng);
    bool at_pi = false;
    const Vec3 d = edgeVector(rng, k, &at_pi);
    const double e = at_pi ? kt::piAwareError(minus(plus(R, d), R), d) : (minus(plus(R, d), R) - d).norm();
    double& w = at_pi ? worst_pi : worst;
    w = std::max(w, e);
    ASSERT_LE(e, logTol(d.norm())) << "k = " << k << ", |d| = " << d.norm() << ", pi - |d| = " << std::numbers::pi - d.norm();
  }
  kt::report("|minus(plus(R, d), R) - d|, |d| < pi, edges + random", worst);
  kt::report("|minus(plus(R, d), R) -/+ d|, |d| = pi", worst_pi);
}

TEST(So3Manifold, PlusMinusIsIdentity) {  // plus(R1, minus(R2, R1)) = R2
  kt::Rng rng = kt::makeRng(104);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Mat3 R1 = kt::randomRotation(rng);
    const Vec3 u = kt::randomUnit(rng);
    Mat3 R2;  // R2 = R1 E, E independent of so3::exp, of each named kind
    switch (k % 5) {
      case 0: R2 = kt::randomRotation(rng); break;
      case 1: R2 = R1 * kt::expq(kNearZero[static_cast<std::size_t>(k / 5) % kNearZero.size()] * u); break;
      case 2: R2 = R1 * kt::nearPi(u, kNearPi[static_cast<std::size_t>(k / 5) % kNearPi.size()]); break;
      case 3: R2 = R1 * (2.0 * u * u.transpose() - Mat3::Identity()); break;  // exactly pi
      default: R2 = R1; break;
    }
    const double e = (plus(R1, minus(R2, R1)) - R2).norm();
    worst = std::max(worst, e);
    ASSERT_LE(e, logTol(so3::angle(R1.transpose() * R2))) << "k = " << k << " (case " << k % 5 << ")";
  }
  kt::report("||plus(R1, minus(R2, R1)) - R2||, all named kinds", worst);
}

// minus is the geodesic distance, antisymmetric and left-invariant; plus and
// minus agree with quaternion algebra (oracle: Hamilton product written here).
TEST(So3Manifold, MatchesQuaternionAlgebraAndIsAMetric) {
  kt::Rng rng = kt::makeRng(105);
  double worst_minus = 0.0, worst_plus = 0.0, worst_q = 0.0, worst_sym = 0.0, worst_inv = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Q q1 = randomQuat(rng);
    bool at_pi = false;
    const Vec3 d = edgeVector(rng, k, &at_pi);
    const Q q2 = mul(q1, quatOf(d));
    const Mat3 R1 = kt::quatToMatrix(q1.w, q1.v), R2 = kt::quatToMatrix(q2.w, q2.v);
    const Vec3 m = minus(R2, R1), m_q = rotvecOf(mul(conj(q1), q2));
    const double tol_m = logTol(d.norm()) + 1e-15;  // + the quaternion oracle's own rounding
    const double e_m = at_pi ? kt::piAwareError(m, m_q) : (m - m_q).norm();
    const double e_p = (plus(R1, d) - R2).norm();
    const Quat qp = so3::toQuaternion(plus(R1, d));  // w >= 0: compare up to sign
    const Eigen::Vector4d a(qp.w(), qp.x(), qp.y(), qp.z()), b(q2.w, q2.v.x(), q2.v.y(), q2.v.z());
    const double e_q = std::min((a - b).norm(), (a + b).norm());
    // |minus| is the geodesic distance so3::angle; minus(R1, R2) = -minus(R2, R1)
    // and minus(G R2, G R1) = minus(R2, R1), except at pi where the sign is free
    const double e_a = std::abs(m.norm() - so3::angle(R1.transpose() * R2));
    const Mat3 G = kt::randomRotation(rng);
    const double e_s = at_pi ? 0.0 : (minus(R1, R2) + m).norm();
    const double e_g = at_pi ? 0.0 : (minus(G * R2, G * R1) - m).norm();
    worst_minus = std::max(worst_minus, e_m), worst_plus = std::max(worst_plus, e_p);
    worst_q = std::max(worst_q, e_q), worst_sym = std::max(worst_sym, e_s), worst_inv = std::max(worst_inv, e_g);
    ASSERT_LE(std::max(e_m, e_s), tol_m) << "k = " << k << ", pi - |d| = " << std::numbers::pi - d.norm();
    ASSERT_LE(std::max({e_p, e_q, e_a}), 1e-14) << "k = " << k;
    ASSERT_LE(e_g, 2.0 * tol_m) << "k = " << k;  // two logs of differently rounded products
  }
  kt::report("|minus(R2, R1) - rotvec(q1* q2)|", worst_minus);
  kt::report("||plus(R(q1), d) - R(q1 exp_q(d))||", worst_plus);
  kt::report("|toQuaternion(plus) -/+ q1 exp_q(d)|", worst_q);
  kt::report("|minus(R1, R2) + minus(R2, R1)|, angle < pi", worst_sym);
  kt::report("|minus(G R2, G R1) - minus(R2, R1)|, angle < pi", worst_inv);
}

// --- Jacobians against central differences -----------------------------------
// A 2-point central difference errs by the truncation h^2/6 |f'''| plus the
// rounding ~eps_f/h. The plus stencils difference O(1)-smooth functions of d
// (|f'''| <~ 1 for |d| <= 6) known to a few ulp (eps_f ~ 1e-15): h = 1e-5 gives
// ~1e-11 + ~1e-10. The minus stencils go through so3::log, whose rounding grows
// to ~2e-12 near pi (logTol): the 5-point stencil (truncation ~h^4/30 ~ 1e-18)
// with h = 1e-4, rounding 1.5 logTol / h, kept >= 1e-3 >> 2h from angle pi where
// log jumps from pi u to -pi u (minus has no Jacobian at pi). kFdTol = 1e-8 is
// ~50x the worst well-conditioned error; a coefficient wrong by 1e-7 fails.

namespace {

constexpr double kFdStep = 1e-5;       // 2-point stencil, plus
constexpr double kFdStepMinus = 1e-4;  // 5-point stencil, minus
constexpr double kFdTol = 1e-8;

/// Jacobian points: near zero (both sides of the series branch), near pi from
/// both sides (exp is smooth there; dexpInvTol peaks at pi - 1e-8), exactly pi,
/// random up to |d| = 6 < 2 pi (dexpInvRight's domain).
Vec3 jacobianPoint(kt::Rng& rng, int k) {
  const Vec3 u = kt::randomUnit(rng);
  const std::vector<double> near_pi = {std::numbers::pi - 1e-2, std::numbers::pi - 1e-6, std::numbers::pi - 1e-8, std::numbers::pi, std::numbers::pi + 1e-6, std::numbers::pi + 1e-2};
  const int nz = static_cast<int>(kNearZero.size()), np = static_cast<int>(near_pi.size());
  const int i = k % (nz + np + 1);
  if (i < nz) return kNearZero[static_cast<std::size_t>(i)] * u;
  if (i < nz + np) return near_pi[static_cast<std::size_t>(i - nz)] * u;
  return kt::uniform(rng, 0.0, 6.0) * u;
}

}  // namespace

// d/dd plus(R, d) in the body frame of plus(R, d) is J_r(d), the right
// Jacobian of exp: so3.hpp's dexpInvRight must invert both the FD and the
// closed-form oracle.
TEST(So3Manifold, PlusJacobianIsTheRightJacobianOfExp) {
  kt::Rng rng = kt::makeRng(106);
  double worst_fd = 0.0, worst_oracle = 0.0, worst_inv = 0.0, worst_inv_pi = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Mat3 R = kt::randomRotation(rng);
    const Vec3 d = jacobianPoint(rng, k);
    const Mat3 P0T = plus(R, d).transpose();
    Mat3 Jfd;  // column j: body-frame displacement of plus(R, d +/- h e_j), independent log
    for (int j = 0; j < 3; ++j) {
      const Vec3 e = kFdStep * Vec3::Unit(j);
      Jfd.col(j) = (smallLog(P0T * plus(R, d + e)) - smallLog(P0T * plus(R, d - e))) / (2.0 * kFdStep);
    }
    const Mat3 Jinv = jrInv(d), Jr = rightJacobian(d);
    const double th = d.norm(), tol_inv = dexpInvTol(th);
    const double e_fd = (Jinv * Jfd - Mat3::Identity()).norm(), e_or = kt::relErr(Jfd, Jr);  // library, oracle vs FD
    const double e_inv = (Jinv - Mat3(Jr.inverse())).norm();                                  // library vs oracle
    worst_fd = std::max(worst_fd, e_fd), worst_oracle = std::max(worst_oracle, e_or);
    double& w = std::abs(th - std::numbers::pi) < 1e-3 ? worst_inv_pi : worst_inv;
    w = std::max(w, e_inv);
    ASSERT_LE(e_fd, kFdTol + 2.0 * tol_inv) << "k = " << k << ", |d| = " << th;  // |J_fd| <= ~2
    ASSERT_LE(e_or, kFdTol) << "k = " << k << ", |d| = " << th;
    ASSERT_LE(e_inv, tol_inv) << "k = " << k << ", |d| = " << th << ", |d| - pi = " << th - std::numbers::pi;
  }
  kt::report("||J_r^-1(d) J_fd - I|| (dexpInvRight vs FD of plus)", worst_fd);
  kt::report("||J_fd - J_r oracle|| / ||J_r||", worst_oracle);
  kt::report("|dexpInvRight - J_r^-1 oracle|, ||d| - pi| >= 1e-3", worst_inv);
  kt::report("|dexpInvRight - J_r^-1 oracle|, ||d| - pi| < 1e-3", worst_inv_pi);
}

// Ceres's HasCorrectPlusJacobianAt, in ambient (9 matrix entries)
// coordinates and at any d (Ceres checks d = 0):
//   d vec(plus(R, d)) / d d_j = vec(plus(R, d) (J_r(d) e_j)^),
// with J_r from dexpInvRight. The stencil is a plain R^9 difference (no log).
TEST(So3Manifold, PlusJacobianMatchesAmbientFiniteDifference) {
  kt::Rng rng = kt::makeRng(107);
  double worst = 0.0, worst0 = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Mat3 R = kt::randomRotation(rng);
    const Vec3 d = k % 4 == 0 ? Vec3::Zero() : jacobianPoint(rng, k);
    const Mat3 P = plus(R, d), Jr = jrInv(d).inverse();
    double e = 0.0;
    for (int j = 0; j < 3; ++j) {
      const Vec3 h = kFdStep * Vec3::Unit(j);
      const Mat3 fd = (plus(R, d + h) - plus(R, d - h)) / (2.0 * kFdStep);
      e = std::max(e, (fd - P * hat(Jr.col(j))).norm());
    }
    double& w = k % 4 == 0 ? worst0 : worst;
    w = std::max(w, e);
    ASSERT_LE(e, kFdTol + 2.0 * dexpInvTol(d.norm())) << "k = " << k << ", |d| = " << d.norm();
  }
  kt::report("ambient d plus / d d at d = 0 vs FD (R e_j^)", worst0);
  kt::report("ambient d plus / d d at d vs FD (P (J_r e_j)^)", worst);
}

// minus(R2, R1) = phi: body-frame perturbations of R2 and of R1 give
//   d phi / d R2 = J_r(phi)^-1 = dexpInvRight(phi, .),
//   d phi / d R1 = -J_l(phi)^-1 = -J_r(-phi)^-1 = -dexpInvRight(-phi, .).
// FD: kt::fdJacobianSO3_4 (perturbations through the quaternion exp).
// Ceres's MinusPlusJacobianIsIdentity is checked with both Jacobians taken
// by finite differences only: (d minus / d R2)(d plus / d d) = I.
TEST(So3Manifold, MinusJacobiansMatchFiniteDifference) {
  kt::Rng rng = kt::makeRng(108);
  std::vector<double> angles(kNearZero.begin(), kNearZero.end());
  for (double a : {0.3, 1.0, 2.0, 3.0, std::numbers::pi - 1e-2, std::numbers::pi - 2e-3, std::numbers::pi - 1.01 * kPiBranch, std::numbers::pi - 1e-3})
    angles.push_back(a);
  double worst2 = 0.0, worst2_pi = 0.0, worst1 = 0.0, worst_chain = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const Mat3 R1 = kt::randomRotation(rng);
    const double a = k % 2 == 0 ? angles[static_cast<std::size_t>(k / 2) % angles.size()]
                                : kt::uniform(rng, 0.0, std::numbers::pi - 1e-3);
    const Vec3 phi = a * kt::randomUnit(rng);
    const Mat3 R2 = R1 * kt::expq(phi);
    const auto m2 = [&](const Mat3& X) { return minus(X, R1); };
    const auto m1 = [&](const Mat3& X) { return minus(R2, X); };
    const Mat3 J2fd = kt::fdJacobianSO3_4(m2, R2, kFdStepMinus), J1fd = kt::fdJacobianSO3_4(m1, R1, kFdStepMinus);
    const double e2 = (J2fd - jrInv(phi)).norm(), e1 = (J1fd + jrInv(-phi)).norm();
    const double tol = kFdTol + 1.5 * logTol(a) / kFdStepMinus + dexpInvTol(a);
    double& w = std::numbers::pi - a < 0.1 ? worst2_pi : worst2;
    w = std::max(w, e2), worst1 = std::max(worst1, e1);
    ASSERT_LE(std::max(e1, e2), tol) << "k = " << k << ", angle = " << a << ", pi - angle = " << std::numbers::pi - a;
    Mat3 Jplus;  // FD of plus(R1, .) at phi in the body frame of R2, independent log
    for (int j = 0; j < 3; ++j) {
      const Vec3 h = kFdStep * Vec3::Unit(j);
      Jplus.col(j) = (smallLog(R2.transpose() * plus(R1, phi + h)) - smallLog(R2.transpose() * plus(R1, phi - h))) /
                     (2.0 * kFdStep);
    }
    const double e_chain = (J2fd * Jplus - Mat3::Identity()).norm();
    worst_chain = std::max(worst_chain, e_chain);
    ASSERT_LE(e_chain, 2.0 * tol) << "k = " << k << ", angle = " << a;
  }
  kt::report("d minus/d R2 vs dexpInvRight(phi), FD, pi - angle >= 0.1", worst2);
  kt::report("d minus/d R2 vs dexpInvRight(phi), FD, pi - angle < 0.1", worst2_pi);
  kt::report("d minus/d R1 vs -dexpInvRight(-phi), FD, all angles", worst1);
  kt::report("||J_minus_fd J_plus_fd - I|| (no analytic Jacobian)", worst_chain);
}
