// SO(3) primitives: hat/vee (ERRATA E1), exp/log (all branches), the inverse
// right Jacobian of exp, quaternions, projection.
//
// Oracles: the cross product; the matrix-exponential power series (scaling
// and squaring), which shares nothing with Rodrigues' formula; rotations built
// from quaternions (test_support.hpp); central differences of exp; the polar
// decomposition of R (I + eps S) with S symmetric, whose orthogonal factor is
// R exactly.

#include <numbers>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "keepout/geometry/so3.hpp"
#include "keepout/tolerances.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

/// exp(K) by its power series, with scaling and squaring: independent of
/// Rodrigues' formula and of any small-angle branch.
Mat3 seriesExp(const Vec3& phi) {
  int s = 0;
  double n = phi.norm();
  while (n > 0.25) {
    n *= 0.5;
    ++s;
  }
  const Mat3 K = hat(phi) / std::ldexp(1.0, s);
  Mat3 term = Mat3::Identity(), sum = Mat3::Identity();
  for (int k = 1; k < 30; ++k) {
    term = term * K / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}


}  // namespace

// ---------------------------------------------------------------------------
// hat / vee
// ---------------------------------------------------------------------------

TEST(So3Hat, IsTheStandardCrossProductMatrix) {
  kt::Rng rng = kt::makeRng(1);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 x = kt::randomInBall(rng, 10.0), v = kt::randomInBall(rng, 10.0);
    worst = std::max(worst, (hat(x) * v - x.cross(v)).norm() / (x.norm() * v.norm()));
    const Mat3 H = hat(x);
    // ERRATA E1: the paper prints H(1,2) = x1 and H(2,1) = -x1; the standard map is:
    EXPECT_EQ(H(0, 0), 0.0);
    EXPECT_EQ(H(1, 1), 0.0);
    EXPECT_EQ(H(2, 2), 0.0);
    EXPECT_EQ(H(0, 1), -x.z());
    EXPECT_EQ(H(0, 2), x.y());
    EXPECT_EQ(H(1, 0), x.z());
    EXPECT_EQ(H(1, 2), -x.x());
    EXPECT_EQ(H(2, 0), -x.y());
    EXPECT_EQ(H(2, 1), x.x());
    EXPECT_EQ((H + H.transpose()).norm(), 0.0);
    EXPECT_EQ(vee(H), x);
    // veeAntisym(A) = (A - A^T)^vee for any A
    Mat3 A = kt::randomMatrix(rng);
    EXPECT_LE((veeAntisym(A) - vee(Mat3(A - A.transpose()))).norm(), 1e-15);
  }
  kt::report("hat(x) v vs x cross v (relative)", worst);
  EXPECT_LE(worst, 1e-15);
}

// ---------------------------------------------------------------------------
// exp
// ---------------------------------------------------------------------------

TEST(So3Exp, MatchesPowerSeriesOnAllBranches) {
  kt::Rng rng = kt::makeRng(2);
  double worst = 0.0;
  const double radii[] = {0.0, 1e-12, 1e-8, 1e-5, 0.5 * tol::kSmallAngle, 0.999 * tol::kSmallAngle,
                          tol::kSmallAngle, 1.001 * tol::kSmallAngle, 2 * tol::kSmallAngle,
                          1e-3, 0.1, 1.0, 2.0, 3.0, std::numbers::pi, 4.0, 10.0};
  for (double r : radii)
    for (int k = 0; k < 50; ++k) {
      const Vec3 phi = r * kt::randomUnit(rng);
      worst = std::max(worst, (so3::exp(phi) - seriesExp(phi)).norm());
    }
  for (int k = 0; k < 2000; ++k) {
    const Vec3 phi = kt::randomInBall(rng, std::numbers::pi);
    worst = std::max(worst, (so3::exp(phi) - seriesExp(phi)).norm());
  }
  kt::report("so3::exp vs power series (Frobenius, absolute)", worst);
  EXPECT_LE(worst, 3e-14);  // the series oracle squares up to 6 times for |phi| = 10
  EXPECT_EQ(so3::exp(Vec3::Zero()), Mat3::Identity());
}

