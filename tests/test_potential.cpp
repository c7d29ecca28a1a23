// The barrier potential Psi, its gradient e_r and the Jacobian J of e_r.
//
// Oracles (none uses the quantity under test):
//  * Psi from its definition, computed here (margins, logs, 2 - sqrt(1+tr));
//  * dPsi/dt = e_w . e_r checked by central differences of Psi along
//    R(t) = R exp(t e_w^) (ERRATA E3);
//  * J checked column by column against central differences of e_r on SO(3);
//  * closed forms near the identity (e_r = (1-Psi_y) sin(phi/2) u + ...,
//    Psi_x = 4 sin^2(phi/4)) and near the antipode (unconstrained e_r is the
//    quaternion vector part q_v and J = (q_w I + q_v^)/2, 1 + tr R = 4 q_w^2).
// Rotations are built from quaternions in test_support.hpp (not so3::exp).

#include <numbers>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "keepout/potential/potential.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

struct Case {
  const char* name;
  ConeSet cones;  // axes in the desired frame
};

std::vector<Case> coneCases() {
  const kt::Example e1 = kt::example1(), e2 = kt::example2();
  return {{"no cones", ConeSet()}, {"Example 1", e1.cones_D}, {"Example 2", e2.cones_D}};
}

PotentialEval eval(const Mat3& R, const ConeSet& c, double alpha, bool barrier = true, bool jac = true) {
  return evaluatePotential(R, c, alpha, barrier, jac);
}

/// Psi from its definition (eq. psi, psi_x), written independently.
/// Accurate away from tr R = 3 and tr R = -1 (naive Psi_x).
struct PsiParts {
  double x, y, psi;
};
PsiParts psiByDefinition(const Mat3& R, const ConeSet& c, double alpha, bool barrier) {
  PsiParts p;
  p.x = 2.0 - std::sqrt(1.0 + R.trace());
  p.y = 0.0;
  if (barrier)
    for (int i = 0; i < c.size(); ++i)
      p.y += std::log(kt::marginOf(c, i, R) / (1.0 + std::cos(c[i].half_angle))) / alpha;
  p.psi = p.x * (1.0 - p.y);
  return p;
}

/// The barrier sum sum_i (g x R^T y_i) / (alpha m_i) of ERRATA E3 (corrected).
Vec3 barrierSumCorrected(const Mat3& R, const ConeSet& c, double alpha) {
  Vec3 b = Vec3::Zero();
  for (int i = 0; i < c.size(); ++i)
    b += c.boresight().cross(R.transpose() * c[i].axis) / (alpha * kt::marginOf(c, i, R));
  return b;
}

/// e_r AS PRINTED in the paper (eq. e_r), with the wrong barrier term
/// (R_e^T g) x y_i. Implemented here only to show that it fails (ERRATA E3).
Vec3 erPrinted(const Mat3& R, const ConeSet& c, double alpha) {
  const PsiParts p = psiByDefinition(R, c, alpha, true);
  const Vec3 v = veeAntisym(R);
  Vec3 e = (1.0 - p.y) / (2.0 * std::sqrt(1.0 + R.trace())) * v;
  for (int i = 0; i < c.size(); ++i)
    e += p.x * (R.transpose() * c.boresight()).cross(c[i].axis) / (alpha * kt::marginOf(c, i, R));
  return e;
}

/// Step for a central difference along a curve of angular speed `speed`
/// starting at margin m: keeps the stencil well inside the barrier's scale.
double stepFor(double m, double speed) { return std::min(1e-3, 1e-2 * m) / speed; }

}  // namespace

// ---------------------------------------------------------------------------
// Psi itself
// ---------------------------------------------------------------------------

