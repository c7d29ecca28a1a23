// Tracking a moving reference: the reference trajectories are analytic and
// consistent (rates = derivatives of the attitude), a reference that enters a
// cone is rejected with the time and the cone, and the dPsi/dt term that the
// paper drops (ERRATA E7) is pinned by central differences.

#include <numbers>
#include "keepout/potential/potential.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/reference.hpp"
#include "keepout/tolerances.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

// omega_d = (R_d^T dR_d/dt)^vee and its derivative by central differences of
// the attitude (5-point), independent of the trajectory's own rates.
Vec3 fdRate(const ReferenceTrajectory& r, double t, double h) {
  const auto rot = [&](double dt) { return so3::log(r.at(t).R_ND.transpose() * r.at(t + dt).R_ND); };
  return kt::centralDiff4(rot, h);
}

void expectConsistent(const ReferenceTrajectory& r, double t_end) {
  for (double t = 0.013; t < t_end; t += t_end / 37.0) {
    const AttitudeReference a = r.at(t);
    EXPECT_LT((fdRate(r, t, 1e-3) - a.omega_DN_D).norm(), 1e-9) << "t = " << t;
    const auto w = [&](double dt) { return r.at(t + dt).omega_DN_D; };
    EXPECT_LT((kt::centralDiff4(w, 1e-3) - a.omega_dot_DN_D).norm(), 1e-8) << "t = " << t;
    EXPECT_LT(so3::orthogonalityError(a.R_ND), 1e-13);
  }
}

const Mat3 kR0 = kt::expq(Vec3(0.1, -0.2, 0.3));
const Mat3 kR1 = kt::expq(Vec3(-0.4, 0.5, 0.9));

}  // namespace

// The model is an enum the loader's checks branch on; its spellings are the
// scenario's (test_schema.cpp checks them against desired.model's choices).
TEST(Tracking, EachReferenceKnowsItsModel) {
  const Mat3 R1 = so3::exp(Vec3(0.0, 0.0, 1.0));
  EXPECT_EQ(ReferenceTrajectory::constant(Mat3::Identity(), Vec3::Zero()).model, ReferenceModel::Constant);
  EXPECT_EQ(ReferenceTrajectory::constant(Mat3::Identity(), Vec3(0.0, 0.01, 0.0)).model, ReferenceModel::Spin);
  EXPECT_EQ(ReferenceTrajectory::slew(Mat3::Identity(), R1, 0.0, 10.0).model, ReferenceModel::Slew);
  EXPECT_EQ(ReferenceTrajectory::table({0.0, 1.0}, {Mat3::Identity(), R1}, {}).model, ReferenceModel::Table);
  EXPECT_EQ(ReferenceTrajectory(Mat3::Identity()).model, ReferenceModel::Sequence);
  for (ReferenceModel m : {ReferenceModel::Constant, ReferenceModel::Spin, ReferenceModel::Slew,
                           ReferenceModel::Sequence, ReferenceModel::Table}) {
    ReferenceModel back = ReferenceModel::Constant;
    EXPECT_TRUE(referenceModelFromString(toString(m), back));
    EXPECT_EQ(back, m);
  }
  ReferenceModel untouched = ReferenceModel::Slew;
  EXPECT_FALSE(referenceModelFromString("Spin", untouched));
  EXPECT_EQ(untouched, ReferenceModel::Slew);
  // The loader sets the file's model, also where the factory would name another: a spin of zero rate.
  const std::string dir = std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/";
  EXPECT_EQ(loadScenario(dir + "tracking_spin.toml").reference.model, ReferenceModel::Spin);
  EXPECT_EQ(loadScenario(dir + "tracking_slew.toml").reference.model, ReferenceModel::Slew);
  EXPECT_EQ(loadScenario(dir + "example1.toml").reference.model, ReferenceModel::Constant);
  EXPECT_EQ(loadScenario(dir + "tracking_spin.toml", {{"desired.omega", "[0, 0, 0]"}}).reference.model,
            ReferenceModel::Spin);
}

