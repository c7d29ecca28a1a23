// The safety filter (docs/safety.md). Oracles, not transcriptions:
//  * the box itself (the output never leaves it);
//  * brute force for the small optimisation problem (over every active set
//    of at most three constraints), and the projection's idempotence;
//  * finite differences in time for the closing speed (S1) and the
//    barrier's rate (S9);
//  * the barrier itself along integrated trajectories: braking keeps it
//    (S3, S9) and one hold period keeps the discrete condition (S9);
//  * whole runs and a campaign: no viable start enters a cone.

#include <numbers>
#include <gtest/gtest.h>

#include <cstring>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/control/box_rows_qp.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"
#include "keepout/tolerances.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

using kt::randomRotation;

// A random symmetric positive-definite inertia with principal moments in [lo, hi].
Mat3 randomInertia(kt::Rng& rng, double lo, double hi) {
  const Mat3 Q = randomRotation(rng);
  const Vec3 m(kt::uniform(rng, lo, hi), kt::uniform(rng, lo, hi), kt::uniform(rng, lo, hi));
  const Mat3 J = Q * m.asDiagonal() * Q.transpose();
  return 0.5 * (J + J.transpose());
}

struct FilterCase {
  ConeSet cones;
  Mat3 J;
  BrakingEnvelope env;
  SafetyConfig cfg;
  double T = 0.01;
  Result<SafetyFilter> make() const { return SafetyFilter::make(cfg, cones, J, env, T); }
  SafetyFilter filter() const { return checked(make()); }
};

FilterCase exampleCase(double torque, double d_bar) {
  FilterCase c;
  c.cones = kt::example2().cones_N;
  c.J = Vec3(250.0, 400.0, 300.0).asDiagonal();
  c.env.max_torque_B = Vec3::Constant(torque);
  c.env.disturbance_bound = d_bar;
  c.cfg.enabled = true;
  return c;
}

// A state whose barrier (S9's, the filter's) is in [h_lo, h_hi], with a
// random attitude and a rate of at most w_max; drawn by rejection.
AttitudeState stateNearBarrier(kt::Rng& rng, const FilterCase& c, double h_lo, double h_hi, double w_max) {
  const BrakeDrift drift = BrakeDrift::make(c.J, c.env);
  for (;;) {
    AttitudeState x{randomRotation(rng), kt::randomInBall(rng, w_max)};
    const double h = directionalBarrier(c.cones, c.J, c.env, drift, c.cfg.buffer_rad, x);
    if (h >= h_lo && h <= h_hi) return x;
  }
}

// A constant disturbance of norm d_bar in a random direction: the worst
// magnitude the envelope allows.
Disturbance worstSizedDisturbance(kt::Rng& rng, double d_bar) { return Disturbance::constant(d_bar * kt::randomUnit(rng)); }

}  // namespace

TEST(SafetyFilter, NeverLeavesTheBox) {
  kt::Rng rng = kt::makeRng(1101);
  long active = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    FilterCase c = exampleCase(kt::uniform(rng, 0.2, 3.0), 0.0);
    c.env.max_torque_B = Vec3(kt::uniform(rng, 0.2, 3.0), kt::uniform(rng, 0.2, 3.0), kt::uniform(rng, 0.2, 3.0));
    c.env.disturbance_bound = kt::uniform(rng, 0.0, 0.9) * c.env.max_torque_B.minCoeff();
    c.J = randomInertia(rng, 50.0, 500.0);
    const SafetyFilter f = c.filter();
    const AttitudeState x = stateNearBarrier(rng, c, -0.05, 0.3, 0.2);
    const Vec3 tau_nom = 5.0 * c.env.max_torque_B.cwiseProduct(Vec3::Random());
    const SafetyStep s = f.apply(x, tau_nom);
    active += s.active;
    for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(s.tau_B[k]), c.env.max_torque_B[k]) << "trial " << trial;
    ASSERT_TRUE(s.tau_B.allFinite());
  }
  EXPECT_GT(active, 300) << "the draws must exercise the barrier row, not only the box";
}

TEST(SafetyFilter, ReturnsTheLawsTorqueBitForBitWhenNothingBinds) {
  kt::Rng rng = kt::makeRng(1102);
  const FilterCase c = exampleCase(1.0, 0.1);
  const SafetyFilter f = c.filter();
  int unbound = 0, bound = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const AttitudeState x = stateNearBarrier(rng, c, 0.0, 1.0, 0.05);
    const Vec3 tau_nom = 0.99 * Vec3::Random();  // inside the box
    const SafetyStep s = f.apply(x, tau_nom);
    EXPECT_FALSE(s.clipped);
    if (!s.active) {
      ++unbound;
      ASSERT_EQ(std::memcmp(s.tau_B.data(), tau_nom.data(), sizeof(double) * 3), 0) << "trial " << trial;
    } else {
      ++bound;
      EXPECT_NE(s.tau_B, tau_nom) << "an active filter changes the torque";
    }
  }
  EXPECT_GT(unbound, 500);
  EXPECT_GT(bound, 20) << "near the barrier the filter must bind on some draws";
}

TEST(SafetyFilter, ItsTorqueIsAProjection) {
  // The filter's answer is the closest point of the box and its rows
  // (solveBoxRowsQp, proven against brute force below). A projection is
  // idempotent: the answer, given back as the law's torque, meets rows that
  // are no tighter (they are built for a torque bound no larger), so the
  // filter returns it unchanged up to the projection's tolerance, and its
  // answer is no farther from the law's torque than the clipped torque is
  // whenever the clip alone meets the rows.
  kt::Rng rng = kt::makeRng(1103);
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 4000 && checked < 300; ++trial) {
    FilterCase c = exampleCase(1.0, 0.1);
    c.env.max_torque_B = Vec3(kt::uniform(rng, 0.5, 2.0), kt::uniform(rng, 0.5, 2.0), kt::uniform(rng, 0.5, 2.0));
    const SafetyFilter f = c.filter();
    const AttitudeState x = stateNearBarrier(rng, c, 0.0, 0.05, 0.05);
    const Vec3 tau_nom = 2.0 * Vec3::Random();
    const SafetyStep s = f.apply(x, tau_nom);
    if (!s.active || s.infeasible) continue;
    ++checked;
    const SafetyStep again = f.apply(x, s.tau_B);
    ASSERT_FALSE(again.infeasible) << "trial " << trial;
    worst = std::max(worst, (again.tau_B - s.tau_B).norm());
    ASSERT_LE((again.tau_B - s.tau_B).norm(), 1e-9) << "trial " << trial;
    ASSERT_GT((s.tau_B - tau_nom).norm(), 0.0) << "an active filter changes the torque";
  }
  EXPECT_GE(checked, 300);
  kt::report("filter: |apply(apply(tau)) - apply(tau)| [N m]", worst);
}

