// The baseline laws (kulumani-lee, geometric-pd), the law factory, the
// internal-state integration and the scenario keys of issue 5.
//
// Oracles (none uses the quantity under test):
//  * dPsi/dt = e_W . e_R for kulumani-lee by central differences of Psi along
//    R exp(t d^) (body-frame perturbations, constant R_d), at random
//    admissible states, cones, weights G and alpha;
//  * A = 1/2 tr[G (I - R_e)] from its definition, and its closed form
//    1/2 (1 - cos theta)(tr G - u^T G u) near the identity;
//  * the closed-loop error dynamics J de_W/dt = -k e_R - kv e_W + tau_d (-
//    delta_hat), with de_W/dt from central differences of e_W along the true
//    flow and a moving, accelerating reference (tests the feed-forward);
//  * the augmented RK4 step against the closed-form integral of a body vector
//    along a torque-free principal-axis spin;
//  * an independent continuous-time solution of the authors' scenario
//    (tests/reference/kulumani_lee_scipy.py: scipy DOP853, rtol 1e-11, the
//    equations in numpy, no keepout code), pinned below;
//  * the linearised decay rate of geometric-pd about a principal axis.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "keepout/control/law.hpp"
#include "keepout/control/geometric_error.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

using kt::scenario;

/// A random set of n cones (inertial axes) and a random boresight.
ConeSet randomCones(kt::Rng& rng, int n) {
  ConeSet c = kt::conesOn(kt::randomUnit(rng));
  for (int i = 0; i < n; ++i) kt::add(c, kt::cone(kt::randomUnit(rng), kt::uniform(rng, 0.1, 0.6)));
  return c;
}

/// m_i from the definition (inertial axes): cos theta_i - v_i^T R r.
double minMargin(const ConeSet& c, const Mat3& R) { return kt::minMarginOf(c, R); }

/// Psi = A (1 + sum B_i) from the definitions, written independently.
double psiDefinition(const Mat3& R, const Mat3& R_d, const ConeSet& c, const Vec3& g, double alpha) {
  const Mat3 M = g.asDiagonal() * (Mat3::Identity() - R_d.transpose() * R);
  const double A = 0.5 * M.trace();
  double B = 0.0;
  for (int i = 0; i < c.size(); ++i) {
    const double m = std::cos(c[i].half_angle) - c[i].axis.dot(R * c.boresight());
    B += -std::log(m / (1.0 + std::cos(c[i].half_angle))) / alpha;
  }
  return A * (1.0 + B);
}

}  // namespace

// ---- kulumani-lee: potential and gradient ------------------------------------

TEST(KulumaniLee, GradientMatchesFiniteDifferencesOfPsi) {
  kt::Rng rng = kt::makeRng(501);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const ConeSet cones = randomCones(rng, n % 5);
    const Vec3 g(kt::uniform(rng, 0.5, 1.5), kt::uniform(rng, 0.5, 1.5), kt::uniform(rng, 0.5, 1.5));
    const double alpha = kt::uniform(rng, 1.0, 30.0);
    const Mat3 R_d = kt::randomRotation(rng);
    Mat3 R;
    do R = kt::randomRotation(rng);
    while (cones.size() > 0 && minMargin(cones, R) < 0.02);
    const KulumaniLeeEval ev = evaluateKulumaniLee(R, R_d, cones, g, alpha);
    ASSERT_EQ(ev.status, DomainStatus::Ok) << n;
    EXPECT_NEAR(ev.psi, psiDefinition(R, R_d, cones, g, alpha), 1e-12 * (1.0 + ev.psi)) << n;
    // dPsi/dt along R exp(t e_W^) is e_W . e_R: check every body direction.
    const double h = 1e-5;
    for (int j = 0; j < 3; ++j) {
      const Vec3 d = Vec3::Unit(j);
      const double fd = kt::centralDiff4Scalar(
          [&](double s) { return psiDefinition(R * kt::expq(s * d), R_d, cones, g, alpha); }, h);
      const double err = std::abs(fd - ev.e_R[j]) / (1.0 + ev.e_R.norm());
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-7) << "state " << n << " direction " << j;
    }
    // ... and along a random rate, which is the statement dPsi/dt = e_W . e_R.
    const Vec3 e_W = kt::randomInBall(rng, 1.0);
    const double fd = kt::centralDiff4Scalar(
        [&](double s) { return psiDefinition(R * kt::expq(s * e_W), R_d, cones, g, alpha); }, h);
    ASSERT_NEAR(fd, e_W.dot(ev.e_R), 1e-7 * (1.0 + ev.e_R.norm())) << n;
  }
  kt::report("kulumani-lee: max |dPsi/dt (FD) - e_W.e_R| (relative)", worst);
}