TEST(So3Exp, IsOrthogonalWithUnitDeterminant) {
  kt::Rng rng = kt::makeRng(3);
  double worst_orth = 0.0, worst_det = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double r = std::pow(10.0, kt::uniform(rng, -14.0, 1.3));  // 1e-14 .. 20 rad
    const Mat3 R = so3::exp(r * kt::randomUnit(rng));
    worst_orth = std::max(worst_orth, so3::orthogonalityError(R));
    worst_det = std::max(worst_det, std::abs(R.determinant() - 1.0));
  }
  kt::report("||R^T R - I|| of so3::exp", worst_orth);
  EXPECT_LE(worst_orth, 2e-15);
  EXPECT_LE(worst_det, 2e-15);
}

// ---------------------------------------------------------------------------
// log
// ---------------------------------------------------------------------------

TEST(So3Log, RoundTripsAtRandom) {
  kt::Rng rng = kt::makeRng(4);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 phi = kt::randomInBall(rng, std::numbers::pi - 1e-3);
    const Vec3 back = so3::log(so3::exp(phi));
    worst = std::max(worst, (back - phi).norm());
  }
  kt::report("|log(exp(phi)) - phi|, random |phi| < pi - 1e-3", worst);
  EXPECT_LE(worst, 1e-12);
  // log also inverts an independently built rotation (the quaternion formula)
  double worst_q = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 phi = kt::randomInBall(rng, std::numbers::pi - 1e-3);
    worst_q = std::max(worst_q, (so3::log(kt::expq(phi)) - phi).norm());
  }
  kt::report("|log(expq(phi)) - phi| (independent exp)", worst_q);
  EXPECT_LE(worst_q, 1e-12);
  EXPECT_EQ(so3::log(Mat3::Identity()), Vec3::Zero());
}

TEST(So3Log, RoundTripsNearZeroOnBothSidesOfTheSeriesBranch) {
  kt::Rng rng = kt::makeRng(5);
  const double s = tol::kSmallAngle;
  const double angles[] = {1e-300, 1e-20, 1e-12, 1e-8, 1e-5, 0.5 * s, 0.999 * s, s, 1.001 * s, 2.0 * s, 1e-3};
  double worst = 0.0;
  for (double a : angles)
    for (int k = 0; k < 200; ++k) {
      const Vec3 phi = a * kt::randomUnit(rng);
      const double e1 = (so3::log(so3::exp(phi)) - phi).norm() / a;
      const double e2 = (so3::log(kt::expq(phi)) - phi).norm() / a;
      worst = std::max({worst, e1, e2});
      EXPECT_NEAR(so3::angle(kt::expq(phi)), a, 1.5e-15 * a + 1e-300) << "angle " << a;
    }
  kt::report("|log(exp(phi)) - phi| / |phi|, |phi| in [1e-300, 1e-3]", worst);
  EXPECT_LE(worst, 1e-13);
}

TEST(So3Log, RoundTripsNearPiOnBothSidesOfTheAxisBranch) {
  kt::Rng rng = kt::makeRng(6);
  // the symmetric-part branch starts where 1 + cos(th) = kNearPiCos
  const double d_branch = std::acos(1.0 - tol::kNearPiCos);  // pi - th at the switch
  const double deltas[] = {1e-12, 1e-9, 1e-6, 1e-4, 0.99 * d_branch, 1.01 * d_branch, 1e-2};
  double worst = 0.0;
  for (double delta : deltas)
    for (int k = 0; k < 500; ++k) {
      const Vec3 u = kt::randomUnit(rng);
      // built with delta exact: the true rotation vector is (pi - delta) u
      const Mat3 R = kt::nearPi(u, delta);
      const Vec3 want = (std::numbers::pi - delta) * u;
      const Vec3 got = so3::log(R);
      worst = std::max(worst, (got - want).norm());
      // through so3::exp too (angle std::numbers::pi - delta rounds, so compare to its own input)
      const Vec3 phi = (std::numbers::pi - delta) * u;
      worst = std::max(worst, (so3::log(so3::exp(phi)) - phi).norm());
    }
  kt::report("|log(R) - phi|, angle pi - delta, delta in [1e-12, 1e-2]", worst);
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(worst, 1e-12);  // what is actually achieved (tighter than the 1e-9 brief)
}

