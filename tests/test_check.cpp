// The analyses of `keepout check` (campaign/check.hpp) against independent
// oracles: the minimum slew time against a rigid-body integration of the
// bang-bang slew about a principal axis; viability against the barrier's
// sign, the simulator's viable_start and the closed-form stopping angle of a
// body turning straight at a cone; the torque-limit analysis against the
// first step of the simulator; the wheel slew against the start's geometry.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "keepout/campaign/check.hpp"
#include "keepout/random/rng.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct SlewOutcome {
  double angle_rad;      // the rotation reached about the axis [rad]
  double final_rate;     // |omega| at the end [rad/s]
  double peak_momentum;  // max |J omega| [N*m*s]
};

// A rest-to-rest slew of duration T about principal axis k, from physics
// alone: torque +U until the momentum limit H is reached or half the time
// has passed, coast, then -U for as long as the first phase lasted; the
// full rigid body integrated by RK4, with steps that land on the switches.
SlewOutcome bangBangSlew(const Mat3& J, int k, double U, double H, double T) {
  const RigidBody body = RigidBody::fromInertia(J);
  const Vec3 e = Vec3::Unit(k);
  const double t1 = std::min(T / 2.0, H / U);  // J w reaches H after H / U
  RigidState x;
  SlewOutcome out{0.0, 0.0, 0.0};
  double t = 0.0;
  const auto phase = [&](double length, double torque) {
    const int n = 2000;
    for (int i = 0; i < n && length > 0.0; ++i) {
      x = rk4Step(body, x, torque * e, Disturbance::none(), t, length / n);
      t += length / n;
      out.peak_momentum = std::max(out.peak_momentum, (J * x.omega_BN_B).norm());
    }
  };
  phase(t1, U);
  phase(T - 2.0 * t1, 0.0);
  phase(t1, -U);
  out.angle_rad = so3::log(x.R_NB).dot(e);
  out.final_rate = x.omega_BN_B.norm();
  return out;
}

Scenario shortScenario(const std::string& file, std::vector<Override> o = {}) {
  o.push_back({"simulation.duration", "20"});
  return kt::scenario(file, o);
}

}  // namespace

TEST(Check, MinimumSlewTimeIsTheBangBangSlewOfTheRigidBody) {
  const Mat3 J = Vec3(250.0, 400.0, 300.0).asDiagonal();
  const double U = 0.4, theta = 1.2;
  // H large: the slew never coasts; H small: it coasts at H / J_k.
  for (const double H : {1000.0, 20.0}) {
    for (int k = 0; k < 3; ++k) {
      const double T = minRestToRestSlewTime(theta, J(k, k), U, H);
      const SlewOutcome s = bangBangSlew(J, k, U, H, T);
      EXPECT_NEAR(s.angle_rad, theta, 1e-9) << "H " << H << " axis " << k;
      EXPECT_LT(s.final_rate, 1e-12);
      EXPECT_LE(s.peak_momentum, H * (1.0 + 1e-12));
      // A slew 0.1 % shorter, built the same way, falls short of theta.
      EXPECT_LT(bangBangSlew(J, k, U, H, 0.999 * T).angle_rad, theta - 1e-6) << "T is the least time";
    }
  }
  // The branches: without coasting T = 2 sqrt(theta J / U) (energy U theta / 2 at mid-slew).
  EXPECT_DOUBLE_EQ(minRestToRestSlewTime(theta, 400.0, U, 1000.0), 2.0 * std::sqrt(theta * 400.0 / U));
  EXPECT_EQ(minRestToRestSlewTime(0.0, 400.0, U, 20.0), 0.0);
}

