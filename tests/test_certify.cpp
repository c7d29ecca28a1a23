// keepout certify: the critical points of Psi for the paper's Example 1, at
// the alphas of the ERRATA E6 table.

#include "keepout/campaign/critical_points.hpp"
#include "test_support.hpp"

using namespace keepout;

TEST(Certify, Example1HasTheMinimumAndOneSaddleAtEveryAlpha) {
  const kt::Example ex = kt::example1();
  const double delta = ex.cones_D.margin(0, Mat3::Identity());
  struct Row { double alpha, tr, margin_deg; };
  for (const Row r : {Row{5, 2.62, 1.81}, Row{20, 2.65, 0.67}, Row{500, 2.66, 0.03}}) {
    CertifyOptions opt;
    opt.starts = 200;
    const CertifyReport rep = certifyCriticalPoints(ex.cones_D, r.alpha, true, delta, opt);
    ASSERT_EQ(rep.points.size(), 2u) << "alpha " << r.alpha;
    const CriticalPoint& min = rep.points[0];
    EXPECT_EQ(min.type, CriticalPointType::Minimum);
    EXPECT_LT(so3::angle(min.R_DB), 1e-9);
    EXPECT_TRUE(min.in_delta_set);
    const CriticalPoint& saddle = rep.points[1];
    EXPECT_EQ(saddle.type, CriticalPointType::Saddle1) << "alpha " << r.alpha;
    EXPECT_NEAR(saddle.R_DB.trace(), r.tr, 0.01) << "alpha " << r.alpha;
    EXPECT_NEAR(saddle.margin_deg[0], r.margin_deg, 0.01) << "alpha " << r.alpha;
    EXPECT_FALSE(saddle.in_delta_set) << "the saddle lies in the gap the theorem excludes";
    EXPECT_LE(saddle.residual, opt.tolerance);
    // an independent check that it is a critical point: Psi is stationary
    // along every body axis (central differences)
    for (int j = 0; j < 3; ++j) {
      const auto psi = [&](double h) {
        return evaluatePotential(saddle.R_DB * kt::expq(h * Vec3::Unit(j)), ex.cones_D, r.alpha, true, false).psi;
      };
      EXPECT_LT(std::abs(kt::centralDiff4Scalar(psi, 1e-6)), 1e-8);  // h well below the 0.03 deg margin at alpha = 500
    }
    EXPECT_EQ(rep.converged + rep.failed, opt.starts);
    // At the identity J = (1 - Psi_y) J_a(I) = (1 - Psi_y)/2 I: a = 0 and Psi_x = 0
    // remove the barrier's terms, so all three eigenvalues are equal.
    EXPECT_NEAR(rep.hessian_at_identity[0], rep.hessian_at_identity[2], 1e-12);
    const double psi_y_I = std::log(delta / (1.0 + ex.cones_D[0].cos_half)) / r.alpha;
    EXPECT_NEAR(rep.hessian_at_identity[0], 0.5 * (1.0 - psi_y_I), 1e-12);
  }
}

TEST(Certify, WithoutTheBarrierOnlyTheIdentity) {
  const kt::Example ex = kt::example2();
  CertifyOptions opt;
  opt.starts = 100;
  const CertifyReport rep = certifyCriticalPoints(ex.cones_D, 20.0, false, 0.1, opt);
  ASSERT_EQ(rep.points.size(), 1u);
  EXPECT_EQ(rep.points[0].type, CriticalPointType::Minimum);
  EXPECT_NEAR(rep.hessian_at_identity[0], 0.5, 1e-12) << "Psi_x: J(I) = I/2";
}