TEST(So3Log, ExactlyPiGivesPlusOrMinusTheAxis) {
  kt::Rng rng = kt::makeRng(7);
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 u = kt::randomUnit(rng);
    // R = 2 u u^T - I: exactly symmetric, rotation by pi about u
    const Mat3 R = 2.0 * u * u.transpose() - Mat3::Identity();
    worst = std::max(worst, kt::piAwareError(so3::log(R), std::numbers::pi * u));
    worst = std::max(worst, kt::piAwareError(so3::log(so3::exp(std::numbers::pi * u)), std::numbers::pi * u));
    // exactly pi about a coordinate axis (the largest-diagonal column choice)
    const int j = k % 3;
    const Mat3 Rj = 2.0 * Vec3::Unit(j) * Vec3::Unit(j).transpose() - Mat3::Identity();
    worst = std::max(worst, kt::piAwareError(so3::log(Rj), std::numbers::pi * Vec3::Unit(j)));
  }
  kt::report("|log(R_pi) -/+ pi u|", worst);
  EXPECT_LE(worst, 1e-12);
}

// ---------------------------------------------------------------------------
// dexpInvRight: for R(t) = R0 exp(u(t)^) with dR/dt = R w^, du/dt = J_r(u)^-1 w.
// Oracle: exp(u)^T d/ds exp(u + s du)|_0 = (J_r(u) du)^, computed by a central
// difference of so3::exp (checked against the power series above), so
// exp(u)^T [exp(u + h du) - exp(u - h du)] / (2h) must equal w^.
// ---------------------------------------------------------------------------

TEST(So3DexpInvRight, InvertsTheFiniteDifferenceOfExp) {
  kt::Rng rng = kt::makeRng(8);
  const double s = tol::kSmallAngle;
  const double radii[] = {0.0, 1e-9, 1e-6, 0.5 * s, 0.999 * s, 1.001 * s, 2 * s, 1e-2, 0.3, 1.0, 2.0, 3.0, 3.1, 4.0, 6.0};
  double worst = 0.0;
  for (double r : radii)
    for (int k = 0; k < 100; ++k) {
      const Vec3 u = r * kt::randomUnit(rng);
      const Vec3 w = kt::randomInBall(rng, 2.0);
      const Vec3 du = so3::dexpInvRight(u, w);
      const double h = 1e-3 / std::max(1.0, du.norm());
      auto E = [&](double t) { return seriesExp(u + t * du); };  // independent exp
      const Mat3 D = (8.0 * (E(h) - E(-h)) - (E(2 * h) - E(-2 * h))) / (12.0 * h);
      const Mat3 W = seriesExp(u).transpose() * D;  // must be w^
      const double e = (W - hat(w)).norm() / w.norm();
      worst = std::max(worst, e);
    }
  kt::report("dexpInvRight vs FD of exp (relative)", worst);
  EXPECT_LE(worst, 1e-9);
}

// ---------------------------------------------------------------------------
// quaternions
// ---------------------------------------------------------------------------