// A body turning about its principal z straight at a cone: the boresight +x
// approaches the cone's axis at omega_z, so the barrier charges the whole
// stopping angle, H' = margin - buffer - E / (U_bar - d_bar), and the start
// is viable exactly while the braking distance fits in the margin.
TEST(Check, ViabilityHeadingStraightAtACone) {
  Scenario sc = shortScenario("example1.toml");
  sc.inertia_B = Vec3(250.0, 400.0, 300.0).asDiagonal();
  const double half = 20.0 * kDeg, margin = 15.0 * kDeg;
  sc.cones = kt::conesOn(Vec3::UnitX());
  kt::add(sc.cones, kt::cone(Vec3(std::cos(half + margin), std::sin(half + margin), 0.0), half));
  sc.initial.R_NB = Mat3::Identity();
  sc.actuator.enabled = true;
  sc.actuator.max_torque = Vec3(1.0, 2.0, 1.5);
  sc.disturbance_bound = 0.1;
  sc.safety.buffer_rad = 2.0 * kDeg;
  const double brake = 1.0 - 0.1;                                     // U_bar - d_bar [N*m]
  const double w_edge = std::sqrt(2.0 * brake * (margin - sc.safety.buffer_rad) / 300.0);  // L = delta [rad/s]
  for (const double f : {0.5, 0.99, 1.01, 2.0}) {
    sc.initial.omega_BN_B = Vec3(0.0, 0.0, f * w_edge);
    const ViabilityCheck v = *checkProblem(sc).viability;
    const double E = 0.5 * 300.0 * std::pow(f * w_edge, 2);
    EXPECT_EQ(v.bound, BrakingBound::Bounded);
    EXPECT_NEAR(v.kinetic_energy_J, E, 1e-15 * E);
    EXPECT_NEAR(v.stopping_angle_rad, E / brake, 1e-12);
    EXPECT_NEAR(v.margin_minus_buffer_rad, margin - sc.safety.buffer_rad, 1e-12);
    EXPECT_NEAR(v.barrier_rad, margin - sc.safety.buffer_rad - E / brake, 1e-9) << "f " << f;
    EXPECT_NEAR(v.closing_share, 1.0, 1e-9);
    EXPECT_EQ(v.viable, f < 1.0) << "f " << f;
    EXPECT_EQ(v.viable, viableStart(sc));
    EXPECT_EQ(v.constraint, 0);
  }
  // Turning away from the cone at the same rates: nothing closes on it.
  sc.initial.omega_BN_B = Vec3(0.0, 0.0, -2.0 * w_edge);
  EXPECT_TRUE(checkProblem(sc).viability->viable);
}