TEST(SafetyFilter, ClosingSpeedIsMinusTheRateOfPhi) {
  // S1: v = omega . n = -d(phi)/dt, checked by a central difference of phi
  // along R(t) = R exp(t omega^).
  kt::Rng rng = kt::makeRng(1104);
  const ConeSet cones = kt::example2().cones_N;
  double worst = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const AttitudeState x{randomRotation(rng), kt::randomInBall(rng, 0.3)};
    for (int i = 0; i < cones.size(); ++i) {
      const ConeApproach a = coneApproach(cones, i, 0.0, x);
      if (a.sin_phi < 1e-3) continue;
      const double h = 1e-5;
      const double phi_p = coneApproach(cones, i, 0.0, {x.R_NB * so3::exp(h * x.omega_BN_B), x.omega_BN_B}).phi;
      const double phi_m = coneApproach(cones, i, 0.0, {x.R_NB * so3::exp(-h * x.omega_BN_B), x.omega_BN_B}).phi;
      const double fd = -(phi_p - phi_m) / (2.0 * h);
      worst = std::max(worst, std::abs(fd - a.v));
      ASSERT_NEAR(fd, a.v, 1e-8) << "trial " << trial << " cone " << i;
      EXPECT_NEAR(a.n_B.dot(cones.boresight()), 0.0, 1e-12);
    }
  }
  kt::report("closing speed vs -dphi/dt (central difference)", worst);
}

TEST(SafetyFilter, ConeAngleIsTheAtan2OfItsSinAndCos) {
  // S1's phi comes from asin or acos, whichever is well conditioned; it must
  // be atan2(sin phi, cos phi) over the whole of [0, pi], across the switch
  // at |cos phi| = sin phi and next to the axis and its antipode.
  kt::Rng rng = kt::makeRng(1105);
  const ConeSet cones = kt::example2().cones_N;
  const Vec3& g = cones.boresight();
  // A boresight at a chosen angle psi from the axis y of cone 0, turned about n.
  const Vec3 y = cones[0].axis;
  const Vec3 n = y.unitOrthogonal();
  double worst = 0.0;
  int near_switch = 0, obtuse = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const double pick = kt::uniform(rng, 0.0, 1.0);
    const double psi = trial % 4 == 0 ? 0.25 * std::numbers::pi * (trial % 8 == 0 ? 1.0 : 3.0) + kt::uniform(rng, -1e-9, 1e-9)
                       : trial % 4 == 1 ? (pick < 0.5 ? kt::uniform(rng, 0.0, 1e-6) : std::numbers::pi - kt::uniform(rng, 0.0, 1e-6))
                                        : kt::uniform(rng, 0.0, std::numbers::pi);
    // R_NB maps g to the direction at psi from y, about n.
    const Vec3 target = so3::exp(psi * n) * y;
    const Vec3 axis = g.cross(target);
    const double s_axis = axis.norm(), ang = std::atan2(s_axis, g.dot(target));
    const Mat3 R = s_axis > 0.0 ? so3::exp((ang / s_axis) * axis) : Mat3::Identity();
    const AttitudeState x{R * so3::exp(1e-3 * g * kt::uniform(rng, -1, 1)), Vec3::Zero()};
    const ConeApproach a = coneApproach(cones, 0, 0.0, x);
    const double err = std::abs(a.phi - std::atan2(a.sin_phi, a.cos_phi));
    worst = std::max(worst, err);
    ASSERT_LE(err, 1e-15) << "trial " << trial << " psi " << psi;
    EXPECT_NEAR(a.phi, psi, 1e-8) << "trial " << trial;
    near_switch += std::abs(std::abs(a.cos_phi) - a.sin_phi) < 1e-8;
    obtuse += a.cos_phi < -a.sin_phi;
  }
  EXPECT_GE(near_switch, 800);
  EXPECT_GE(obtuse, 800);
  kt::report("phi vs atan2(sin phi, cos phi) [rad]", worst);
}

TEST(SafetyFilter, BrakingAngleSeriesRoundsLikeSinAndCos) {
  // The filter takes sin and cos of L from their series up to
  // tol::kSafetySeriesAngle: within 2 ulp of the library's, in double and
  // in float, at every one of 100 001 points up to it.
  double worst_d = 0.0, worst_f = 0.0;
  for (int k = 0; k <= 100000; ++k) {
    const double L = tol::kSafetySeriesAngle * k / 100000.0;
    double s, c;
    detail::brakingAngleSeries(L, s, c);
    const double eps = std::numeric_limits<double>::epsilon();
    const double es = std::abs(s - std::sin(L)) / (eps * std::max(std::sin(L), 1e-300)), ec = std::abs(c - std::cos(L)) / eps;
    worst_d = std::max({worst_d, L > 0.0 ? es : 0.0, ec});
    ASSERT_TRUE(L == 0.0 ? s == 0.0 : es <= 2.0) << "L " << L;
    ASSERT_LE(ec, 2.0) << "L " << L;
    float sf, cf;
    const float Lf = static_cast<float>(L);
    detail::brakingAngleSeries(Lf, sf, cf);
    const double epsf = std::numeric_limits<float>::epsilon();
    const double efs = Lf > 0.0f ? std::abs(sf - std::sin(double(Lf))) / (epsf * std::sin(double(Lf))) : 0.0;
    const double efc = std::abs(cf - std::cos(double(Lf))) / epsf;
    worst_f = std::max({worst_f, efs, efc});
    ASSERT_LE(efs, 2.0) << "L " << L;
    ASSERT_LE(efc, 2.0) << "L " << L;
  }
  kt::report("series sin, cos of L vs the library's, double [ulp]", worst_d);
  kt::report("series sin, cos of L vs the library's, float [ulp]", worst_f);
}