TEST(So3Quaternion, RoundTripsWithNonNegativeScalarPart) {
  kt::Rng rng = kt::makeRng(9);
  double worst_R = 0.0, worst_q = 0.0, worst_ind = 0.0;
  for (int k = 0; k < 20000; ++k) {
    Mat3 R;
    if (k % 4 == 3) {
      R = kt::nearPi(kt::randomUnit(rng), std::pow(10.0, kt::uniform(rng, -12.0, -1.0)));
    } else {
      R = kt::randomRotation(rng);
    }
    const Quat q = so3::toQuaternion(R);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    worst_R = std::max(worst_R, (so3::fromQuaternion(q) - R).norm());
    // independent conversion of the returned quaternion
    worst_ind = std::max(worst_ind, (kt::quatToMatrix(q.w(), q.vec()) - R).norm());

    // quaternion -> matrix -> quaternion, sign-normalised
    Eigen::Vector4d c(kt::normal(rng), kt::normal(rng), kt::normal(rng), kt::normal(rng));
    c *= kt::uniform(rng, 0.2, 5.0) / c.norm();  // not unit: fromQuaternion normalises
    const Quat q0(c(0), c(1), c(2), c(3));
    const Quat q1 = so3::toQuaternion(so3::fromQuaternion(q0));
    const Eigen::Vector4d want = (q0.w() >= 0 ? 1.0 : -1.0) * Eigen::Vector4d(q0.w(), q0.x(), q0.y(), q0.z()) / c.norm();
    worst_q = std::max(worst_q, (Eigen::Vector4d(q1.w(), q1.x(), q1.y(), q1.z()) - want).norm());
    EXPECT_GE(q1.w(), 0.0);
  }
  kt::report("fromQuaternion(toQuaternion(R)) - R", worst_R);
  kt::report("toQuaternion(fromQuaternion(q)) - q (sign fixed)", worst_q);
  EXPECT_LE(worst_R, 1e-14);
  EXPECT_LE(worst_ind, 1e-14);
  EXPECT_LE(worst_q, 1e-14);
  // exactly pi: w = 0, the vector part is the axis up to sign
  const Vec3 u = Vec3(1.0, -2.0, 0.5).normalized();
  const Quat qpi = so3::toQuaternion(2.0 * u * u.transpose() - Mat3::Identity());
  EXPECT_GE(qpi.w(), 0.0);
  EXPECT_LE(qpi.w(), 1e-15);
  EXPECT_LE(kt::piAwareError(qpi.vec(), u), 1e-15);
}

// ---------------------------------------------------------------------------
// project
// ---------------------------------------------------------------------------

TEST(So3Project, RecoversTheOrthogonalPolarFactor) {
  kt::Rng rng = kt::makeRng(10);
  double worst_polar = 0.0, worst_orth = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Mat3 R = kt::randomRotation(rng);
    const Mat3 G = kt::randomMatrix(rng);
    const Mat3 S = 0.5 * (G + G.transpose());  // (no in-place transpose: Eigen aliasing)
    // A = R (I + eps S) with I + eps S symmetric positive definite: polar factor R
    for (double eps : {1e-9, 1e-6, 1e-3, 0.1}) {
      const Mat3 A = R * (Mat3::Identity() + eps * S);
      const Mat3 P = so3::project(A);
      worst_polar = std::max(worst_polar, (P - R).norm());
      worst_orth = std::max(worst_orth, so3::orthogonalityError(P));
      EXPECT_NEAR(P.determinant(), 1.0, 1e-14);
    }
    // a general perturbation: the result is a rotation at least as close to A as R
    const Mat3 A = R + 1e-7 * kt::randomMatrix(rng);
    const Mat3 P = so3::project(A);
    EXPECT_LE(so3::orthogonalityError(P), 1e-14);  // Jacobi SVD: a few ulp
    EXPECT_LE((A - P).norm(), (A - R).norm() + 1e-15);
    EXPECT_LE((P - R).norm(), 4e-7);
  }
  kt::report("project(R (I + eps S)) - R", worst_polar);
  EXPECT_LE(worst_polar, 1e-14);
  EXPECT_LE(worst_orth, 1e-14);
}