TEST(KulumaniLee, AttractivePartIsAccurateNearTheIdentity) {
  kt::Rng rng = kt::makeRng(502);
  const Vec3 g(0.9, 1.0, 1.1);
  for (double th : {1e-9, 1e-6, 1e-3, 0.5, 2.0, 3.0}) {
    const Vec3 u = kt::randomUnit(rng);
    const Mat3 R_DB = kt::expq(th * u);
    const GeometricError ge = geometricError(R_DB, g);
    // 1 - cos th = 2 sin^2(th/2), no cancellation
    const double exact = std::pow(std::sin(0.5 * th), 2) * (g.sum() - u.dot(g.cwiseProduct(u)));
    EXPECT_NEAR(ge.A, exact, 1e-15 * exact + 1e-300) << th;
    EXPECT_GE(ge.A, 0.0);
  }
}

TEST(KulumaniLee, InsideAConeGivesZeroTorqueAndAStatus) {
  const Scenario sc = scenario("kulumani_lee_multi.toml");
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(sc.controller, sc.cones));
  // Point the boresight down cone 1's axis.
  const Vec3 v = sc.cones[0].axis, r = sc.cones.boresight();
  const Vec3 k = r.cross(v);
  const Mat3 R = kt::expq(std::atan2(k.norm(), r.dot(v)) * k.normalized());
  const ControlOutput out = ctrl->update(AttitudeState{R, Vec3(0.1, 0.2, 0.3)}, sc.referenceAt(0.0), 0.0);
  EXPECT_EQ(out.diag.status, DomainStatus::InsideCone);
  EXPECT_EQ(out.diag.cone, 0);
  EXPECT_TRUE(out.tau_B.isZero(0.0));
  EXPECT_TRUE(ctrl->internalStateRate(AttitudeState{R, Vec3::Zero()}, Vec3::Zero(), sc.referenceAt(0.0), 0.0)
                  .isZero(0.0));
  const ControlOutput nan = ctrl->update(AttitudeState{R * NAN, Vec3::Zero()}, sc.referenceAt(0.0), 0.0);
  EXPECT_EQ(nan.diag.status, DomainStatus::NonFinite);
  EXPECT_TRUE(nan.tau_B.isZero(0.0));
}

TEST(KulumaniLee, DiagnosticsFollowTheDocumentedConvention) {
  const Scenario sc = scenario("kulumani_lee_multi_adaptive.toml");
  const std::unique_ptr<AttitudeController> ctrl = kt::ok(makeController(sc.controller, sc.cones));
  ctrl->setInternalState(Vec3(0.1, -0.2, 0.3));
  const AttitudeState x{sc.initial.R_NB, Vec3(0.01, -0.02, 0.03)};
  const ControlOutput out = ctrl->update(x, sc.referenceAt(0.0), 0.0);
  ASSERT_EQ(out.diag.status, DomainStatus::Ok);
  EXPECT_NEAR(out.diag.psi, out.diag.psi_x * (1.0 - out.diag.psi_y), 1e-15);
  EXPECT_GT(out.diag.psi, out.diag.psi_x) << "the barrier raises Psi";
  const KulumaniLeeConfig& k = sc.controller.kulumani_lee;
  EXPECT_TRUE(out.diag.S.isApprox(out.diag.e_w + k.c * out.diag.e_r));
  EXPECT_TRUE(ctrl->internalStateRate(x, Vec3::Zero(), sc.referenceAt(0.0), 0.0).isApprox(k.kd * out.diag.S));
  // With adaptive = false the estimate is not fed back.
  const Scenario plain = scenario("kulumani_lee_multi.toml");
  const std::unique_ptr<AttitudeController> c2 = kt::ok(makeController(plain.controller, plain.cones));
  c2->setInternalState(Vec3(0.1, -0.2, 0.3));
  const ControlOutput o2 = c2->update(x, plain.referenceAt(0.0), 0.0);
  EXPECT_TRUE((out.tau_B - o2.tau_B).isApprox(-Vec3(0.1, -0.2, 0.3), 1e-12));
}

