// The simulator's actuator as a component (include/keepout/simulation/
// actuator.hpp): a caller's actuator through SimulationOptions::make_actuator
// (the test-only SlewLimitedActuator, tests/test_actuators.hpp), the
// library's through makeActuator, and their reset(). The environment
// (simulation/environment.hpp) gives the cones at t.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "keepout/simulation/environment.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_actuators.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace actuator_test {

constexpr double kSlewRate = 20.0;  // [N*m/s]: 0.2 N*m per 10 ms period, against example1's 8.5 N*m peak

SimulationOptions withSlewLimit(double rate) {
  SimulationOptions opt;
  opt.make_actuator = [rate](const Problem& p) { return std::make_unique<kt::SlewLimitedActuator>(p, rate); };
  return opt;
}

Mat3 attitudeOf(const TrajectorySample& s) { return kt::quatToMatrix(s.q_NB.w(), s.q_NB.vec()); }

// The fields of two runs that a difference in the actuator would move.
void expectSameRun(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const TrajectorySample &x = a.samples[k], &y = b.samples[k];
    ASSERT_EQ(x.q_NB.coeffs(), y.q_NB.coeffs()) << "sample " << k;
    ASSERT_EQ(x.omega_B, y.omega_B) << "sample " << k;
    ASSERT_EQ(x.tau, y.tau) << "sample " << k;
    ASSERT_EQ(x.tau_cmd, y.tau_cmd) << "sample " << k;
    ASSERT_EQ(x.H_N, y.H_N) << "sample " << k;
    ASSERT_EQ(x.wheel_speed, y.wheel_speed) << "sample " << k;
  }
  EXPECT_EQ(a.summary.steps, b.summary.steps);
  EXPECT_EQ(a.summary.saturated_steps, b.summary.saturated_steps);
  EXPECT_EQ(a.summary.wheel_torque_saturated_steps, b.summary.wheel_torque_saturated_steps);
  EXPECT_EQ(a.summary.filter_active_steps, b.summary.filter_active_steps);
  EXPECT_EQ(a.summary.min_margin_deg, b.summary.min_margin_deg);
  EXPECT_EQ(a.summary.effort_Nms, b.summary.effort_Nms);
  EXPECT_EQ(a.summary.max_wheel_speed_rpm, b.summary.max_wheel_speed_rpm);
  EXPECT_EQ(a.summary.momentum_drift_Nms, b.summary.momentum_drift_Nms);
  EXPECT_EQ(a.summary.warnings, b.summary.warnings);
}

// The applied torque never slews faster than the limit, from zero at t = 0;
// the limit binds on some steps and not on others, and the run counts as
// saturated exactly the steps where the torque missed its command.
TEST(Actuator, ACallersActuatorShapesTheAppliedTorque) {
  const Scenario sc = kt::scenario("example1.toml", {{"simulation.duration", "20"}});
  const SimulationResult r = simulate(sc, withSlewLimit(kSlewRate));
  ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(r.summary.steps + 1));
  const double max_step = kSlewRate * sc.sim.control_period;
  long missed = 0, followed = 0;
  Vec3 prev = Vec3::Zero();
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {  // the last sample's torque is never applied
    const TrajectorySample& s = r.samples[k];
    EXPECT_LE((s.tau - prev).cwiseAbs().maxCoeff(), max_step * (1.0 + 1e-12)) << "t = " << s.t;
    prev = s.tau;
    if (s.tau != s.tau_cmd) ++missed; else ++followed;
  }
  EXPECT_GT(missed, 0) << "the slew limit never bound: the test does not test it";
  EXPECT_GT(followed, 0) << "the torque never caught up with its command";
  EXPECT_EQ(r.summary.saturated_steps, missed);
}

// The plant receives what the actuator gives: one RK4 step of the sampled
// state under the sampled tau (the disturbance evaluated directly) lands on
// the next sample, where the law's command would not.
TEST(Actuator, ThePlantReceivesTheCallersTorque) {
  const Scenario sc = kt::scenario("example1.toml", {{"simulation.duration", "20"}});
  const SimulationResult r = simulate(sc, withSlewLimit(kSlewRate));
  const RigidBody body = RigidBody::fromInertia(sc.inertia_B);
  const double T = sc.sim.control_period;
  int discriminating = 0;
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
    const TrajectorySample &s = r.samples[k], &next = r.samples[k + 1];
    const RigidState x{attitudeOf(s), s.omega_B};
    const RigidState with_tau = rk4Step(body, x, s.tau, sc.disturbance, s.t, T);
    EXPECT_LT((with_tau.omega_BN_B - next.omega_B).norm(), 1e-12) << "t = " << s.t;
    EXPECT_LT(so3::angle(Mat3(with_tau.R_NB.transpose() * attitudeOf(next))), 1e-12) << "t = " << s.t;
    const RigidState with_cmd = rk4Step(body, x, s.tau_cmd, sc.disturbance, s.t, T);
    if ((with_cmd.omega_BN_B - next.omega_B).norm() > 1e-9) ++discriminating;
  }
  EXPECT_GT(discriminating, 0) << "the command and the applied torque never differed";
}

