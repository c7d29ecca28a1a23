// Numerical evidence for the paper's errata (docs/errata.md). Each test shows
// the printed statement failing and the implemented one holding. E1 and E3
// are in test_so3.cpp and test_potential.cpp, E2 and T_r in test_control.cpp.

#include <numbers>
#include <Eigen/Eigenvalues>

#include "keepout/control/bounds.hpp"
#include "keepout/potential/potential.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

constexpr double kAlpha = 20.0;

// e_r along the family R_e(theta) = exp(theta e3^) of Example 1: the
// boresight stays in the xy-plane and e_r is parallel to e3.
double erZ(const ConeSet& cones_D, double alpha, double theta) {
  return evaluatePotential(kt::expq(Vec3(0, 0, theta)), cones_D, alpha, true, false).e_r.z();
}

// The critical point of Psi on the far side of the cone (ERRATA E6), by
// bisection of e_r,z on (cone edge, 1 rad).
double saddleAngle(const ConeSet& cones_D, double alpha) {
  const Vec3& y = cones_D[0].axis;
  const double edge = std::atan2(y.y(), y.x()) + cones_D[0].half_angle;  // boresight azimuth at the far edge
  double lo = edge + 1e-12, hi = 1.0;
  EXPECT_LT(erZ(cones_D, alpha, lo), 0.0);
  EXPECT_GT(erZ(cones_D, alpha, hi), 0.0);
  for (int k = 0; k < 200 && hi - lo > 1e-15; ++k) {
    const double mid = 0.5 * (lo + hi);
    (erZ(cones_D, alpha, mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// E6: Theorem 1(ii) claims a unique critical point; Example 1 has a saddle
// next to the cone for every alpha, at the values of the ERRATA table.
TEST(Errata, E6_SaddleNextToTheCone) {
  const kt::Example ex = kt::example1();
  struct Row { double alpha, tr, margin_deg; };
  for (const Row r : {Row{5, 2.62, 1.81}, Row{20, 2.65, 0.67}, Row{500, 2.66, 0.03}}) {
    const double th = saddleAngle(ex.cones_D, r.alpha);
    const Mat3 R = kt::expq(Vec3(0, 0, th));
    const PotentialEval p = evaluatePotential(R, ex.cones_D, r.alpha, true, true);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    EXPECT_LT(p.e_r.norm(), 1e-12) << "a critical point: e_r = 0";
    EXPECT_NEAR(R.trace(), r.tr, 0.01) << "alpha " << r.alpha;
    EXPECT_NEAR(ex.cones_D.angularMargin(0, R) * 180.0 / std::numbers::pi, r.margin_deg, 0.01) << "alpha " << r.alpha;
    // At a critical point J is the Riemannian Hessian: symmetric, and here of
    // index one (one negative eigenvalue): a saddle, not a minimum.
    const Mat3 J = p.J_er_wrt_dR();
    EXPECT_LT((J - J.transpose()).norm(), 1e-9 * J.norm());
    const Vec3 ev = Eigen::SelfAdjointEigenSolver<Mat3>(0.5 * (J + J.transpose())).eigenvalues();
    EXPECT_LT(ev[0], 0.0);
    EXPECT_GT(ev[1], 0.0);
    kt::report("E6 saddle rotation about z [rad]", th);
  }
  EXPECT_NEAR(saddleAngle(ex.cones_D, kAlpha), 0.604, 0.001) << "the saddle of the ERRATA at alpha = 20";
}

// E4: Lemma 5 prints ||grad Psi_y|| = 1/(alpha delta) as an equality; it is
// an upper bound and sums over the constraints: <= n / (alpha delta).
TEST(Errata, E4_BarrierGradientIsABoundNotAnEquality) {
  const kt::Example ex = kt::example2();
  kt::Rng rng = kt::makeRng(4);
  double worst_ratio = 0.0;
  int strict = 0;  // states where the printed equality is off by > 1 %
  for (int k = 0; k < 2000; ++k) {
    const Mat3 R = kt::randomAdmissible(rng, ex.cones_D, 1e-3);
    double delta = INFINITY;
    Vec3 B = Vec3::Zero();
    for (int i = 0; i < ex.cones_D.size(); ++i) {
      const double m = kt::marginOf(ex.cones_D, i, R);
      delta = std::min(delta, m);
      B += ex.cones_D.boresight().cross(R.transpose() * ex.cones_D[i].axis) / (kAlpha * m);
    }
    // |d Psi_y / d(body rotation)| = |B|, computed here from its definition.
    const double bound = ex.cones_D.size() / (kAlpha * delta);
    worst_ratio = std::max(worst_ratio, B.norm() / bound);
    if (std::abs(B.norm() * kAlpha * delta - 1.0) > 0.01) ++strict;
  }
  EXPECT_LE(worst_ratio, 1.0);
  EXPECT_GT(strict, 1000) << "the printed equality fails at most states";
  kt::report("E4 max |grad Psi_y| / (n/(alpha delta))", worst_ratio);
}

// E9: in Example 2, cones 1 and 2 are 28.9 deg apart with 20 + 20 deg
// half-angles: Assumption 3 fails for the paper's own example.
TEST(Errata, E9_Example2ConesOverlap) {
  const kt::Example ex = kt::example2();
  std::array<ConeOverlap, 8> ov;
  ASSERT_EQ(ex.cones_N.overlaps(ov), 1);
  EXPECT_EQ(ov[0].i, 0);
  EXPECT_EQ(ov[0].j, 1);
  EXPECT_NEAR(ov[0].separation * 180.0 / std::numbers::pi, 28.88, 0.01);
  EXPECT_NEAR(ov[0].half_angle_sum * 180.0 / std::numbers::pi, 40.0, 1e-12);
}

// E8: Example 2's axis e = [0, -0.4155, -0.8942] is not a unit vector; the
// literal exponential exp(3.1180 e^) is a rotation of 3.074 rad.
TEST(Errata, E8_Example2AxisIsNotUnit) {
  const Vec3 e(0.0, -0.4155, -0.8942);
  EXPECT_NEAR(e.norm(), 0.986, 5e-4);
  EXPECT_NEAR(so3::angle(so3::exp(3.1180 * e)), 3.074, 5e-4);
}

// E10: Lemma 7(i)'s upper bound Psi <= B |e_r|^2 with B = (r2 - 2/(alpha m))^-2
// fails near the identity, where Psi / |e_r|^2 -> 1 / (1 - Psi_y(I)).
TEST(Errata, E10_Lemma7UpperBoundFailsNearIdentity) {
  const kt::Example ex = kt::example1();
  const double m = ex.cones_D.margin(0, Mat3::Identity());  // the desired margin bounds m of Lemma 7 here
  const double B_printed = std::pow(2.0 / (kAlpha * m), -2.0);  // r2 = min |Psi_y| = 0
  const PotentialEval p = evaluatePotential(kt::expq(Vec3(1e-4, -2e-4, 1e-4)), ex.cones_D, kAlpha, true, false);
  const double ratio = p.psi / p.e_r.squaredNorm();
  EXPECT_NEAR(ratio, 1.0 / (1.0 - p.psi_y), 1e-3);
  EXPECT_GT(ratio, 3.0 * B_printed) << "Psi <= B |e_r|^2 is violated";
  kt::report("E10 Psi/|e_r|^2 near identity", ratio);
  kt::report("E10 printed B", B_printed);
}

// E11 (found here): Lemma 5 prints ||grad Psi_x|| = sqrt(Psi_x (Psi_x + 4) / 8).
// With ||grad Psi_x|| = sin(phi/2)/sqrt(2) and Psi_x = 4 sin^2(phi/4) it is
// sqrt(Psi_x (4 - Psi_x) / 8). The Frobenius norm of the Riemannian gradient
// -(I - R^2) / (4 sqrt(1 + tr R)) is computed here directly.
TEST(Errata, E11_Lemma5GradientNorm) {
  kt::Rng rng = kt::makeRng(11);
  double max_err_fixed = 0.0, min_err_printed = INFINITY;
  for (int k = 0; k < 500; ++k) {
    const Mat3 R = kt::randomAdmissible(rng, ConeSet{}, 0.0, 1e-2, 1e-2);
    const double grad = (Mat3::Identity() - R * R).norm() / (4.0 * std::sqrt(1.0 + R.trace()));
    const double px = 2.0 - std::sqrt(1.0 + R.trace());
    max_err_fixed = std::max(max_err_fixed, std::abs(grad - std::sqrt(px * (4.0 - px) / 8.0)) / grad);
    min_err_printed = std::min(min_err_printed, std::abs(grad - std::sqrt(px * (px + 4.0) / 8.0)) / grad);
  }
  EXPECT_LT(max_err_fixed, 1e-12);
  EXPECT_GT(min_err_printed, 1e-5);
  kt::report("E11 corrected Lemma 5, max rel. error", max_err_fixed);
  kt::report("E11 printed Lemma 5, min rel. error", min_err_printed);
}

// E2: Lemma 1's bound is 1/(k1(1-p)) + 1/(k2(q-1)). Check it against the
// settling time of the comparison system dV/dt = -k1 V^p - k2 V^q from a large
// V(0), integrated here with a fine explicit scheme on ln V.
TEST(Errata, E2_Lemma1SettlingBound) {
  const double k1 = 0.7, k2 = 0.1, p = 0.6, q = 1.4;
  const double bound = 1.0 / (k1 * (1.0 - p)) + 1.0 / (k2 * (q - 1.0));
  // T(V0) = int_0^V0 dV / (k1 V^p + k2 V^q); with V = e^x the integrand is smooth.
  double T = 0.0;
  const double x0 = -60.0, x1 = 60.0, dx = 1e-4;
  for (double x = x0; x < x1; x += dx) {
    const double xm = x + 0.5 * dx, V = std::exp(xm);
    T += V / (k1 * std::pow(V, p) + k2 * std::pow(V, q)) * dx;
  }
  EXPECT_LT(T, bound);
  EXPECT_GT(T, 0.4 * bound) << "the corrected bound is of the right size";
  const double printed = 1.0 / (k1 * (1.0 - p)) + (k2 * (q - 1.0));
  EXPECT_LT(printed, T) << "the printed bound is not a bound here";
}