// ---- closed loops: the tracking feed-forward ---------------------------------

namespace {

/// J de_W/dt along the true closed-loop flow, by central differences, for a
/// reference with R_d(t0 + s) = R_d exp((s wd + s^2/2 ad)^) (desired frame),
/// omega_d = wd + s ad: R(s) = R exp((s w + s^2/2 wdot)^), omega = w + s wdot.
/// The O(s^2) terms are symmetric, so the central difference is O(h^2).
Vec3 inertiaTimesEwDot(AttitudeController& ctrl, const Mat3& J, const Mat3& R, const Vec3& w, const Mat3& R_d,
                       const Vec3& wd, const Vec3& ad, const Vec3& tau_d) {
  AttitudeReference ref{R_d, wd, ad};
  const Vec3 tau = ctrl.update(AttitudeState{R, w}, ref, 0.0).tau_B;
  const Vec3 wdot = J.inverse() * (tau + tau_d - w.cross(J * w));
  const auto e_W = [&](double s) {
    const Mat3 Rs = R * kt::expq(s * w + 0.5 * s * s * wdot);
    const Mat3 Rds = R_d * kt::expq(s * wd + 0.5 * s * s * ad);
    return Vec3(w + s * wdot - (Rds.transpose() * Rs).transpose() * (wd + s * ad));
  };
  return J * kt::centralDiff4([&](double s) { return e_W(s); }, 1e-4);
}

}  // namespace

TEST(GeometricPd, ClosedLoopErrorDynamicsWithAMovingReference) {
  kt::Rng rng = kt::makeRng(503);
  const Mat3 J = (Mat3() << 250, 3, -2, 3, 400, 5, -2, 5, 300).finished();
  GeometricPdConfig c;
  c.inertia_B = J;
  c.kR = 4.0;
  c.kW = 80.0;
  GeometricPdController ctrl(c);
  for (int n = 0; n < 50; ++n) {
    const Mat3 R = kt::randomAdmissible(rng, ConeSet(), 0.0, 1e-2);
    const Vec3 w = kt::randomInBall(rng, 0.2), wd = kt::randomInBall(rng, 0.2), ad = kt::randomInBall(rng, 0.05);
    const Vec3 tau_d = kt::randomInBall(rng, 1.0);
    const Mat3 R_d = kt::randomRotation(rng);
    const ControlOutput u = ctrl.update(AttitudeState{R, w}, AttitudeReference{R_d, wd, ad}, 0.0);
    const Vec3 lhs = inertiaTimesEwDot(ctrl, J, R, w, R_d, wd, ad, tau_d);
    const Vec3 rhs = -c.kR * u.diag.e_r - c.kW * u.diag.e_w + tau_d;
    ASSERT_LT((lhs - rhs).norm(), 1e-7 * (1.0 + rhs.norm())) << n;
  }
}

TEST(KulumaniLee, ClosedLoopErrorDynamicsWithAMovingReference) {
  kt::Rng rng = kt::makeRng(504);
  KulumaniLeeConfig c;  // the authors' gains
  c.inertia_B = (Mat3() << 5.5e-3, 6e-5, -2.5e-5, 6e-5, 5.6e-3, 1e-5, -2.5e-5, 1e-5, 1.05e-2).finished();
  for (int n = 0; n < 50; ++n) {
    const ConeSet cones = randomCones(rng, 3);
    KulumaniLeeController ctrl(c, cones);
    const Vec3 dhat = kt::randomInBall(rng, 0.3);
    ctrl.setInternalState(dhat);
    Mat3 R;
    do R = kt::randomRotation(rng);
    while (minMargin(cones, R) < 0.05);
    const Vec3 w = kt::randomInBall(rng, 1.0), wd = kt::randomInBall(rng, 1.0), ad = kt::randomInBall(rng, 0.5);
    const Vec3 tau_d = kt::randomInBall(rng, 0.3);
    const Mat3 R_d = kt::randomRotation(rng);
    const ControlOutput u = ctrl.update(AttitudeState{R, w}, AttitudeReference{R_d, wd, ad}, 0.0);
    const Vec3 lhs = inertiaTimesEwDot(ctrl, c.inertia_B, R, w, R_d, wd, ad, tau_d);
    const Vec3 rhs = -c.kp * u.diag.e_r - c.kv * u.diag.e_w + tau_d - dhat;
    ASSERT_LT((lhs - rhs).norm(), 1e-7 * (1.0 + rhs.norm())) << n;
  }
}