TEST(Tracking, SpinIsAConstantRateRotation) {
  const Vec3 w(0.01, -0.02, 0.03);
  const ReferenceTrajectory r = ReferenceTrajectory::constant(kR0, w);
  expectConsistent(r, 50.0);
  EXPECT_LT((r.at(7.0).R_ND - kR0 * kt::expq(7.0 * w)).norm(), 1e-14);
  EXPECT_DOUBLE_EQ(r.maxRate(), w.norm());
}

TEST(Tracking, SlewIsRestToRestAndReachesTheTarget) {
  const ReferenceTrajectory r = ReferenceTrajectory::slew(kR0, kR1, 5.0, 30.0);
  expectConsistent(r, 45.0);
  EXPECT_LT((r.at(0.0).R_ND - kR0).norm(), 1e-15);
  EXPECT_LT((r.at(4.9).R_ND - kR0).norm(), 1e-15);
  EXPECT_LT((r.at(35.0).R_ND - kR1).norm(), 1e-12);
  EXPECT_LT((r.at(100.0).R_ND - kR1).norm(), 1e-12);
  for (const double t : {5.0, 35.0, 100.0}) {
    EXPECT_LT(r.at(t).omega_DN_D.norm(), 1e-15) << "zero rate at rest, t = " << t;
    EXPECT_LT(r.at(t).omega_dot_DN_D.norm(), 1e-15) << "zero acceleration at rest, t = " << t;
  }
  // peak rate of the quintic: 15/8 Theta / T, at mid-slew
  const double theta = so3::angle(kR0.transpose() * kR1);
  EXPECT_NEAR(r.at(20.0).omega_DN_D.norm(), 1.875 * theta / 30.0, 1e-12);
}

TEST(Tracking, SequenceStartsEachSegmentWhereThePreviousEnded) {
  ReferenceTrajectory r(kR0);
  r.appendHold(3.0);
  r.appendSlew(kR1, 20.0);
  r.appendSpin(Vec3::Zero(), 5.0);
  r.appendSlew(kR0, 10.0);
  expectConsistent(r, 40.0);
  EXPECT_LT((r.at(23.0).R_ND - kR1).norm(), 1e-12);
  EXPECT_LT((r.at(38.0).R_ND - kR0).norm(), 1e-12);
  const ReferenceTrajectory moved = r.startingAt(kR1);
  const Mat3 Q = kR1 * kR0.transpose();
  EXPECT_LT((moved.at(12.3).R_ND - Q * r.at(12.3).R_ND).norm(), 1e-13);
  EXPECT_EQ(moved.at(12.3).omega_DN_D, r.at(12.3).omega_DN_D);
}

// The simulator evaluates a static reference once (src/sim/reference_source.hpp): that is
// exact only if every static form (a fixed attitude, holds, a zero spin, a
// slew back to where it is) gives R_d(0) and zero rates at every instant,
// bit for bit, and a moving one is not static.
TEST(Tracking, AStaticReferenceIsTheSameAtEveryInstantBitForBit) {
  ReferenceTrajectory seq(kR0);
  seq.appendHold(3.0);
  seq.appendSpin(Vec3::Zero(), 5.0);
  seq.appendSlew(kR0, 10.0);
  seq.appendHold(2.0);
  for (const ReferenceTrajectory& r : {ReferenceTrajectory::constant(kR0, Vec3::Zero()), seq}) {
    ASSERT_TRUE(r.isStatic());
    const AttitudeReference a0 = r.at(0.0);
    EXPECT_EQ(a0.R_ND, kR0);
    for (double t = 0.0; t < 40.0; t += 0.0137) {
      const AttitudeReference a = r.at(t);
      ASSERT_EQ(a.R_ND, a0.R_ND) << "t = " << t;
      ASSERT_EQ(a.omega_DN_D, Vec3::Zero()) << "t = " << t;
      ASSERT_EQ(a.omega_dot_DN_D, Vec3::Zero()) << "t = " << t;
    }
  }
  EXPECT_FALSE(ReferenceTrajectory::constant(kR0, Vec3(0.0, 0.0, 1e-9)).isStatic());
  EXPECT_FALSE(ReferenceTrajectory::slew(kR0, kR1, 5.0, 30.0).isStatic());
}