TEST(PotentialValue, MatchesTheDefinition) {
  kt::Rng rng = kt::makeRng(101);
  double worst = 0.0;
  for (const Case& cs : coneCases())
    for (bool barrier : {true, false})
      for (int k = 0; k < 500; ++k) {
        const Mat3 R = kt::randomAdmissible(rng, cs.cones, 1e-4, 1e-2, 0.1);
        const PotentialEval p = eval(R, cs.cones, 20.0, barrier, false);
        ASSERT_EQ(p.status, DomainStatus::Ok);
        const PsiParts d = psiByDefinition(R, cs.cones, 20.0, barrier);
        worst = std::max({worst, std::abs(p.psi_x - d.x) / d.x, std::abs(p.psi_y - d.y) / std::max(1e-3, std::abs(d.y)),
                          std::abs(p.psi - d.psi) / d.psi});
        EXPECT_LE(std::abs(p.s2 - (1.0 + R.trace())), 1e-14);
        EXPECT_LE(std::abs(p.d - (3.0 - R.trace())), 1e-14);
        // the barrier part e_b of e_r (ERRATA E7): Psi_x sum_i (g x R^T y_i)/(alpha m_i)
        const Vec3 eb = barrier ? Vec3(d.x * barrierSumCorrected(R, cs.cones, 20.0)) : Vec3::Zero();
        EXPECT_LE((p.e_b - eb).norm(), 1e-12 * std::max(1.0, eb.norm()));
      }
  kt::report("Psi, Psi_x, Psi_y vs definition (relative)", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(PotentialValue, PsiXClosedFormAndSigns) {
  kt::Rng rng = kt::makeRng(102);
  double worst = 0.0;
  for (const Case& cs : coneCases())
    for (int k = 0; k < 3000; ++k) {
      // angle log-uniform in [1e-12, pi - 1e-12], built exactly from a quaternion
      const double phi = k % 2 ? std::pow(10.0, kt::uniform(rng, -12.0, std::log10(std::numbers::pi)))
                               : std::numbers::pi - std::pow(10.0, kt::uniform(rng, -12.0, 0.0));
      const Vec3 u = kt::randomUnit(rng);
      const Mat3 R = kt::quatToMatrix(std::cos(0.5 * phi), std::sin(0.5 * phi) * u);
      if (kt::minMarginOf(cs.cones, R) <= 1e-6) continue;
      const PotentialEval p = eval(R, cs.cones, 20.0, true, false);
      ASSERT_EQ(p.status, DomainStatus::Ok);
      const double sq = std::sin(0.25 * phi);
      worst = std::max(worst, std::abs(p.psi_x - 4.0 * sq * sq) / (4.0 * sq * sq));
      EXPECT_GT(p.psi, 0.0) << "Psi must vanish only at the identity (phi = " << phi << ")";
      EXPECT_LE(p.psi_y, 0.0);
      if (cs.cones.empty()) {
        EXPECT_EQ(p.psi_y, 0.0);
      }
    }
  kt::report("Psi_x vs 4 sin^2(phi/4), phi in [1e-12, pi) (relative)", worst);
  EXPECT_LE(worst, 1e-14);
  // Psi = 0 exactly at the identity, for every cone set
  for (const Case& cs : coneCases()) {
    const PotentialEval p = eval(Mat3::Identity(), cs.cones, 20.0);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    EXPECT_EQ(p.psi, 0.0);
    EXPECT_EQ(p.psi_x, 0.0);
    EXPECT_EQ(p.e_r, Vec3::Zero());
    EXPECT_LE(p.psi_y, 0.0);
  }
  // Psi_y attains its maximum 0 when the boresight points away from the axis
  const kt::Example e1 = kt::example1();
  const Vec3 y = e1.cones_D[0].axis;
  // rotate g = x onto -y: m = 1 + cos(theta), ln(m/(1+cos theta)) = 0
  const Vec3 k = Vec3::UnitX().cross(-y);
  const Mat3 R = kt::expq(std::atan2(k.norm(), Vec3::UnitX().dot(-y)) * k.normalized());
  EXPECT_NEAR(eval(R, e1.cones_D, 20.0).psi_y, 0.0, 1e-16);
}

// ---------------------------------------------------------------------------
// dPsi/dt = e_w . e_r (ERRATA E3)
// ---------------------------------------------------------------------------

TEST(PotentialGradient, DPsiDtEqualsEwDotEr) {
  kt::Rng rng = kt::makeRng(103);
  for (const Case& cs : coneCases()) {
    if (cs.cones.empty()) continue;  // covered by "barrier = false" below
    for (bool barrier : {true, false}) {
      double worst = 0.0;
      int n = 0;
      for (int k = 0; k < 250; ++k) {
        const Mat3 R = kt::randomAdmissible(rng, cs.cones, 1e-3, 1e-2);
        const Vec3 ew = kt::uniform(rng, 0.1, 2.0) * kt::randomUnit(rng);
        const PotentialEval p = eval(R, cs.cones, 20.0, barrier, false);
        ASSERT_EQ(p.status, DomainStatus::Ok);
        const double h = stepFor(barrier ? kt::minMarginOf(cs.cones, R) : 1.0, ew.norm());
        auto psi = [&](double t) {
          const PotentialEval q = eval(R * kt::expq(t * ew), cs.cones, 20.0, barrier, false);
          EXPECT_EQ(q.status, DomainStatus::Ok);
          return q.psi;
        };
        const double fd = kt::centralDiff4Scalar(psi, h);
        worst = std::max(worst, std::abs(fd - ew.dot(p.e_r)) / (ew.norm() * p.e_r.norm()));
        ++n;
      }
      EXPECT_GE(n, 200);
      kt::report((std::string("dPsi/dt vs e_w.e_r, ") + cs.name + (barrier ? ", barrier" : ", no barrier")).c_str(),
                 worst);
      EXPECT_LE(worst, 1e-8) << cs.name;
    }
  }
}

// ERRATA E3 regression: the PRINTED barrier term (R_e^T g) x y_i does not give
// the gradient of Psi; the implemented g x R_e^T y_i does.
TEST(PotentialGradient, PrintedBarrierTermFailsTheGradientCheck) {
  kt::Rng rng = kt::makeRng(104);
  const kt::Example e1 = kt::example1(), e2 = kt::example2();
  for (const ConeSet* cones : {&e1.cones_D, &e2.cones_D}) {
    double worst_printed = 0.0, worst_impl = 0.0;
    for (int k = 0; k < 300; ++k) {
      const Mat3 R = kt::randomAdmissible(rng, *cones, 1e-3, 1e-2);
      const Vec3 ew = kt::randomUnit(rng);
      const double h = stepFor(kt::minMarginOf(*cones, R), 1.0);
      auto psi = [&](double t) { return eval(R * kt::expq(t * ew), *cones, 20.0, true, false).psi; };
      const double fd = kt::centralDiff4Scalar(psi, h);
      const Vec3 ep = erPrinted(R, *cones, 20.0);
      const Vec3 ei = eval(R, *cones, 20.0, true, false).e_r;
      worst_printed = std::max(worst_printed, std::abs(fd - ew.dot(ep)) / (ew.norm() * ep.norm()));
      worst_impl = std::max(worst_impl, std::abs(fd - ew.dot(ei)) / (ew.norm() * ei.norm()));
    }
    kt::report("E3: printed barrier term, worst dPsi/dt mismatch", worst_printed);
    kt::report("E3: implemented barrier term, worst dPsi/dt mismatch", worst_impl);
    EXPECT_GT(worst_printed, 0.1);
    EXPECT_LE(worst_impl, 1e-8);
  }
}

// ---------------------------------------------------------------------------
// J = d e_r / d(body-frame rotation)
// ---------------------------------------------------------------------------

TEST(PotentialJacobian, MatchesFiniteDifferencesOfEr) {
  kt::Rng rng = kt::makeRng(105);
  for (const Case& cs : coneCases()) {
    double worst = 0.0;
    for (double alpha : {5.0, 20.0, 100.0})
      for (int k = 0; k < 200; ++k) {
        const Mat3 R = kt::randomAdmissible(rng, cs.cones, 1e-2, 1e-2);
        const PotentialEval p = eval(R, cs.cones, alpha);
        ASSERT_EQ(p.status, DomainStatus::Ok);
        auto er = [&](const Mat3& Q) { return eval(Q, cs.cones, alpha, true, false).e_r; };
        const Mat3 Jfd = kt::fdJacobianSO3(er, R, 1e-6);
        worst = std::max(worst, kt::relErr(p.J_er_wrt_dR(), Jfd));
      }
    kt::report((std::string("J vs FD of e_r (h = 1e-6), ") + cs.name).c_str(), worst);
    EXPECT_LE(worst, 1e-7) << cs.name;
  }
}

// The barrier part e_b = Psi_x B and its two Jacobians (ERRATA E7): for a
// body-frame perturbation, and for cone axes that move as dw_i/dt = w_i x nu
// (y_i(t) = exp(-t (R_e nu)^) y_i). And the rates the law uses, which apply
// the Jacobians without forming them: they are the matrix products, regrouped.
TEST(PotentialJacobian, BarrierPartAndTheAppliedRatesMatchFiniteDifferences) {
  kt::Rng rng = kt::makeRng(107);
  for (const Case& cs : coneCases()) {
    double worst_R = 0.0, worst_y = 0.0, worst_apply = 0.0;
    for (int k = 0; k < 200; ++k) {
      const Mat3 R = kt::randomAdmissible(rng, cs.cones, 1e-2, 1e-2);
      const PotentialEval p = eval(R, cs.cones, 20.0);
      ASSERT_EQ(p.status, DomainStatus::Ok);
      auto eb = [&](const Mat3& Q) { return eval(Q, cs.cones, 20.0, true, false).e_b; };
      worst_R = std::max(worst_R, kt::relErr(p.J_eb_wrt_dR(), kt::fdJacobianSO3(eb, R, 1e-6)));
      const Vec3 nu = kt::randomInBall(rng, 1.0);
      const double h = 1e-6;
      auto ebAxes = [&](double t) {
        return eval(R, cs.cones.inFrame(so3::exp(t * (R * nu))), 20.0, true, false).e_b;
      };
      const Vec3 fd = (ebAxes(h) - ebAxes(-h)) / (2.0 * h);
      worst_y = std::max(worst_y, kt::relErr(Vec3(p.J_eb_wrt_dy() * nu), fd));
      const Vec3 e_w = kt::randomInBall(rng, 1.0);
      worst_apply = std::max({worst_apply, kt::relErr(p.erRate(e_w), Vec3(p.J_er_wrt_dR() * e_w)),
                              kt::relErr(p.erRateAxes(nu), Vec3(p.J_er_wrt_dy() * nu)),
                              kt::relErr(p.ebRate(e_w, nu), Vec3(p.J_eb_wrt_dR() * e_w + p.J_eb_wrt_dy() * nu))});
    }
    kt::report((std::string("J_eb_wrt_dR vs FD of e_b, ") + cs.name).c_str(), worst_R);
    kt::report((std::string("J_eb_wrt_dy nu vs FD of e_b along moving axes, ") + cs.name).c_str(), worst_y);
    kt::report((std::string("applied rates vs the matrix products, ") + cs.name).c_str(), worst_apply);
    EXPECT_LE(worst_R, 1e-7) << cs.name;
    EXPECT_LE(worst_y, 1e-7) << cs.name;
    EXPECT_LE(worst_apply, 1e-13) << cs.name;
  }
}

// Close to the cone boundaries (m from 1e-6 to 1e-2), where J grows like 1/m^2:
// a 5-point stencil with h proportional to m.
TEST(PotentialJacobian, MatchesFiniteDifferencesNearTheCones) {
  kt::Rng rng = kt::makeRng(106);
  const kt::Example e1 = kt::example1(), e2 = kt::example2();
  double worst = 0.0;
  for (const ConeSet* cones : {&e1.cones_D, &e2.cones_D})
    for (int k = 0; k < 300; ++k) {
      const int i = k % cones->size();
      const double m = std::pow(10.0, kt::uniform(rng, -6.0, -2.0));
      const Mat3 R = kt::placeAtMargin(kt::randomAdmissible(rng, *cones, 1e-2, 1e-2), *cones, i, m);
      int which = -1;
      if (kt::minMarginOf(*cones, R, &which) < 0.5 * m || kt::onePlusTrace(R) < 1e-2) continue;
      const PotentialEval p = eval(R, *cones, 20.0);
      ASSERT_EQ(p.status, DomainStatus::Ok);
      auto er = [&](const Mat3& Q) { return eval(Q, *cones, 20.0, true, false).e_r; };
      const Mat3 Jfd = kt::fdJacobianSO3_4(er, R, 2e-3 * kt::minMarginOf(*cones, R));
      worst = std::max(worst, kt::relErr(p.J_er_wrt_dR(), Jfd));
    }
  kt::report("J vs FD of e_r near the cones, m in [1e-6, 1e-2]", worst);
  EXPECT_LE(worst, 1e-6);
}

// ---------------------------------------------------------------------------
// named edge cases
// ---------------------------------------------------------------------------

TEST(PotentialEdge, NearIdentityClosedForms) {
  kt::Rng rng = kt::makeRng(107);
  double worst_psix = 0.0, worst_er = 0.0, worst_J = 0.0;
  for (const Case& cs : coneCases())
    for (double phi : {1e-12, 1e-9, 1e-6, 1e-4, 1e-2})
      for (int k = 0; k < 50; ++k) {
        const Vec3 u = kt::randomUnit(rng);
        const Mat3 R = kt::quatToMatrix(std::cos(0.5 * phi), std::sin(0.5 * phi) * u);
        const PotentialEval p = eval(R, cs.cones, 20.0);
        ASSERT_EQ(p.status, DomainStatus::Ok);
        const double sq = std::sin(0.25 * phi);
        const double psix = 4.0 * sq * sq;
        worst_psix = std::max(worst_psix, std::abs(p.psi_x - psix) / psix);
        // e_r = (1 - Psi_y) sin(phi/2) u + Psi_x sum_i (g x R^T y_i)/(alpha m_i)
        const Vec3 er = (1.0 - p.psi_y) * std::sin(0.5 * phi) * u + psix * barrierSumCorrected(R, cs.cones, 20.0);
        worst_er = std::max(worst_er, kt::relErr(p.e_r, er));
        // J against FD: e_r is smooth through the identity, so the stencil may straddle it
        auto erf = [&](const Mat3& Q) { return eval(Q, cs.cones, 20.0, true, false).e_r; };
        worst_J = std::max(worst_J, kt::relErr(p.J_er_wrt_dR(), kt::fdJacobianSO3(erf, R, 1e-6)));
      }
  kt::report("near identity: Psi_x vs 4 sin^2(phi/4) (relative)", worst_psix);
  kt::report("near identity: e_r vs closed form (relative)", worst_er);
  kt::report("near identity: J vs FD (relative)", worst_J);
  EXPECT_LE(worst_psix, 1e-15);
  EXPECT_LE(worst_er, 1e-14);
  EXPECT_LE(worst_J, 1e-7);
  // at R = I exactly: e_r = 0, J = (1 - Psi_y(I))/2 I (J_a = I/2, Psi_x = 0, a = 0)
  for (const Case& cs : coneCases()) {
    const PotentialEval p = eval(Mat3::Identity(), cs.cones, 20.0);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    EXPECT_LE((p.J_er_wrt_dR() - 0.5 * (1.0 - p.psi_y) * Mat3::Identity()).norm(), 1e-15);
  }
}

TEST(PotentialEdge, NearTheAntipodeStaysFiniteAndAccurate) {
  kt::Rng rng = kt::makeRng(108);
  const ConeSet none;  // sensor 0: body x
  const kt::Example e1 = kt::example1();
  double worst_s2 = 0.0, worst_er = 0.0, worst_J = 0.0, worst_fd = 0.0, worst_fd3 = 0.0, naive_at_1e9 = 0.0;
  for (double delta : {1e-9, 1e-6, 1e-3})
    for (int k = 0; k < 200; ++k) {
      const Vec3 u = kt::randomUnit(rng);
      // rotation by pi - delta; quaternion w = sin(delta/2), q_v = cos(delta/2) u
      const double w = std::sin(0.5 * delta);
      const Vec3 qv = std::cos(0.5 * delta) * u;
      const Mat3 R = kt::quatToMatrix(w, qv);
      // unconstrained: closed forms
      const PotentialEval p = eval(R, none, 20.0);
      ASSERT_EQ(p.status, DomainStatus::Ok);
      ASSERT_TRUE(p.e_r.allFinite() && p.J_er_wrt_dR().allFinite());
      const double s2 = 4.0 * w * w;  // = 2 (1 + cos phi)
      worst_s2 = std::max(worst_s2, std::abs(p.s2 - s2) / s2);
      EXPECT_LE(std::abs(p.psi_x - (2.0 - 2.0 * w)), 1e-15);
      worst_er = std::max(worst_er, (p.e_r - qv).norm());
      const Mat3 Jcf = 0.5 * (w * Mat3::Identity() + hat(qv));
      worst_J = std::max(worst_J, (p.J_er_wrt_dR() - Jcf).norm());
      if (delta == 1e-9) {
        // The literal derivative of v/(2s), (tr R I - R^T)/(2s) + v v^T/(4 s^3), even
        // with the stable s^2 = |v|^2/(3 - tr R): two ~1/s terms cancel, and this
        // check fails (ERRATA numerical traps). Shows the check can fail.
        const Vec3 v = veeAntisym(R);
        const double s = std::sqrt(v.squaredNorm() / (3.0 - R.trace()));
        const Mat3 Jnaive = (R.trace() * Mat3::Identity() - R.transpose()) / (2.0 * s) +
                            v * v.transpose() / (4.0 * s * s * s);
        naive_at_1e9 = std::max(naive_at_1e9, (Jnaive - Jcf).norm());
      }
      // with Example 1's cone (when admissible): finite, and FD-consistent where
      // FD is meaningful (h well below delta so the stencil keeps q_w > 0)
      if (kt::minMarginOf(e1.cones_D, R) < 1e-2) continue;
      const PotentialEval pc = eval(R, e1.cones_D, 20.0);
      ASSERT_EQ(pc.status, DomainStatus::Ok);
      ASSERT_TRUE(pc.e_r.allFinite() && pc.J_er_wrt_dR().allFinite());
      EXPECT_LT(pc.J_er_wrt_dR().norm(), 1e3);
      auto er = [&](const Mat3& Q) { return eval(Q, e1.cones_D, 20.0, true, false).e_r; };
      if (delta == 1e-6)
        worst_fd = std::max(worst_fd, kt::relErr(pc.J_er_wrt_dR(), kt::fdJacobianSO3_4(er, R, 0.3 * delta)));
      if (delta == 1e-3)
        worst_fd3 = std::max(worst_fd3, kt::relErr(pc.J_er_wrt_dR(), kt::fdJacobianSO3(er, R, 1e-6)));
    }
  kt::report("near antipode: s2 vs 2(1 + cos phi) (relative)", worst_s2);
  kt::report("near antipode: e_r vs quaternion vector part (abs)", worst_er);
  kt::report("near antipode: J vs (q_w I + q_v^)/2 (abs)", worst_J);
  kt::report("near antipode (pi - 1e-6), 1 cone: J vs FD (h = 3e-7)", worst_fd);
  kt::report("near antipode (pi - 1e-9): NAIVE J vs closed form (abs)", naive_at_1e9);
  kt::report("near antipode (pi - 1e-3), 1 cone: J vs FD (h = 1e-6)", worst_fd3);
  EXPECT_LE(worst_s2, 1e-6);
  EXPECT_LE(worst_er, 1e-6);
  EXPECT_LE(worst_J, 1e-6);  // the naive J (difference of two ~1/s terms) fails this at pi - 1e-9
  EXPECT_GT(naive_at_1e9, 1e-3);  // ... while the naive form would fail it
  EXPECT_LE(worst_fd, 2e-3);  // limited by rounding of R: e_r is conditioned like 1/delta
  EXPECT_LE(worst_fd3, 1e-6);
}

TEST(PotentialEdge, AtTheConeBoundary) {
  kt::Rng rng = kt::makeRng(109);
  const kt::Example e1 = kt::example1(), e2 = kt::example2();
  int tried = 0;
  for (const ConeSet* cones : {&e1.cones_D, &e2.cones_D})
    for (int i = 0; i < cones->size(); ++i)
      for (int k = 0; k < 20; ++k) {
        const Mat3 R0 = kt::randomAdmissible(rng, *cones, 1e-2, 1e-2);
        // admissible, 1e-13 .. 1e-8 from the boundary
        for (double m : {1e-8, 1e-9, 1e-10, 1e-13}) {
          const Mat3 R = kt::placeAtMargin(R0, *cones, i, m);
          int which = -1;
          const double mm = kt::minMarginOf(*cones, R, &which);
          if (which != i || kt::onePlusTrace(R) < 1e-3) continue;
          // m = cos(theta) - y . R g is a difference of O(1) terms: a few ulp
          // of 1 (2.2e-16) is its floor; clang's -O1 code lands at 5 ulp.
          ASSERT_NEAR(mm, m, 2e-15);
          const PotentialEval p = eval(R, *cones, 20.0);
          ASSERT_EQ(p.status, DomainStatus::Ok) << "m = " << m;
          EXPECT_EQ(p.worst_cone, i);
          EXPECT_TRUE(std::isfinite(p.psi) && p.e_r.allFinite() && p.J_er_wrt_dR().allFinite());
          const PsiParts d = psiByDefinition(R, *cones, 20.0, true);
          EXPECT_NEAR(p.psi_y, d.y, 1e-3 * std::abs(d.y));  // ln(m) with m known to ~2e-16
          ++tried;
        }
        // on or inside the boundary, and closer than tol::kMinMargin: InsideCone
        for (double m : {0.5 * tol::kMinMargin, 0.0, -1e-12, -1e-3, -0.1}) {
          const Mat3 R = kt::placeAtMargin(R0, *cones, i, m);
          if (kt::onePlusTrace(R) < 1e-3) continue;
          const PotentialEval p = eval(R, *cones, 20.0);
          EXPECT_EQ(p.status, DomainStatus::InsideCone) << "m = " << m;
          // the offender is reported (another cone may also be violated)
          ASSERT_GE(p.worst_cone, 0);
          EXPECT_LE(kt::marginOf(*cones, p.worst_cone, R), tol::kMinMargin);
          // without the barrier the same state is fine
          EXPECT_EQ(eval(R, *cones, 20.0, false).status, DomainStatus::Ok);
        }
      }
  EXPECT_GE(tried, 100);
}

TEST(PotentialEdge, ExactAntipodeIsRejected) {
  kt::Rng rng = kt::makeRng(110);
  const ConeSet none;  // sensor 0: body x
  const kt::Example e1 = kt::example1();
  for (int k = 0; k < 200; ++k) {
    const Vec3 u = kt::randomUnit(rng);
    const Mat3 R = 2.0 * u * u.transpose() - Mat3::Identity();  // rotation by pi, exactly symmetric
    EXPECT_EQ(eval(R, none, 20.0).status, DomainStatus::Antipodal);
    EXPECT_EQ(eval(R, e1.cones_D, 20.0, false).status, DomainStatus::Antipodal);
    EXPECT_EQ(eval(kt::nearPi(u, 0.0), none, 20.0).status, DomainStatus::Antipodal);
    // and a distance of 1e-13 rad (s^2 = 1e-26 < kMinS2) is still rejected
    EXPECT_EQ(eval(kt::nearPi(u, 1e-13), none, 20.0).status, DomainStatus::Antipodal);
  }
  // NaN input: not Ok
  Mat3 Rn = Mat3::Identity();
  Rn(0, 1) = NAN;
  EXPECT_NE(eval(Rn, e1.cones_D, 20.0).status, DomainStatus::Ok);
}