// ---- the augmented RK4 step ---------------------------------------------------

TEST(Rk4Augmented, SharesTheRigidStepAndIntegratesTheInternalState) {
  // Torque-free spin about the principal axis z: R(t) = R0 exp(t w e_z^).
  // dz/dt = R(t) e_x integrates to R0 [sin(w t), 1 - cos(w t), 0] / w.
  const RigidBody body = RigidBody::fromInertia(Vec3(2.0, 3.0, 4.0).asDiagonal());
  const double w = 0.7;
  const Mat3 R0 = kt::expq(Vec3(0.3, -0.2, 0.5));
  RigidState x{R0, Vec3(0.0, 0.0, w)};
  Vec3 z = Vec3::Zero();
  const auto rate = [](const Mat3& R, const Vec3&, const Vec3&, double) { return Vec3(R.col(0)); };
  const double h = 0.05;
  for (int k = 0; k < 200; ++k) {
    const RigidState plain = rk4Step(body, x, Vec3::Zero(), Disturbance::none(), k * h, h);
    x = rk4StepAugmented(body, x, Vec3::Zero(), Disturbance::none(), k * h, h, z, rate);
    ASSERT_TRUE(x.R_NB == plain.R_NB && x.omega_BN_B == plain.omega_BN_B) << "bit-identical rigid part";
  }
  const double T = 200 * h;
  const Vec3 exact = R0 * Vec3(std::sin(w * T), 1.0 - std::cos(w * T), 0.0) / w;
  kt::report("augmented RK4: |z - exact| after 10 s at h = 0.05", (z - exact).norm());
  EXPECT_LT((z - exact).norm(), 1e-8);
  // A rate that depends on z and t (dz/dt = -z + cos t): classical RK4 order 4.
  const auto err = [&](double hh) {
    Vec3 zz = Vec3::Ones();
    RigidState xx{Mat3::Identity(), Vec3::Zero()};
    const auto f = [](const Mat3&, const Vec3&, const Vec3& q, double t) { return Vec3(-q + Vec3::Constant(std::cos(t))); };
    const int n = static_cast<int>(std::lround(2.0 / hh));
    for (int k = 0; k < n; ++k) xx = rk4StepAugmented(body, xx, Vec3::Zero(), Disturbance::none(), k * hh, hh, zz, f);
    // z(t) = (cos t + sin t)/2 + e^-t/2
    return std::abs(zz.x() - (0.5 * (std::cos(2.0) + std::sin(2.0)) + 0.5 * std::exp(-2.0)));
  };
  const double order = std::log2(err(0.1) / err(0.05));
  kt::report("augmented RK4: observed order on dz/dt = -z + cos t", order);
  EXPECT_NEAR(order, 4.0, 0.2);
}

// ---- the authors' scenario -----------------------------------------------------

// An independent continuous-time solution at t = 1, 2, 5, 10 s:
// tests/reference/kulumani_lee_scipy.py (scipy DOP853, rtol 1e-11, atol 1e-13,
// continuous control, the equations written in numpy).
struct AuthorsPoint {
  double t, psi;
  Vec3 delta_hat;
};