TEST(SafetyFilter, BrakingKeepsTheBarrierFromEveryViableState) {
  // S3 and "maximum braking is admissible everywhere in the viable set":
  // from any state with H >= 0, braking with u = -U_bar omega/|omega| (inside
  // the box) under any disturbance of norm <= d_bar never lets H decrease,
  // so no cone is entered.
  kt::Rng rng = kt::makeRng(1105);
  const FilterCase c = exampleCase(1.0, 0.3);
  const RigidBody body = RigidBody::fromInertia(c.J);
  const double U_bar = c.env.max_torque_B.minCoeff();
  double worst_drop = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    AttitudeState x = stateNearBarrier(rng, c, 0.0, 0.02, 0.08);
    const Disturbance d = worstSizedDisturbance(rng, c.env.disturbance_bound);
    double h_prev = brakingBarrier(c.cones, c.J, c.env, 0.0, x);
    const double dt = 1e-3;
    // Until the body has (nearly) stopped: below 1e-4 rad/s a fixed-step
    // integration of the switching brake chatters about omega = 0, which
    // is a property of the integrator, not of the barrier.
    for (int k = 0; k < 200000 && x.omega_BN_B.norm() > 1e-4; ++k) {
      const Vec3 u = -U_bar * x.omega_BN_B.normalized();
      const RigidState next = rk4Step(body, {x.R_NB, x.omega_BN_B}, u, d, k * dt, dt);
      x = {next.R_NB, next.omega_BN_B};
      const double h = brakingBarrier(c.cones, c.J, c.env, 0.0, x);
      worst_drop = std::max(worst_drop, h_prev - h);
      ASSERT_GE(h, h_prev - 1e-10) << "trial " << trial << " step " << k;
      ASSERT_GT(c.cones.minAngularMargin(x.R_NB), 0.0);
      h_prev = h;
    }
  }
  kt::report("largest one-step decrease of H under braking", worst_drop);
}

TEST(SafetyFilter, DirectionalBarrierKeepsUnderBrakingAndIsAtLeastS3) {
  // S9: H'_i >= H_i everywhere, and from any state with H' >= 0 the brake
  // -U_bar omega/|omega| under a disturbance of norm <= d_bar never lets H'
  // decrease. The draws are states near H' = 0 whose factor is strictly
  // inside (0, 1), where H' differs from S3's H, with random inertias,
  // boxes and bounds, and constant disturbances of norm d_bar: random,
  // along the closing normal, against it and along the rate at the start.
  kt::Rng rng = kt::makeRng(1111);
  double worst_drop = 0.0;
  int trials = 0;
  while (trials < 80) {
    FilterCase c = exampleCase(kt::uniform(rng, 0.2, 2.0), 0.0);
    c.env.disturbance_bound = kt::uniform(rng, 0.0, 0.6) * c.env.max_torque_B.minCoeff();
    c.J = randomInertia(rng, 50.0, 500.0);
    const BrakeDrift drift = BrakeDrift::make(c.J, c.env);
    AttitudeState x{randomRotation(rng), kt::randomInBall(rng, 0.05)};
    int i = -1;
    const double h0 = directionalBarrier(c.cones, c.J, c.env, drift, 0.0, x, &i);
    const double h_s3 = brakingBarrier(c.cones, c.J, c.env, 0.0, x);
    ASSERT_GE(h0, h_s3) << "H' >= H (S9)";
    if (!(h0 >= 0.0 && h0 < 0.05) || !(h0 > h_s3 + 1e-6)) continue;
    ++trials;
    const ConeApproach k = coneApproach(c.cones, i, 0.0, x);
    const double d_bar = c.env.disturbance_bound;
    const Vec3 dirs[4] = {kt::randomUnit(rng), k.n_B, -k.n_B, x.omega_BN_B.normalized()};
    const Disturbance d = Disturbance::constant(d_bar * dirs[trials % 4]);
    const RigidBody body = RigidBody::fromInertia(c.J);
    const double U_bar = c.env.max_torque_B.minCoeff();
    double h_prev = h0;
    const double dt = 1e-3;
    // Until the body has (nearly) stopped, as in the S3 test above.
    for (int s = 0; s < 400000 && x.omega_BN_B.norm() > 1e-4; ++s) {
      const Vec3 u = -U_bar * x.omega_BN_B.normalized();
      const RigidState next = rk4Step(body, {x.R_NB, x.omega_BN_B}, u, d, s * dt, dt);
      x = {next.R_NB, next.omega_BN_B};
      const double h = directionalBarrier(c.cones, c.J, c.env, drift, 0.0, x);
      worst_drop = std::max(worst_drop, h_prev - h);
      ASSERT_GE(h, h_prev - 1e-10) << "trial " << trials << " step " << s;
      ASSERT_GT(c.cones.minAngularMargin(x.R_NB), 0.0);
      h_prev = h;
    }
  }
  kt::report("largest one-step decrease of H' under braking", worst_drop);
}