namespace {

const char* kSpinThroughCone = R"(
[spacecraft]
inertia = [[250.0,0,0],[0,400.0,0],[0,0,300.0]]
boresight = [1.0, 0.0, 0.0]
[[keep_out]]
axis = [0.0, 1.0, 0.0]
half_angle_deg = 20.0
[initial]
attitude = { rotvec = [0.0, 0.0, -0.5] }
[desired]
model = "spin"
omega = [0.0, 0.0, 0.02]
)";

}  // namespace

// The boresight x turns about z at 0.02 rad/s and meets the 20 deg cone
// around y when it is 70 deg from x: t = (70 pi/180)/0.02 = 61.09 s.
TEST(Tracking, ASpinThroughAConeIsRejectedWithTimeAndCone) {
  try {
    parseScenario(kSpinThroughCone, "spin.toml");
    FAIL() << "accepted a reference that enters a cone";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("spin.toml: desired.model"), std::string::npos) << m;
    EXPECT_NE(m.find("keep_out 1"), std::string::npos) << m;
    EXPECT_NE(m.find("t = 61.08"), std::string::npos) << m;
  }
  // 60 s is short enough: the reference stays 0.06 deg clear.
  EXPECT_NO_THROW(parseScenario(kSpinThroughCone, "spin.toml", {{"simulation.duration", "60"}}));
}

namespace {

// The oracle: the constraint itself on a dense grid, 1e-4 rad of turn per
// sample. Returns the smallest angular margin over [0, t_end] and the first
// time it is <= 0 (or -1).
std::pair<double, double> denseMinMargin(const ReferenceTrajectory& r, const ConeSet& cones, double t_end) {
  const double dt = 1e-4 / std::max(r.maxRate(), 1e-12);
  double lo = INFINITY, first = -1.0;
  for (double t = 0.0; t <= t_end; t += dt) {
    const double m = cones.minAngularMargin(r.at(t).R_ND);
    lo = std::min(lo, m);
    if (m <= 0.0 && first < 0.0) first = t;
  }
  return {lo, first};
}

}  // namespace

// The march (segment by segment, in local time) finds every contact the
// dense sweep finds, no later than it, and none where the sweep keeps
// clear of the cones by more than its own resolution and the march's tol.
TEST(Tracking, ConeContactMarchAgreesWithADenseSweep) {
  const kt::Example ex = kt::example2();
  kt::Rng rng = kt::makeRng(77);
  int hits = 0, clear = 0;
  for (int k = 0; k < 60; ++k) {
    const Mat3 R0 = kt::randomRotation(rng);
    ReferenceTrajectory r(R0);
    if (k % 3 == 0) r = ReferenceTrajectory::constant(R0, kt::randomInBall(rng, 0.08));
    if (k % 3 == 1) r = ReferenceTrajectory::slew(R0, kt::randomRotation(rng), 3.0, 25.0);
    if (k % 3 == 2) {
      r.appendHold(4.0);
      r.appendSlew(kt::randomRotation(rng), 20.0);
      r.appendHold(5.0);
    }
    if (ex.cones_N.minAngularMargin(R0) <= 0.0) continue;
    const double t_end = 40.0;
    const auto hit = firstConeContact(r, ex.cones_N, t_end);
    const auto [lo, first] = denseMinMargin(r, ex.cones_N, t_end);
    if (first >= 0.0) {
      ASSERT_TRUE(hit) << "k = " << k << ": the sweep enters a cone at t = " << first;
      EXPECT_LE(hit->t, first + 1e-9) << "k = " << k;
      EXPECT_LE(hit->margin_deg, tol::kReferenceStepAngle * 180.0 / std::numbers::pi);
      ++hits;
    } else if (lo > 2e-4 + tol::kReferenceStepAngle) {
      EXPECT_FALSE(hit) << "k = " << k << ": no contact within " << lo << " rad";
      ++clear;
    }
  }
  EXPECT_GT(hits, 5);
  EXPECT_GT(clear, 5);
}