TEST(KulumaniLeeScenario, AdaptiveRunReproducesTheAuthorsResult) {
  const SimulationResult r = simulate(scenario("kulumani_lee_multi_adaptive.toml"));
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.status, DomainStatus::Ok);
  EXPECT_EQ(s.law, LawKind::KulumaniLee);
  EXPECT_FALSE(s.violated);
  for (const TrajectorySample& row : r.samples)
    for (int i = 0; i < 4; ++i) ASSERT_GT(row.margin_deg[static_cast<std::size_t>(i)], 0.0) << row.t;
  // Psi(10 s) near zero, delta_hat near the true 0.2 N m per axis.
  EXPECT_LT(s.final_psi, 1e-5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.final_delta_hat[k], 0.2, 1e-3) << k;
  EXPECT_TRUE(s.final_delta_hat == r.samples.back().delta_hat);
  const std::vector<AuthorsPoint> ref = {
      {1.0, 2.034626539773461, Vec3(0.1561498997345202, 0.1382931622308119, 0.1529321267282996)},
      {2.0, 1.7405369252015035, Vec3(0.1969875737687299, 0.14949642690238799, 0.20839183286664928)},
      {5.0, 0.009270539966203155, Vec3(0.20963592012533555, 0.21110149945144144, 0.22612962744400422)},
      {10.0, 3.3116298265511726e-06, Vec3(0.20015231925284657, 0.2001956492460687, 0.2005161783138166)}};
  for (const AuthorsPoint& p : ref) {
    const auto it = std::find_if(r.samples.begin(), r.samples.end(),
                                 [&](const TrajectorySample& q) { return std::abs(q.t - p.t) < 1e-9; });
    ASSERT_NE(it, r.samples.end());
    EXPECT_NEAR(it->psi, p.psi, 1e-3 * p.psi) << p.t;
    EXPECT_LT((it->delta_hat - p.delta_hat).norm(), 1e-4) << p.t;
  }
}

TEST(KulumaniLeeScenario, WithoutAdaptationASteadyOffsetRemains) {
  const SimulationResult r = simulate(scenario("kulumani_lee_multi.toml"));
  const RunSummary& s = r.summary;
  ASSERT_EQ(s.status, DomainStatus::Ok);
  EXPECT_FALSE(s.violated);
  EXPECT_GT(*s.min_margin_deg, 2.5);
  // The reference solution: Psi(10 s) = 0.34768 (no adaptation).
  EXPECT_NEAR(s.final_psi, 0.3476785851550687, 1e-3 * 0.3476785851550687);
  EXPECT_GT(s.final_err_angle_deg, 10.0);
  EXPECT_FALSE(s.settle_time_s.has_value());
  // Steady: Psi and the error angle barely move over the last 2 s, e_W -> 0.
  const TrajectorySample& a = r.samples[r.samples.size() * 8 / 10];
  const TrajectorySample& b = r.samples.back();
  EXPECT_NEAR(a.psi, b.psi, 1e-2 * b.psi);
  EXPECT_LT(b.e_w.norm(), 1e-3);
  // The update law still runs (as in the authors' code) but is not fed back.
  EXPECT_NEAR(s.final_delta_hat.x(), 2.715316459486324, 1e-3);
}

// ---- geometric-pd ----------------------------------------------------------------

TEST(GeometricPd, CrossesExample1sCone) {
  const SimulationResult r = simulate(scenario("example1.toml", {{"controller.law", "geometric-pd"}}));
  EXPECT_EQ(r.summary.status, DomainStatus::Ok);
  EXPECT_TRUE(r.summary.violated);
  EXPECT_LT(*r.summary.min_margin_deg, -5.0);
  EXPECT_FALSE(r.summary.reach_time_s.has_value()) << "no sliding variable";
  for (const TrajectorySample& s : r.samples) ASSERT_EQ(s.psi, s.psi_x);
}