TEST(Check, ViabilityIsTheBarriersSignOnRandomStarts) {
  Scenario sc = shortScenario("example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}});
  RunRng rng(5, 0, 0);
  int viable = 0, not_viable = 0;
  for (int n = 0; n < 200; ++n) {
    sc.initial.R_NB = rng.uniformRotation().toRotationMatrix();
    sc.initial.omega_BN_B = 0.05 * Vec3(rng.normal(), rng.normal(), rng.normal());
    const ViabilityCheck v = *checkProblem(sc).viability;
    EXPECT_EQ(v.viable, v.barrier_rad >= 0.0);
    EXPECT_EQ(v.viable, viableStart(sc)) << "the simulator's viable_start is the same number";
    // Braking can only cost: the barrier is at most the margin left after the buffer.
    double smallest = INFINITY;
    for (int i = 0; i < sc.cones.size(); ++i)
      smallest = std::min(smallest, sc.cones.angularMargin(i, sc.initial.R_NB) - sc.safety.buffer_rad);
    EXPECT_LE(v.barrier_rad, smallest + 1e-15);
    EXPECT_GE(v.closing_share, 0.0);
    EXPECT_LE(v.closing_share, 1.0 + 1e-12);
    (v.viable ? viable : not_viable)++;
  }
  EXPECT_GT(viable, 0);
  EXPECT_GT(not_viable, 0) << "the starts must test both signs";
}

TEST(Check, ViabilityWithoutABoundAndWithoutBraking) {
  Scenario sc = shortScenario("example1.toml");
  ASSERT_FALSE(sc.actuator.enabled);
  ViabilityCheck v = *checkProblem(sc).viability;
  EXPECT_EQ(v.bound, BrakingBound::Unbounded);
  EXPECT_EQ(v.barrier_rad, sc.cones.angularMargin(0, sc.initial.R_NB) - sc.safety.buffer_rad);
  EXPECT_TRUE(v.viable);
  EXPECT_EQ(v.stopping_angle_rad, 0.0);
  sc.actuator.enabled = true;
  sc.actuator.max_torque = Vec3::Constant(0.5);
  sc.disturbance_bound = 0.5;  // nothing left to brake with
  v = *checkProblem(sc).viability;
  EXPECT_EQ(v.bound, BrakingBound::None);
  EXPECT_FALSE(v.viable);
  EXPECT_EQ(v.min_max_torque_Nm, 0.5);
  EXPECT_FALSE(viableStart(sc));
  EXPECT_FALSE(checkProblem(shortScenario("example1_unconstrained.toml", {{"keep_out", "[]"}})).viability);
}

TEST(Check, TorqueLimitAgainstTheSimulatorsFirstStep) {
  Scenario sc = shortScenario("example1.toml");
  ASSERT_FALSE(checkProblem(sc).torque_limit) << "no box, no analysis";
  const SimulationResult free = simulate(sc);  // no box: the law's own torques
  sc.actuator.enabled = true;
  sc.actuator.max_torque = Vec3::Constant(1.0);
  const TorqueLimitCheck c = *checkProblem(sc).torque_limit;
  EXPECT_EQ(c.initial_torque_B, free.samples.front().tau) << "the law at t = 0 is the run's first torque";
  EXPECT_TRUE((c.peak_torque_B.array() >= c.initial_torque_B.cwiseAbs().array()).all());
  EXPECT_DOUBLE_EQ(c.peak_torque_B.maxCoeff(), free.summary.peak_torque_Nm);
  EXPECT_TRUE(c.binds);
  EXPECT_DOUBLE_EQ(c.ratio, c.peak_torque_B.maxCoeff());
  sc.actuator.max_torque = 1.01 * c.peak_torque_B;
  const TorqueLimitCheck wide = *checkProblem(sc).torque_limit;
  EXPECT_FALSE(wide.binds);
  EXPECT_NEAR(wide.ratio, 1.0 / 1.01, 1e-12);
}

TEST(Check, WheelSlewFromTheStartsGeometry) {
  Scenario sc = shortScenario("example1_wheels.toml");
  const WheelCheck w = *checkProblem(sc).wheels;
  EXPECT_EQ(w.wheels, 4);
  EXPECT_EQ(w.working, 4);
  EXPECT_GT(w.momentum_need_Nms, 0.0);
  EXPECT_GT(w.torque_need_Nm, 0.0);
  ASSERT_TRUE(w.slew);
  const SlewCheck& s = *w.slew;
  EXPECT_NEAR(s.angle_rad, so3::angle(sc.R_ND0.transpose() * sc.initial.R_NB), 1e-12);
  EXPECT_NEAR(s.axis_B.norm(), 1.0, 1e-15);
  EXPECT_NEAR((sc.initial.R_NB * so3::exp(-s.angle_rad * s.axis_B) - sc.R_ND0).norm(), 0.0, 1e-12)
      << "turning by -theta about e from the start reaches the target";
  EXPECT_DOUBLE_EQ(s.inertia_kgm2, s.axis_B.dot(sc.inertia_B * s.axis_B));
  EXPECT_EQ(s.torque_Nm, s.torque_capacity_Nm - sc.disturbance_bound);
  ASSERT_TRUE(s.min_time_s);
  EXPECT_EQ(*s.min_time_s, minRestToRestSlewTime(s.angle_rad, s.inertia_kgm2, s.torque_Nm, s.momentum_Nms));
  EXPECT_EQ(s.fits, *s.min_time_s <= sc.sim.duration);
  // A disturbance bound above the wheels' torque leaves no guaranteed slew.
  sc.disturbance_bound = s.torque_capacity_Nm + 0.01;
  const SlewCheck none = *checkProblem(sc).wheels->slew;
  EXPECT_FALSE(none.min_time_s);
  EXPECT_FALSE(none.fits);
  // At the target there is no slew to make.
  sc.initial.R_NB = sc.R_ND0;
  EXPECT_FALSE(checkProblem(sc).wheels->slew);
}