// A caller's factory that returns the library's own actuators runs the
// library's run bit for bit: the interface carries everything the loop uses,
// stored momentum and the wheels' columns included.
TEST(Actuator, TheLibrarysActuatorThroughTheHookIsTheSameRun) {
  SimulationOptions hook;
  hook.make_actuator = [](const Problem& p) { return makeActuator(p); };
  const Scenario cases[] = {
      kt::scenario("example2.toml", {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""},
                                     {"timing.torque_quantum_Nm", "0.001"}, {"simulation.duration", "30"}}),
      kt::scenario("example1_wheels.toml", {{"safety.filter", "\"cbf\""}, {"simulation.duration", "60"}}),
  };
  for (const Scenario& sc : cases) {
    SCOPED_TRACE(sc.name);
    expectSameRun(simulate(sc, hook), simulate(sc));
  }
}

// The box clips per axis and keeps no momentum; the wheels keep G h, from
// their initial speeds.
TEST(Actuator, MakeActuatorBuildsTheProblemsActuator) {
  const Scenario box = kt::scenario("example2.toml", {{"actuator.max_torque", "[1, 2, 3]"}});
  const std::unique_ptr<Actuator> b = makeActuator(box);
  const TorqueQuantiser none{};
  const RigidState x{box.initial.R_NB, box.initial.omega_BN_B};
  const ActuatorOutput out = b->step({Vec3(5.0, -0.5, -7.0), x, none});
  EXPECT_EQ(out.tau_B, Vec3(1.0, -0.5, -3.0));
  EXPECT_EQ(out.tau_hold_B, out.tau_B);
  EXPECT_TRUE(out.clipped);
  EXPECT_FALSE(b->stored().active);

  const Scenario wheels = kt::scenario("example1_wheels.toml");
  const std::unique_ptr<Actuator> w = makeActuator(wheels);
  const WheelArray& G = *wheels.wheels;
  const Vec3 h_B = G.axes() * G.momentum(G.initialSpeed(), wheels.initial.omega_BN_B);
  EXPECT_TRUE(w->stored().active);
  EXPECT_LT((w->stored().h_B - h_B).norm(), 1e-15 * (1.0 + h_B.norm()));
}

// reset() returns an actuator to the run's start: the same inputs after it
// give the same outputs, bit for bit (the wheels' momentum, their
// metrics and columns included).
TEST(Actuator, ResetReturnsToTheStart) {
  const Scenario sc = kt::scenario("example1_wheels.toml", {{"timing.torque_quantum_Nm", "0.0001"}});
  const std::unique_ptr<Actuator> a = makeActuator(sc);
  const TorqueQuantiser q{sc.sensing.torque_quantum};
  kt::Rng rng = kt::makeRng(41);
  std::vector<Vec3> cmd_B;
  std::vector<RigidState> x;
  for (int k = 0; k < 50; ++k) {
    cmd_B.push_back(kt::randomInBall(rng, 0.05));
    x.push_back({kt::randomRotation(rng), kt::randomInBall(rng, 0.05)});
  }
  const auto drive = [&] {
    std::vector<double> trace;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const ActuatorOutput o = a->step({cmd_B[k], x[k], q});
      const StoredMomentum s = a->advance(sc.sim.control_period, x[k]);
      for (const Vec3& v : {o.tau_B, o.tau_hold_B, s.h_B, s.rate_B}) trace.insert(trace.end(), v.data(), v.data() + 3);
    }
    TrajectorySample row;
    a->record(x.back(), row);
    RunSummary sum;
    a->finish(sum);
    trace.insert(trace.end(), row.H_N.data(), row.H_N.data() + 3);
    trace.insert(trace.end(), row.wheel_speed.begin(), row.wheel_speed.end());
    trace.push_back(sum.max_wheel_speed_rpm.value_or(NAN));
    trace.push_back(sum.momentum_drift_Nms.value_or(NAN));
    return trace;
  };
  const StoredMomentum s0 = a->stored();
  const std::vector<double> first = drive();
  ASSERT_NE(a->stored().h_B, s0.h_B) << "the drive left the wheels where they were: reset has nothing to undo";
  a->reset();
  EXPECT_EQ(a->stored().h_B, s0.h_B);
  EXPECT_EQ(drive(), first);
}

// The environment's cones at t are the problem's at t: turning axes where
// ConeSet::atTime puts them, after any order of steps and a reset; fixed
// cones as given.
TEST(Environment, GivesTheConesAtTheLastStep) {
  const Scenario sc = kt::scenario("multi_sensor_orbit.toml");
  ASSERT_TRUE(sc.cones.moving());
  Environment env(sc);
  const auto expectAt = [&](double t) {
    const ConeSet want = sc.cones.atTime(t);
    ASSERT_EQ(env.cones().size(), want.size());
    for (int i = 0; i < want.size(); ++i) {
      EXPECT_EQ(env.cones()[i].axis, want[i].axis) << "cone " << i << " at t = " << t;
      EXPECT_EQ(env.cones()[i].half_angle, want[i].half_angle);
    }
  };
  expectAt(0.0);
  for (const double t : {12.5, 300.0, 0.25}) {
    env.step(t);
    expectAt(t);
  }
  env.reset();
  expectAt(0.0);
  env.step(300.0);
  double turned = 0.0;  // [rad]
  for (int i = 0; i < sc.cones.size(); ++i)
    turned = std::max(turned, angleBetween(env.cones()[i].axis, sc.cones[i].axis));
  EXPECT_GT(turned, 0.1) << "no axis turned: the case does not test the turning";

  const Scenario fixed = kt::scenario("example2.toml");
  Environment still(fixed);
  still.step(100.0);
  for (int i = 0; i < fixed.cones.size(); ++i) EXPECT_EQ(still.cones()[i].axis, fixed.cones[i].axis);
}

}  // namespace actuator_test