// Unconstrained rest-to-rest slew about the principal axis x of Example 1's
// inertia. With R_d = I, R = exp(theta e_x^): e_R = sin(theta) e_x, e_W = omega,
// Omega x J Omega = 0, so the closed loop is exactly J1 theta'' + kW theta' +
// kR sin(theta) = 0. Linearised, the roots are
// lambda = (kW -+ sqrt(kW^2 - 4 kR J1)) / (2 J1) (overdamped here), and
// Psi = 1 - cos(theta) ~ theta^2/2 decays as exp(-2 lambda_slow t) once the
// fast root (e^-0.258 t) has died out.
TEST(GeometricPd, UnconstrainedSlewConvergesAtTheLinearisedRate) {
  const std::string toml = R"(
    [spacecraft]
    inertia = [[250.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]
    boresight = [1.0, 0.0, 0.0]
    [initial]
    attitude = { rotvec = [1.0471975511965976, 0.0, 0.0] }
    [controller]
    law = "geometric-pd"
    [simulation]
    duration = 150.0
    control_period = 0.01
    output_every = 100
  )";
  const Scenario sc = parseScenario(toml, "slew.toml");
  const double J1 = 250.0, kR = sc.controller.geometric_pd.kR, kW = sc.controller.geometric_pd.kW;
  EXPECT_DOUBLE_EQ(kR, 4.0) << "default: lambda_max(J) wn^2";
  EXPECT_DOUBLE_EQ(kW, 80.0) << "default: 2 zeta wn lambda_max(J)";
  const double lambda_slow = (kW - std::sqrt(kW * kW - 4.0 * kR * J1)) / (2.0 * J1);
  const SimulationResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, DomainStatus::Ok);
  const auto psiAt = [&](double t) -> double {
    for (const TrajectorySample& s : r.samples)
      if (std::abs(s.t - t) < 1e-9) return s.psi;
    return NAN;
  };
  const double slope = (std::log(psiAt(120.0)) - std::log(psiAt(60.0))) / 60.0;
  kt::report("geometric-pd: d log Psi/dt / (-2 lambda_slow) - 1", slope / (-2.0 * lambda_slow) - 1.0);
  EXPECT_NEAR(slope, -2.0 * lambda_slow, 0.005 * 2.0 * lambda_slow);
  // The motion stays about e_x (no coupling).
  EXPECT_LT(std::abs(r.samples.back().omega_B.y()) + std::abs(r.samples.back().omega_B.z()), 1e-12);
}

// ---- scenario keys, factory, outputs ---------------------------------------------

TEST(BaselineScenario, DefaultsScaleWithTheInertia) {
  const Scenario e1 = scenario("example1.toml");  // lambda_max(I) = 400
  EXPECT_DOUBLE_EQ(e1.controller.kulumani_lee.kp, 400.0 * kBaselineOmegaN * kBaselineOmegaN);
  EXPECT_DOUBLE_EQ(e1.controller.kulumani_lee.kv, 2.0 * kBaselineZeta * kBaselineOmegaN * 400.0);
  EXPECT_DOUBLE_EQ(e1.controller.kulumani_lee.c, 0.5 * kBaselineOmegaN);
  EXPECT_DOUBLE_EQ(e1.controller.kulumani_lee.kd, 0.4 * e1.controller.kulumani_lee.kp);
  EXPECT_DOUBLE_EQ(e1.controller.kulumani_lee.alpha, 5.0);
  EXPECT_TRUE(e1.controller.kulumani_lee.adaptive);
  EXPECT_TRUE(e1.controller.kulumani_lee.G.isApprox(Vec3(0.9, 1.0, 1.1)));
  EXPECT_TRUE(e1.controller.kulumani_lee.inertia_B == e1.inertia_B);
  EXPECT_DOUBLE_EQ(e1.controller.geometric_pd.kR, 4.0);
  EXPECT_DOUBLE_EQ(e1.controller.geometric_pd.kW, 80.0);
  const Scenario kl = scenario("kulumani_lee_multi.toml");
  EXPECT_EQ(kl.controller.law, LawKind::KulumaniLee);
  EXPECT_DOUBLE_EQ(kl.controller.kulumani_lee.kp, 0.4);
  EXPECT_DOUBLE_EQ(kl.controller.kulumani_lee.kv, 0.296);
  EXPECT_DOUBLE_EQ(kl.controller.kulumani_lee.alpha, 15.0);
  EXPECT_FALSE(kl.controller.kulumani_lee.adaptive);
  EXPECT_TRUE(scenario("kulumani_lee_multi_adaptive.toml").controller.kulumani_lee.adaptive);
}