TEST(SafetyFilter, DirectionalBarrierRateIsItsTimeDerivativeAndTheBrakeKeepsIt) {
  // S9's rate, a_u . u + a_d . d + b, against a central difference in time of
  // H'_i along RK4 under a constant torque and disturbance, at random
  // states on each piece (off the seams); and the claim of S9 in its exact
  // form: at every state with H'_i >= 0, the brake's worst-case rate is >= 0.
  kt::Rng rng = kt::makeRng(1112);
  double worst_fd = 0.0, worst_brake = INFINITY;
  int pieces[3] = {0, 0, 0}, brake_checked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    FilterCase c = exampleCase(kt::uniform(rng, 0.2, 2.0), 0.0);
    c.env.disturbance_bound = kt::uniform(rng, 0.0, 0.6) * c.env.max_torque_B.minCoeff();
    c.J = randomInertia(rng, 50.0, 500.0);
    const BrakeDrift drift = BrakeDrift::make(c.J, c.env);
    const AttitudeState x{randomRotation(rng), kt::randomInBall(rng, 0.05)};
    const int i = static_cast<int>(trial % c.cones.size());
    const BarrierRate r = directionalBarrierRate(c.cones, i, c.J, c.env, drift, 0.0, x);
    ConeSet one = kt::conesOn(c.cones.boresight());
    kt::add(one, c.cones[i]);
    const auto H = [&](const AttitudeState& y) { return directionalBarrier(one, c.J, c.env, drift, 0.0, y); };
    const double U_bar = c.env.max_torque_B.minCoeff(), d_bar = c.env.disturbance_bound;
    if (H(x) >= 0.0 && x.omega_BN_B.norm() > 1e-6) {
      const Vec3 u_b = -U_bar * x.omega_BN_B.normalized();
      worst_brake = std::min(worst_brake, r.worst(u_b, d_bar));
      ASSERT_GE(r.worst(u_b, d_bar), -1e-12) << "trial " << trial;
      ++brake_checked;
    }
    const Vec3 u = c.env.max_torque_B.cwiseProduct(Vec3::Random());
    const Vec3 dv = d_bar * kt::randomUnit(rng);
    const RigidBody body = RigidBody::fromInertia(c.J);
    const Disturbance d = Disturbance::constant(dv);
    const double h = 1e-4;
    const RigidState xp = rk4Step(body, {x.R_NB, x.omega_BN_B}, u, d, 0.0, h);
    const RigidState xm = rk4Step(body, {x.R_NB, x.omega_BN_B}, u, d, 0.0, -h);
    const double hp = H({xp.R_NB, xp.omega_BN_B}), hm = H({xm.R_NB, xm.omega_BN_B}), h0 = H(x);
    // Off the seams: the one-sided differences agree (no kink within h).
    const double fwd = (hp - h0) / h, bwd = (h0 - hm) / h;
    if (std::abs(fwd - bwd) > 1e-5 * (1.0 + std::abs(fwd))) continue;
    const double fd = (hp - hm) / (2.0 * h);
    const double rate = r.a_u.dot(u) + r.a_d.dot(dv) + r.b;
    const double L = stoppingAngle(c.J, x.omega_BN_B, c.env);
    pieces[L == 0.0 ? 0 : (rate == -coneApproach(c.cones, i, 0.0, x).v ? 0 : (r.a_u == r.a_d && r.a_u == -x.omega_BN_B / c.env.guaranteedBrake() ? 2 : 1))]++;
    worst_fd = std::max(worst_fd, std::abs(fd - rate) / (1e-3 + std::abs(rate)));
    ASSERT_NEAR(fd, rate, 1e-6 * (1e-3 + std::abs(rate))) << "trial " << trial;
  }
  EXPECT_GT(pieces[0], 100) << "away";
  EXPECT_GT(pieces[1], 100) << "interior";
  EXPECT_GT(pieces[2], 100) << "S3";
  EXPECT_GT(brake_checked, 500);
  kt::report("S9 rate vs central difference (relative)", worst_fd);
  kt::report("smallest worst-case rate of H' under the brake [rad/s]", worst_brake);
}