// The march's work is bounded by the angle the reference turns: a spin at
// 1e20 rad/s is one turn (the same circle as at 1 rad/s), and a slew of
// 1e-300 s late in the run is resolved in its local time.
TEST(Tracking, ConeContactMarchIsBoundedByTheTurnNotTheRate) {
  const kt::Example ex = kt::example2();
  kt::Rng rng = kt::makeRng(78);
  int compared = 0;
  for (int k = 0; k < 20; ++k) {
    const Mat3 R0 = kt::randomRotation(rng);
    if (ex.cones_N.minAngularMargin(R0) <= 1e-3) continue;
    const Vec3 u = kt::randomUnit(rng);
    const auto fast = firstConeContact(ReferenceTrajectory::constant(R0, 1e20 * u), ex.cones_N, 1e9);
    const auto slow = firstConeContact(ReferenceTrajectory::constant(R0, u), ex.cones_N, 2.0 * std::numbers::pi);
    EXPECT_EQ(fast.has_value(), slow.has_value()) << "k = " << k;
    if (fast && slow) {
      EXPECT_NEAR(fast->t * 1e20, slow->t, 1e-3) << "the same point of the circle";
    }
    const Mat3 R1 = kt::randomRotation(rng);
    ReferenceTrajectory late(R0), paced(R0);
    late.appendHold(100.0);
    late.appendSlew(R1, 1e-300);
    paced.appendSlew(R1, 1.0);
    const auto a = firstConeContact(late, ex.cones_N, 200.0), b = firstConeContact(paced, ex.cones_N, 200.0);
    EXPECT_EQ(a.has_value(), b.has_value()) << "k = " << k;
    if (a) {
      EXPECT_EQ(a->t, 100.0);  // 100 + (a fraction of 1e-300 s)
    }
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

TEST(Tracking, ARateJumpBetweenSegmentsIsRejected) {
  const std::string seq = std::string(R"(
[spacecraft]
inertia = [[250.0,0,0],[0,400.0,0],[0,0,300.0]]
boresight = [1.0, 0.0, 0.0]
[initial]
attitude = { rotvec = [0.0, 0.0, 0.3] }
[desired]
model = "sequence"
[[desired.segment]]
model = "spin"
omega = [0.0, 0.0, 0.01]
duration_s = 10.0
[[desired.segment]]
model = "slew"
final_attitude = { rotvec = [0.0, 0.5, 0.0] }
duration_s = 20.0
)");
  try {
    parseScenario(seq, "seq.toml");
    FAIL() << "accepted a rate jump";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("desired.segment.1.model"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t = 10 s"), std::string::npos) << e.what();
  }
}

// ERRATA E7: with a moving reference, dPsi/dt = e_w . e_r + (R_e^T omega_d) . e_b.
// Oracle: Psi along R(t) = R exp(t w^) and R_d(t) = R_d exp(t w_d^), with the
// axes y_i(t) = R_d(t)^T y'_i recomputed at each t, by central differences.
TEST(Tracking, E7_PotentialRateWithAMovingReference) {
  const kt::Example ex = kt::example2();
  kt::Rng rng = kt::makeRng(7);
  double worst = 0.0, worst_dropped = 0.0;
  for (int k = 0; k < 300; ++k) {
    const Mat3 R_d = kt::randomRotation(rng);
    const ConeSet cones_D = ex.cones_N.inFrame(R_d);
    const Mat3 R_DB = kt::randomAdmissible(rng, cones_D, 1e-2, 1e-2);
    const Mat3 R = R_d * R_DB;
    const Vec3 w = kt::randomInBall(rng, 0.1), w_d = kt::randomInBall(rng, 0.1);
    const auto at = [&](double t) {
      const Mat3 Rd_t = R_d * kt::expq(t * w_d);
      return evaluatePotential(Rd_t.transpose() * (R * kt::expq(t * w)), ex.cones_N.inFrame(Rd_t), 20.0, true, false);
    };
    const PotentialEval p = evaluatePotential(R_DB, cones_D, 20.0, true, true);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    const Vec3 e_w = w - R_DB.transpose() * w_d, nu = R_DB.transpose() * w_d;
    const double fd = kt::centralDiff4Scalar([&](double t) { return at(t).psi; }, 1e-4);
    // The difference's rounding floor is about eps |psi| / h ~ 2e-12 absolute:
    // relative to a rate near 0 it is noise (clang's -O1 code shows 1e-6
    // relative at |fd| = 1e-6), so the scale has a floor well above it.
    const double scale = std::max(std::abs(fd), 1e-4);
    worst = std::max(worst, std::abs(fd - (e_w.dot(p.e_r) + nu.dot(p.e_b))) / scale);
    worst_dropped = std::max(worst_dropped, std::abs(fd - e_w.dot(p.e_r)) / scale);
    // and the rate of e_r itself: J e_w + J_y nu
    const Vec3 der = kt::centralDiff4([&](double t) { return at(t).e_r; }, 1e-4);
    ASSERT_LT(kt::relErr(p.J_er_wrt_dR() * e_w + p.J_er_wrt_dy() * nu, der), 1e-6) << "state " << k;
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT(worst_dropped, 1e-2) << "the term the paper drops is not negligible";
  kt::report("E7 dPsi/dt with the e_b term, max rel. error", worst);
  kt::report("E7 dPsi/dt without it (as printed), max rel. error", worst_dropped);
}

namespace {

// I dS/dt against the reaching law -beta4 S|S|^(q1-1) - beta3 S|S|^(p1-1) -
// gamma sgn(S), with tau_d = 0, along the closed-loop flow and a moving
// reference; dS/dt by central differences of the controller's own S.
double closedLoopResidual(const FtsmcConfig& cfg, const ConeSet& cones_N, const ReferenceTrajectory& ref, double t0,
                          const AttitudeState& x) {
  FtsmcController ctrl(cfg, cones_N);
  const ControlOutput u = ctrl.update(x, ref.at(t0), t0);
  EXPECT_EQ(u.diag.status, DomainStatus::Ok);
  const Mat3& I = cfg.inertia_B;
  const Vec3 w_dot = I.inverse() * (u.tau_B - x.omega_BN_B.cross(I * x.omega_BN_B));
  const auto S = [&](double h) {
    const AttitudeState xh{x.R_NB * kt::expq(h * x.omega_BN_B + 0.5 * h * h * w_dot), x.omega_BN_B + h * w_dot};
    return ctrl.update(xh, ref.at(t0 + h), t0 + h).diag.S;
  };
  const Vec3 dS = kt::centralDiff4(S, 1e-5);
  const Vec3& s = u.diag.S;
  const double n = s.norm();
  const Vec3 sgn(s.x() > 0 ? 1 : -1, s.y() > 0 ? 1 : -1, s.z() > 0 ? 1 : -1);
  const Vec3 rhs = -cfg.beta4 * std::pow(n, cfg.q1 - 1.0) * s - cfg.beta3 * std::pow(n, cfg.p1 - 1.0) * s -
                   u.diag.gamma * sgn;
  return kt::relErr(I * dS, rhs);
}

}  // namespace

// ftsmc-tracking makes the closed-loop identity exact for a moving reference
// with cones, where the printed law (de_r/dt = J e_w) breaks it.
TEST(Tracking, TrackingLawKeepsTheClosedLoopIdentity) {
  const kt::Example ex = kt::example2();
  FtsmcConfig cfg;
  cfg.inertia_B = ex.inertia;
  cfg.tau_bar_d = 0.0;
  kt::Rng rng = kt::makeRng(21);
  double worst_tracking = 0.0, worst_printed = 0.0;
  int n = 0;
  for (int k = 0; k < 60; ++k) {
    const Mat3 R_d0 = kt::randomRotation(rng);
    // a slew (domega_d/dt != 0) evaluated mid-way, and a spin
    const ReferenceTrajectory ref = k % 2 ? ReferenceTrajectory::slew(R_d0, kt::randomRotation(rng), 0.0, 40.0)
                                          : ReferenceTrajectory::constant(R_d0, kt::randomInBall(rng, 0.05));
    const double t0 = 13.0;
    const ConeSet cones_D = ex.cones_N.inFrame(ref.at(t0).R_ND);
    if (firstConeContact(ref, ex.cones_N, 20.0)) continue;
    const Mat3 R_DB = kt::randomAdmissible(rng, cones_D, 5e-2, 1e-2, 0.2);
    const AttitudeState x{ref.at(t0).R_ND * R_DB, kt::randomInBall(rng, 0.05)};
    FtsmcController probe(cfg, ex.cones_N);
    const Vec3 S0 = probe.update(x, ref.at(t0), t0).diag.S;
    if (S0.cwiseAbs().minCoeff() < 1e-4) continue;  // keep sgn(S) constant across the stencil
    cfg.tracking = true;
    worst_tracking = std::max(worst_tracking, closedLoopResidual(cfg, ex.cones_N, ref, t0, x));
    cfg.tracking = false;
    worst_printed = std::max(worst_printed, closedLoopResidual(cfg, ex.cones_N, ref, t0, x));
    ++n;
  }
  ASSERT_GT(n, 20);
  EXPECT_LT(worst_tracking, 1e-6);
  EXPECT_GT(worst_printed, 1e-3) << "the printed law misses the moving-axes terms";
  kt::report("ftsmc-tracking closed-loop identity, moving R_d, max rel. error", worst_tracking);
  kt::report("printed law, same states", worst_printed);
}

// On S = 0 the shifted surface gives dPsi/dt = -beta1 e_r.f_p - beta2 |e_r|^(q+1)
// + sigma eps^2/(|e_r|^2+eps^2), with the moving-axes term included.
TEST(Tracking, OnTheShiftedSurfacePsiDecreasesDespiteTheMovingAxes) {
  const kt::Example ex = kt::example2();
  FtsmcConfig cfg;
  cfg.inertia_B = ex.inertia;
  cfg.tracking = true;
  kt::Rng rng = kt::makeRng(22);
  for (int k = 0; k < 200; ++k) {
    const ReferenceTrajectory ref = ReferenceTrajectory::constant(kt::randomRotation(rng), kt::randomInBall(rng, 0.05));
    const ConeSet cones_D = ex.cones_N.inFrame(ref.at(0.0).R_ND);
    const Mat3 R_DB = kt::randomAdmissible(rng, cones_D, 1e-2, 1e-2, 0.1);
    const PotentialEval p = evaluatePotential(R_DB, cones_D, cfg.alpha, true, true);
    const Vec3 nu = R_DB.transpose() * ref.at(0.0).omega_DN_D;
    const SlidingTerms st = slidingTerms(p.e_r, cfg.sliding);
    const TrackingShift sh = trackingShift(p, Vec3::Zero(), nu, Vec3::Zero(), Vec3::Zero(), cfg.tracking_epsilon);
    // the rate that puts the state on S = 0
    const Vec3 e_w = -(cfg.sliding.beta1 * st.f_p + cfg.sliding.beta2 * st.q_term + sh.kappa);
    FtsmcController ctrl(cfg, ex.cones_N);
    const AttitudeState x{ref.at(0.0).R_ND * R_DB, e_w + nu};
    ASSERT_LT(ctrl.update(x, ref.at(0.0), 0.0).diag.S.norm(), 1e-12);
    const double psi_dot = e_w.dot(p.e_r) + nu.dot(p.e_b);
    const double ek2 = cfg.tracking_epsilon * cfg.tracking_epsilon;
    const double n = p.e_r.squaredNorm() + ek2;
    const double expected = -cfg.sliding.beta1 * p.e_r.dot(st.f_p) - cfg.sliding.beta2 * st.r_pow_q * st.r +
                            sh.sigma * ek2 / n;
    ASSERT_NEAR(psi_dot, expected, 1e-12 * std::max(1.0, std::abs(psi_dot)));
  }
}