TEST(BaselineScenario, KeysAreValidatedWithOneLineErrors) {
  const std::string base = R"(
    [spacecraft]
    inertia = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]
    boresight = [1.0, 0.0, 0.0]
    [initial]
    attitude = { rotvec = [0.1, 0.0, 0.0] }
  )";
  const auto error = [&](const std::string& extra, const std::vector<Override>& o = {}) -> std::string {
    try {
      parseScenario(base + extra, "f.toml", o);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error("[controller]\nlaw = \"kulumani\"\n"),
            "f.toml: controller.law = \"kulumani\": must be one of: ftsmc, ftsmc-unconstrained, ftsmc-tracking, kulumani-lee, "
            "geometric-pd");
  EXPECT_EQ(error("", {{"controller.kulumani-lee.kp", "-1"}}), "f.toml: controller.kulumani-lee.kp = -1: must be > 0 [N m]");
  EXPECT_EQ(error("[controller.kulumani-lee]\nG = [1, 0, 1]\n"),
            "f.toml: controller.kulumani-lee.G = [1, 0, 1]: each component must be > 0");
  EXPECT_EQ(error("[controller.kulumani-lee]\nadaptive = 1\n"),
            "f.toml: controller.kulumani-lee.adaptive = 1: must be true or false");
  EXPECT_EQ(error("[controller.geometric-pd]\nkW = 0\n"), "f.toml: controller.geometric-pd.kW = 0: must be > 0 [N m s/rad]");
  EXPECT_EQ(error("[controller.kulumani-lee]\nkpp = 1\n"),
            "f.toml: unknown key 'controller.kulumani-lee.kpp'; did you mean 'controller.kulumani-lee.kp'?");
  EXPECT_EQ(error("[controller]\nkR = 1\n"), "f.toml: unknown key 'controller.kR'; did you mean 'controller.geometric-pd.kR'?");
  EXPECT_EQ(error("", {{"controller.geometric-pd.kr", "1"}}),
            "--set controller.geometric-pd.kr=1: unknown key 'controller.geometric-pd.kr'; did you mean "
            "'controller.geometric-pd.kR'?");
  // Quoted and bare TOML keys, and --set, reach the same table.
  const Scenario q = parseScenario(base + "[controller.\"kulumani-lee\"]\nkp = 0.7\n", "f.toml");
  EXPECT_DOUBLE_EQ(q.controller.kulumani_lee.kp, 0.7);
  const Scenario s = parseScenario(base, "f.toml", {{"controller.kulumani-lee.kp", "0.5"}, {"controller.law", "kulumani-lee"}});
  EXPECT_DOUBLE_EQ(s.controller.kulumani_lee.kp, 0.5);
  EXPECT_EQ(s.controller.law, LawKind::KulumaniLee);
}

TEST(BaselineScenario, FactoryBuildsEveryLaw) {
  for (const char* law : {"ftsmc", "ftsmc-unconstrained", "kulumani-lee", "geometric-pd"}) {
    const Scenario sc = scenario("example1.toml", {{"controller.law", law}});
    const std::unique_ptr<AttitudeController> c = kt::ok(makeController(sc.controller, sc.cones));
    EXPECT_STREQ(c->name(), law);
    EXPECT_STREQ(toString(sc.controller.law), law);
    EXPECT_EQ(c->hasInternalState(), std::string(law) == "kulumani-lee");
  }
}

TEST(BaselineScenario, OutputsCarryTheEstimateAndTheChatteringIndex) {
  const Scenario sc = scenario("kulumani_lee_multi_adaptive.toml",
                               {{"simulation.duration", "0.5"}, {"simulation.output_every", "1"}});
  const SimulationResult r = simulate(sc);
  // chattering = sum ||tau_k - tau_(k-1)|| / (N T) over the applied torques.
  double tv = 0.0;
  for (std::size_t k = 1; k + 1 < r.samples.size(); ++k) tv += (r.samples[k].tau - r.samples[k - 1].tau).norm();
  EXPECT_NEAR(r.summary.chattering_Nm_per_s, tv / 0.5, 1e-12 * tv);
  const std::string csv = trajectoryCsv(r, sc);
  EXPECT_NE(csv.find(",S_z,dhat_x,dhat_y,dhat_z,b_x,"), std::string::npos);
  const nlohmann::ordered_json j = summaryJson(sc, r.summary);
  EXPECT_EQ(j["final_delta_hat"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["final_delta_hat"][0].get<double>(), r.samples.back().delta_hat.x());
  EXPECT_GT(r.samples.back().delta_hat.norm(), 0.0);
  // ftsmc: no internal state, zero estimate.
  const SimulationResult f = simulate(scenario("example1.toml", {{"simulation.duration", "1"}}));
  EXPECT_TRUE(f.summary.final_delta_hat.isZero(0.0));
  for (const TrajectorySample& s : f.samples) ASSERT_TRUE(s.delta_hat.isZero(0.0));
}