TEST(SafetyFilter, ViableStartFollowsTheStoppingAngle) {
  FilterCase c = exampleCase(1.0, 0.1);
  // At rest 1 degree outside cone 1: viable. Spinning at the rate whose
  // stopping angle E / (U_bar - d_bar) is 2 degrees: not viable.
  const ConeSet& cones = c.cones;
  const Vec3 y = cones[0].axis;
  const Vec3 p = y.unitOrthogonal();
  const double ang = cones[0].half_angle + kt::deg(1.0);
  const Vec3 b = std::cos(ang) * y + std::sin(ang) * p;  // ang from y, on the side away from the others
  const Mat3 R = Eigen::Quaterniond::FromTwoVectors(cones.boresight(), b).toRotationMatrix();
  AttitudeState x{R, Vec3::Zero()};
  EXPECT_NEAR(cones.angularMargin(0, R), kt::deg(1.0), 1e-9);
  ASSERT_EQ(cones.minAngularMargin(R), cones.angularMargin(0, R)) << "the other cones are farther";
  EXPECT_NEAR(brakingBarrier(cones, c.J, c.env, 0.0, x), cones.minAngularMargin(R), 1e-12);
  EXPECT_GE(brakingBarrier(cones, c.J, c.env, 0.0, x), 0.0);
  const double brake = c.env.guaranteedBrake();
  const double E = 2.0 * std::numbers::pi / 180.0 * brake;
  x.omega_BN_B = Vec3::UnitY() * std::sqrt(2.0 * E / c.J(1, 1));
  EXPECT_NEAR(brakingBarrier(cones, c.J, c.env, 0.0, x), cones.minAngularMargin(R) - 2.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_LT(brakingBarrier(cones, c.J, c.env, 0.0, x), 0.0);
  // The buffer is subtracted; an unbounded box leaves only the margin.
  EXPECT_NEAR(brakingBarrier(cones, c.J, c.env, 0.5 * std::numbers::pi / 180.0, {R, Vec3::Zero()}),
              cones.minAngularMargin(R) - 0.5 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(brakingBarrier(cones, c.J, BrakingEnvelope{}, 0.0, x), cones.minAngularMargin(R), 1e-12);
}

// Each refusal is an Error (no exception below the boundary) whose message
// says what is allowed; checked() turns it into the boundary's exception.
TEST(SafetyFilter, RejectsAnEnvelopeItCannotBrakeWith) {
  const auto refusal = [](const FilterCase& c) {
    const Result<SafetyFilter> r = c.make();
    return r.ok() ? std::string("accepted") : std::string(r.error().message);
  };
  const auto says = [](const std::string& message, const char* allowed) {
    return message.find(allowed) != std::string::npos;
  };
  FilterCase c = exampleCase(1.0, 1.0);  // the disturbance bound eats the whole box
  EXPECT_PRED2(says, refusal(c), "min_k max_torque_k > disturbance.bound");
  EXPECT_THROW(c.filter(), std::invalid_argument);
  c = exampleCase(1.0, 0.1);
  c.env.max_torque_B = Vec3::Constant(INFINITY);
  EXPECT_PRED2(says, refusal(c), "a finite torque box with every component > 0");
  c = exampleCase(1.0, 0.1);
  c.cfg.alpha = 200.0;  // alpha T = 2 > 1
  EXPECT_PRED2(says, refusal(c), "safety.alpha must be in (0, 1/control_period]");
  c = exampleCase(1.0, 0.1);
  c.cfg.buffer_rad = -0.01;
  EXPECT_PRED2(says, refusal(c), "safety.buffer_deg must be >= 0");
  c = exampleCase(1.0, 0.1);
  c.T = 0.0;
  EXPECT_PRED2(says, refusal(c), "control_period > 0");
  c = exampleCase(1.0, 0.1);
  c.J(0, 0) = -1.0;
  EXPECT_PRED2(says, refusal(c), "symmetric positive-definite inertia");
  c = exampleCase(1.0, 0.1);
  Cone turning = kt::cone(Vec3::UnitX(), 0.3);
  turning.axis_rate = Vec3(0.0, 0.0, 0.01);  // [rad/s]
  kt::add(c.cones, turning);
  EXPECT_PRED2(says, refusal(c), "every axis_rate must be zero");
  EXPECT_EQ(refusal(exampleCase(1.0, 0.1)), "accepted");
}

namespace {

using kt::scenarioPath;

std::string filterLoadError(std::vector<Override> o) {
  try {
    loadScenario(scenarioPath("example1.toml"), o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// The "small disturbance": the paper's frequencies and phases, 0.05 N m per axis.
std::vector<Override> smallDisturbance() {
  return {{"disturbance.model", "\"sinusoid\""},
          {"disturbance.amplitude", "[0.05, 0.05, 0.05]"},
          {"disturbance.frequency", "[0.6283185307179586, 0.3141592653589793, 0.15707963267948966]"},
          {"disturbance.phase", "[0, 1.5707963267948966, 0]"},
          {"disturbance.bound", "0.1"}};
}

}  // namespace

TEST(SafetyFilter, BadSafetyInputNamesTheKey) {
  const std::string no_box = filterLoadError({{"safety.filter", "\"cbf\""}});
  EXPECT_NE(no_box.find("safety.filter"), std::string::npos) << no_box;
  EXPECT_NE(no_box.find("max_torque"), std::string::npos) << no_box;
  const std::string weak = filterLoadError({{"safety.filter", "\"cbf\""}, {"actuator.max_torque", "[0.5, 1, 1]"}});
  EXPECT_NE(weak.find("disturbance.bound"), std::string::npos) << weak;
  const std::string alpha = filterLoadError({{"safety.alpha", "500"}});
  EXPECT_NE(alpha.find("safety.alpha"), std::string::npos) << alpha;
  const std::string kind = filterLoadError({{"safety.filter", "\"qp\""}});
  EXPECT_NE(kind.find("cbf"), std::string::npos) << kind;
  EXPECT_EQ(filterLoadError({{"safety.filter", "\"cbf\""}, {"actuator.max_torque", "[2, 2, 2]"}}), "");
}

TEST(SafetyFilter, LeavesTheConstrainedDemoRunsUnchangedWhereNothingBinds) {
  // A box far above the law's peak torque: nothing binds, so the runs are
  // the unfiltered ones, to the bit.
  for (const char* f : {"example1.toml", "example2.toml"}) {
    const Scenario plain = loadScenario(scenarioPath(f), {{"actuator.max_torque", "[1000, 1000, 1000]"}});
    Scenario filtered = plain;
    filtered.safety.enabled = true;
    const RunSummary a = simulate(plain, {.keep_trajectory = false, .progress = {}, .make_actuator = {}}).summary;
    const RunSummary b = simulate(filtered, {.keep_trajectory = false, .progress = {}, .make_actuator = {}}).summary;
    EXPECT_EQ(b.filter_active_steps, 0) << f;
    ASSERT_TRUE(a.min_margin_deg && b.min_margin_deg && a.settle_time_s && b.settle_time_s);
    EXPECT_EQ(*a.min_margin_deg, *b.min_margin_deg) << f;
    EXPECT_EQ(*a.settle_time_s, *b.settle_time_s) << f;
    ASSERT_TRUE(b.min_barrier.has_value());
  }
}

TEST(SafetyFilter, KeepsTheConeThatTheUnconstrainedLawEnters) {
  const Scenario plain = loadScenario(scenarioPath("example1_unconstrained.toml"), {{"actuator.max_torque", "[2, 2, 2]"}});
  Scenario filtered = plain;
  filtered.safety.enabled = true;
  EXPECT_TRUE(simulate(plain, {.keep_trajectory = false, .progress = {}, .make_actuator = {}}).summary.violated);
  const RunSummary s = simulate(filtered, {.keep_trajectory = false, .progress = {}, .make_actuator = {}}).summary;
  EXPECT_FALSE(s.violated);
  EXPECT_GT(s.filter_active_steps, 0);
  EXPECT_GE(*s.min_barrier, -1e-12);
}

TEST(SafetyFilter, Campaign200RunsAt1NmKeepsEveryViableStart) {
  // The acceptance campaign: Example 1, 1 N m, the small
  // disturbance, uniform starts at least 2 deg from the cone,
  // omega_sigma = 0.01, 400 s. The unfiltered law enters the cone on some
  // of these draws; the filter on none of the viable ones.
  std::vector<Override> o = smallDisturbance();
  for (const Override& x : std::vector<Override>{{"actuator.max_torque", "[1, 1, 1]"},
                                                 {"montecarlo.initial_attitude", "\"uniform\""},
                                                 {"montecarlo.min_initial_margin_deg", "2"},
                                                 {"montecarlo.omega_sigma", "0.01"},
                                                 {"simulation.duration", "400"}})
    o.push_back(x);
  const Scenario plain = loadScenario(scenarioPath("example1.toml"), o);
  o.push_back({"safety.filter", "\"cbf\""});
  const Scenario filtered = loadScenario(scenarioPath("example1.toml"), o);
  const std::vector<McRow> base = runMonteCarlo(plain, plain.montecarlo, 1, 0, 200, 2);
  const std::vector<McRow> rows = runMonteCarlo(filtered, filtered.montecarlo, 1, 0, 200, 2);
  long viable = 0, violated_viable = 0, violated_base = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    violated_base += base[k].status == McOutcome::Violated;
    if (!rows[k].viable_start) continue;
    ++viable;
    violated_viable += rows[k].status == McOutcome::Violated;
    EXPECT_NE(rows[k].status, McOutcome::Violated) << "run " << k;
  }
  EXPECT_EQ(violated_viable, 0);
  EXPECT_GE(viable, 190) << "at least 95 % of the draws are viable";
  EXPECT_GT(violated_base, 0) << "the unfiltered law must enter the cone on some draw, or the campaign proves nothing";
}

// ---- with reaction wheels (S8) ---------------------------------------------------

TEST(SafetyFilter, WheelEnvelopeIsDeliverableAndTight) {
  // Every vertex of the cube [-c, c]^3 is a reaction torque the wheels give
  // exactly (the allocation's scale is 1), and a cube 1e-6 larger is not:
  // some vertex then needs more than the wheels have.
  for (const std::vector<Override>& o :
       {std::vector<Override>{}, std::vector<Override>{{"actuator.wheels.failed", "[3]"}},
        std::vector<Override>{{"actuator.wheels", "{layout = \"orthogonal3\", spin_inertia = 0.0796, max_torque = 0.2, "
                                                  "max_speed_rpm = 6000}"}}}) {
    const Scenario sc = loadScenario(scenarioPath("example1_wheels.toml"), o);
    const WheelArray& w = *sc.wheels;
    const double c = wheelTorqueCube(w);
    const WheelVec zero = WheelVec::Zero(w.size());
    double worst = 1.0;
    for (const Vec3& v : {Vec3(1, 1, 1), Vec3(1, 1, -1), Vec3(1, -1, 1), Vec3(-1, 1, 1), Vec3(-1, -1, -1)}) {
      EXPECT_EQ(allocateWheels(w, c * v, Vec3::Zero(), zero, zero, zero, 0.01).scale, 1.0) << v.transpose();
      worst = std::min(worst, allocateWheels(w, (1 + 1e-6) * c * v, Vec3::Zero(), zero, zero, zero, 0.01).scale);
    }
    EXPECT_LT(worst, 1.0) << "the cube is the largest";
    EXPECT_GT(c, 0.0);
  }
}

TEST(SafetyFilter, WheelCampaignsKeepEveryViableStart) {
  // smallsat_sun with geometric-pd (the law that drives at the Sun) and
  // example1_wheels with the paper's law: uniform starts at least 2 deg
  // from the cone, omega_sigma = 0.01, the scenarios' own wheels.
  struct FilterCase {
    const char* file;
    const char* law;
    long runs;
  };
  for (const FilterCase& c : {FilterCase{"smallsat_sun.toml", "\"geometric-pd\"", 300}, FilterCase{"example1_wheels.toml", "\"ftsmc\"", 100}}) {
    std::vector<Override> o = {{"controller.law", c.law},
                               {"montecarlo.initial_attitude", "\"uniform\""},
                               {"montecarlo.min_initial_margin_deg", "2"},
                               {"montecarlo.omega_sigma", "0.01"}};
    const Scenario plain = loadScenario(scenarioPath(c.file), o);
    o.push_back({"safety.filter", "\"cbf\""});
    const Scenario filtered = loadScenario(scenarioPath(c.file), o);
    const std::vector<McRow> base = runMonteCarlo(plain, plain.montecarlo, 1, 0, c.runs, 2);
    const std::vector<McRow> rows = runMonteCarlo(filtered, filtered.montecarlo, 1, 0, c.runs, 2);
    long violated_base = 0, viable = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      violated_base += base[k].status == McOutcome::Violated;
      if (!rows[k].viable_start) continue;
      ++viable;
      EXPECT_NE(rows[k].status, McOutcome::Violated) << c.file << " run " << k;
      EXPECT_EQ(rows[k].wheel_speed_saturated_steps, 0) << c.file << " run " << k << ": the momentum assumption";
    }
    EXPECT_GT(violated_base, 0) << c.file << ": the unfiltered law must enter the cone on some draw";
    EXPECT_GT(viable, c.runs / 2) << c.file;
  }
}

TEST(SafetyFilter, ReportsTheExactBarrierWithFarConesSkipped) {
  // The filter forms H'_i exactly only for the cones that can decide a row
  // or h_min (docs/safety.md, "Cost"); h_min and its cone must still equal
  // directionalBarrier's, to the bit, with up to 16 cones near and far.
  kt::Rng rng = kt::makeRng(311);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    ConeSet cones = kt::conesOn(kt::randomUnit(rng));
    const int n = 1 + trial % kMaxCones;
    for (int i = 0; i < n; ++i) kt::add(cones, kt::cone(kt::randomUnit(rng), kt::uniform(rng, 0.02, 0.4)));
    BrakingEnvelope env;
    env.max_torque_B = Vec3(kt::uniform(rng, 0.5, 2), kt::uniform(rng, 0.5, 2), kt::uniform(rng, 0.5, 2));
    env.disturbance_bound = kt::uniform(rng, 0.0, 0.3);
    const Mat3 J = Vec3(kt::uniform(rng, 100, 400), kt::uniform(rng, 100, 400), kt::uniform(rng, 100, 400)).asDiagonal();
    SafetyConfig cfg;
    cfg.enabled = true;
    cfg.buffer_rad = trial % 3 == 0 ? 0.01 : 0.0;
    const SafetyFilter f = keepout::checked(SafetyFilter::make(cfg, cones, J, env, 0.01));
    const AttitudeState x{kt::randomRotation(rng), kt::randomInBall(rng, 0.05)};
    int cone = -1;
    const double h = directionalBarrier(cones, J, env, BrakeDrift::make(J, env), cfg.buffer_rad, x, &cone);
    const SafetyStep s = f.apply(x, kt::randomInBall(rng, 2.0));
    ASSERT_EQ(s.h_min, h) << "trial " << trial;
    ASSERT_EQ(s.cone, cone) << "trial " << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(SafetyFilter, BoxRowsQpIsTheExactProjectionOrReportsInfeasible) {
  // The oracle: the minimiser of |u - u0|^2 over a non-empty polyhedron in
  // R^3 is the projection of u0 onto the affine set of some <= 3 of its
  // constraints, so the closest feasible one of all those projections is the
  // answer; when none is feasible the polyhedron is empty. One draw in
  // eight has a single row: the closed form (projectOntoBoxAndRow) answers
  // it; the others run the dual active-set iteration.
  kt::Rng rng = kt::makeRng(1113);
  constexpr int kRows = 8;
  int feasible = 0, infeasible = 0, multi_active = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 U(kt::uniform(rng, 0.2, 2.0), kt::uniform(rng, 0.2, 2.0), kt::uniform(rng, 0.2, 2.0));
    const Vec3 u0 = 3.0 * U.cwiseProduct(Vec3::Random());
    const int m = 1 + static_cast<int>(trial % kRows);
    std::array<Vec3, kRows> a{};
    std::array<double, kRows> b{};
    const Vec3 inside = U.cwiseProduct(Vec3::Random());
    const bool make_feasible = trial % 4 != 0;
    for (int j = 0; j < m; ++j) {
      a[static_cast<std::size_t>(j)] = kt::uniform(rng, 0.1, 10.0) * kt::randomUnit(rng);
      b[static_cast<std::size_t>(j)] = make_feasible ? a[static_cast<std::size_t>(j)].dot(inside) +
                                                            kt::uniform(rng, 0.0, 0.5) * a[static_cast<std::size_t>(j)].norm()
                                                      : kt::uniform(rng, -20.0, 5.0);
    }
    const BoxRowsQpResult<double> r = solveBoxRowsQp<double, kRows>(u0, U, a, b, m, 1e-12);
    // Brute force over every subset of at most 3 of the 6 + m constraints.
    const int n_c = 6 + m;
    const auto normal = [&](int c) -> Vec3 {
      return c < 6 ? Vec3((c < 3 ? 1.0 : -1.0) * Vec3::Unit(c % 3)) : a[static_cast<std::size_t>(c - 6)];
    };
    const auto bound = [&](int c) { return c < 6 ? U[c % 3] : b[static_cast<std::size_t>(c - 6)]; };
    const auto meets = [&](const Vec3& u) {
      for (int c = 0; c < n_c; ++c)
        if (normal(c).dot(u) - bound(c) > 1e-9 * normal(c).norm()) return false;
      return true;
    };
    double best = INFINITY;
    Vec3 best_u = Vec3::Zero();
    int best_q = 0;
    // Subsets {c1 < c2 < c3}, with -1 for "none" (then the later ones are -1 too).
    for (int c1 = -1; c1 < n_c; ++c1)
      for (int c2 = -1; c2 < n_c; ++c2)
        for (int c3 = -1; c3 < n_c; ++c3) {
          if ((c1 < 0 && c2 >= 0) || (c2 < 0 && c3 >= 0)) continue;
          if ((c2 >= 0 && c2 <= c1) || (c3 >= 0 && c3 <= c2)) continue;
          int S[3], q = 0;
          for (const int c : {c1, c2, c3})
            if (c >= 0) S[q++] = c;
          Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
          Vec3 rhs = Vec3::Zero();
          for (int i = 0; i < q; ++i) {
            rhs[i] = normal(S[i]).dot(u0) - bound(S[i]);
            for (int j = 0; j < q; ++j) G(i, j) = normal(S[i]).dot(normal(S[j]));
          }
          if (q > 0 && std::abs(G.topLeftCorner(q, q).determinant()) < 1e-9) continue;
          const Vec3 lam = G.ldlt().solve(rhs);
          Vec3 u = u0;
          for (int i = 0; i < q; ++i) u -= lam[i] * normal(S[i]);
          if (meets(u) && (u - u0).norm() < best) {
            best = (u - u0).norm();
            best_u = u;
            best_q = q;
          }
        }
    if (std::isfinite(best)) {
      ++feasible;
      multi_active += best_q >= 2;
      ASSERT_TRUE(r.feasible) << "trial " << trial;
      worst = std::max(worst, (r.u - best_u).norm());
      ASSERT_LE((r.u - best_u).norm(), 1e-9 * (1.0 + u0.norm()))
          << "trial " << trial << ": solver " << r.u.transpose() << " at " << (r.u - u0).norm() << ", brute force "
          << best_u.transpose() << " at " << best << " with " << best_q << " active";
    } else {
      ++infeasible;
      ASSERT_FALSE(r.feasible) << "trial " << trial;
    }
  }
  EXPECT_GT(feasible, 1500);
  EXPECT_GT(infeasible, 200);
  EXPECT_GT(multi_active, 500) << "the draws must exercise two and three active constraints";
  kt::report("box-rows QP vs brute force", worst);
}

TEST(SafetyFilter, BoxRowsQpOneRowClosedFormAgreesWithTheIteration) {
  // Two independent algorithms on one problem: a single row takes the
  // closed form, and the same row given twice takes the dual active-set
  // iteration (the copy is met once the first is active). Starts inside
  // and outside the box, normals with zero components (fewer kinks), rows
  // that do not bind, bind, or no box point meets.
  kt::Rng rng = kt::makeRng(1114);
  int unbound = 0, bound = 0, past_a_kink = 0, empty = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 U(kt::uniform(rng, 0.2, 2.0), kt::uniform(rng, 0.2, 2.0), kt::uniform(rng, 0.2, 2.0));
    const Vec3 u0 = 3.0 * U.cwiseProduct(Vec3(kt::uniform(rng, -1.0, 1.0), kt::uniform(rng, -1.0, 1.0),
                                              kt::uniform(rng, -1.0, 1.0)));
    Vec3 n = kt::randomUnit(rng);
    if (trial % 4 == 1) n[trial % 3] = 0.0;
    if (trial % 4 == 2) n[(trial + 1) % 3] = n[(trial + 2) % 3] = 0.0;
    n.normalize();
    const double reach = n.cwiseAbs().dot(U);  // max of n . u over the box
    const double scale = kt::uniform(rng, 0.1, 10.0);
    const std::array<Vec3, 2> a{scale * n, scale * n};
    const std::array<double, 2> b{scale * kt::uniform(rng, -reach - 0.2, reach + 0.2),
                                  scale * kt::uniform(rng, -reach - 0.2, reach + 0.2)};
    const std::array<double, 2> b2{b[0], b[0]};
    const BoxRowsQpResult<double> closed = solveBoxRowsQp<double, 2>(u0, U, a, b, 1, 1e-12);
    const BoxRowsQpResult<double> iter = solveBoxRowsQp<double, 2>(u0, U, a, b2, 2, 1e-12);
    ASSERT_EQ(closed.feasible, iter.feasible) << "trial " << trial;
    if (!closed.feasible) {
      ++empty;
      continue;
    }
    const Vec3 clip = u0.cwiseMax(-U).cwiseMin(U);
    if (n.dot(clip) <= b[0] / scale) {
      ++unbound;
      ASSERT_EQ(closed.u, clip) << "trial " << trial << ": the clipped torque meets the row";
    } else {
      ++bound;
      for (int k = 0; k < 3; ++k)
        past_a_kink += std::abs(closed.u[k]) == U[k] && std::abs(clip[k]) < U[k];
    }
    worst = std::max(worst, (closed.u - iter.u).norm());
    ASSERT_LE((closed.u - iter.u).norm(), 1e-12 * (1.0 + u0.norm()))
        << "trial " << trial << ": closed form " << closed.u.transpose() << ", iteration " << iter.u.transpose();
  }
  EXPECT_GT(unbound, 2000);
  EXPECT_GT(bound, 5000);
  EXPECT_GT(past_a_kink, 1000) << "the draws must carry the root past a kink of clamp(u0 - l n)";
  EXPECT_GT(empty, 1000);
  kt::report("one-row closed form vs the iteration", worst);
}

TEST(SafetyFilter, DirectionalHoldPeriodKeepsTheDiscreteBarrierCondition) {
  // S9's hold margin: when the rows are feasible, the filtered torque held
  // over one period T gives H'(t + s) >= (1 - alpha s) H'(t) for every s in
  // [0, T], under constant disturbances of norm d_bar in four directions,
  // from states near H' = 0, with the sampled-data step of the smallsat
  // class (T = 0.2 s) and of Example 1. With the margin scaled by 1/4 this
  // test fails (39 misses).
  kt::Rng rng = kt::makeRng(1114);
  int checked = 0, active = 0, missed = 0;
  double worst = 0.0;
  for (const double T : {0.01, 0.2}) {
    for (int trial = 0; trial < 1500; ++trial) {
      FilterCase c = exampleCase(kt::uniform(rng, 0.3, 2.0), 0.0);
      c.env.disturbance_bound = kt::uniform(rng, 0.0, 0.5) * c.env.max_torque_B.minCoeff();
      c.J = randomInertia(rng, 100.0, 400.0);
      c.T = T;
      c.cfg.alpha = kt::uniform(rng, 0.2, 1.0 / T);
      const SafetyFilter f = c.filter();
      const BrakeDrift drift = BrakeDrift::make(c.J, c.env);
      AttitudeState x0;
      double h0 = -1.0;
      for (int tries = 0; tries < 100000 && !(h0 >= 0.0 && h0 <= 0.01); ++tries) {
        x0 = {randomRotation(rng), kt::randomInBall(rng, 0.05)};
        h0 = directionalBarrier(c.cones, c.J, c.env, drift, 0.0, x0);
      }
      const SafetyStep s = f.apply(x0, 2.0 * c.env.max_torque_B.cwiseProduct(Vec3::Random()));
      if (s.infeasible) continue;
      ++checked;
      active += s.active;
      const ConeApproach k = coneApproach(c.cones, s.cone, 0.0, x0);
      const Vec3 dirs[4] = {kt::randomUnit(rng), k.n_B, -k.n_B, x0.omega_BN_B.normalized()};
      const Disturbance d = Disturbance::constant(c.env.disturbance_bound * dirs[trial % 4]);
      const RigidBody body = RigidBody::fromInertia(c.J);
      RigidState x{x0.R_NB, x0.omega_BN_B};
      const int n = 200;
      double miss = 0.0;
      for (int j = 1; j <= n; ++j) {
        x = rk4Step(body, x, s.tau_B, d, (j - 1) * T / n, T / n);
        const double h = directionalBarrier(c.cones, c.J, c.env, drift, 0.0, {x.R_NB, x.omega_BN_B});
        miss = std::max(miss, (1.0 - c.cfg.alpha * j * T / n) * h0 - h);
      }
      if (miss > 1e-12) ++missed;
      worst = std::max(worst, miss);
    }
  }
  EXPECT_EQ(missed, 0) << "worst miss " << worst << " rad";
  EXPECT_GT(checked, 2500);
  EXPECT_GT(active, 500);
  kt::report("largest miss of H'(t + s) >= (1 - alpha s) H'(t) [rad]", worst);
}
