// Reaction wheels (docs/actuators.md) and the gravity gradient: proved by
// oracles, not by re-reading the code.
//  * Allocation: the body torque -G u - omega x G h, formed here, against the
//    command; the largest scale against an independent bisection.
//  * Conservation: H_N = R (J omega + G h) with no external torque; the
//    kinetic energy's rate (a central difference along the integrator)
//    against the motor power plus the friction loss.
//  * Limits: the runs' own outputs against the limits.
//  * Cross-check: wheels far larger than needed against the ideal actuator.
//  * Gravity gradient: the closed form on a principal axis.

#include <numbers>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/scenario.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

namespace {

using namespace keepout;

using kt::scenarioPath;

WheelSpec spec(const Vec3& axis, double Js = 0.08, double torque = 0.2, double speed = 628.0) {
  WheelSpec s;
  s.axis_B = axis.normalized();
  s.spin_inertia = Js;
  s.max_torque = torque;
  s.max_speed = speed;
  return s;
}

std::vector<WheelSpec> pyramid(double cant) {
  std::vector<WheelSpec> w;
  for (int i = 0; i < 4; ++i)
    w.push_back(spec(Vec3(std::sin(cant) * std::cos(i * std::numbers::pi / 2), std::sin(cant) * std::sin(i * std::numbers::pi / 2), std::cos(cant))));
  return w;
}

/// The layouts of the tests: orthogonal, two pyramids, six random axes, and
/// every pyramid with one wheel failed.
std::vector<std::pair<std::string, WheelArray>> layouts() {
  std::vector<std::pair<std::string, WheelArray>> out;
  out.emplace_back("orthogonal3", WheelArray::make({spec(Vec3::UnitX()), spec(Vec3::UnitY()), spec(Vec3::UnitZ())}));
  out.emplace_back("pyramid4 54.7", WheelArray::make(pyramid(std::acos(1.0 / std::sqrt(3.0)))));
  out.emplace_back("pyramid4 30", WheelArray::make(pyramid(std::numbers::pi / 6)));
  kt::Rng rng = kt::makeRng(101);
  std::vector<WheelSpec> six;
  for (int i = 0; i < 6; ++i) six.push_back(spec(kt::randomUnit(rng)));
  out.emplace_back("custom6", WheelArray::make(six));
  for (int f = 0; f < 4; ++f) {
    std::vector<WheelSpec> p = pyramid(std::acos(1.0 / std::sqrt(3.0)));
    p[static_cast<std::size_t>(f)].failed = true;
    out.emplace_back("pyramid4 failed " + std::to_string(f + 1), WheelArray::make(p));
  }
  return out;
}

struct Instant {
  Vec3 omega, tau;
  WheelVec h, Omega, f;
};

/// Body rates up to 0.005 rad/s and wheel speeds up to a tenth of the
/// limit: the gyroscopic term |omega x G h| stays below 0.05 N m.
Instant randomInstant(kt::Rng& rng, const WheelArray& w, double tau_scale) {
  Instant x;
  x.omega = kt::randomInBall(rng, 0.005);
  x.tau = kt::randomInBall(rng, tau_scale);
  x.Omega = WheelVec(w.size());
  for (int i = 0; i < w.size(); ++i) x.Omega[i] = kt::uniform(rng, -0.1, 0.1) * w.wheel(i).max_speed;
  x.h = w.momentum(x.Omega, x.omega);
  x.f = WheelVec::Zero(w.size());
  return x;
}

TEST(Wheels, AllocationDeliversTheCommandInEveryLayout) {
  kt::Rng rng = kt::makeRng(102);
  double worst = 0.0;
  for (const auto& [name, w] : layouts()) {
    for (int k = 0; k < 200; ++k) {
      const Instant x = randomInstant(rng, w, 0.02);  // well inside 0.2 N m wheels, gyroscopic term included
      const WheelCommand c = allocateWheels(w, x.tau, x.omega, x.h, x.Omega, x.f, 0.01);
      ASSERT_EQ(c.scale, 1.0) << name;
      const Vec3 body = -(w.axes() * c.u) - x.omega.cross(w.axes() * x.h);  // (W1), formed here
      const double err = (body - x.tau).norm();
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-12) << name << " draw " << k;
      for (int i = 0; i < w.size(); ++i) {
        if (w.wheel(i).failed) {
          EXPECT_EQ(c.u[i], 0.0) << name;
        }
      }
    }
  }
  kt::report("allocation: |body torque - command| within limits [N m]", worst);
}

/// The largest s with a feasible z, by bisection on s of the per-wheel z
/// intervals (independent of the allocation's pairwise enumeration).
double largestScale(const WheelArray& w, const WheelVec& c, const WheelVec& g, const WheelVec& lo, const WheelVec& hi) {
  const bool redundant = w.workingCount() == 4;
  const auto feasible = [&](double s) {
    double zl = -1e300, zu = 1e300;
    for (int i = 0; i < w.size(); ++i) {
      if (w.wheel(i).failed) continue;
      const double n = redundant ? w.nullVector()[i] : 0.0;
      const double a = lo[i] - g[i] - s * c[i], b = hi[i] - g[i] - s * c[i];
      if (std::abs(n) <= 1e-12) {
        if (a > 1e-15 || b < -1e-15) return false;
        continue;
      }
      zl = std::max(zl, std::min(a / n, b / n));
      zu = std::min(zu, std::max(a / n, b / n));
    }
    return zl <= zu + 1e-15;
  };
  // The feasible s form an interval: find its top from a grid point inside.
  if (feasible(1.0)) return 1.0;
  double a = -1.0;
  for (int k = 1; k <= 10000 && a < 0.0; ++k)
    if (feasible(1.0 - k * 1e-4)) a = 1.0 - k * 1e-4;
  if (a < 0.0) return -1.0;
  double b = a + 1e-4;
  for (int it = 0; it < 200; ++it) (feasible(0.5 * (a + b)) ? a : b) = 0.5 * (a + b);
  return a;
}

TEST(Wheels, LimitedAllocationKeepsTheDirectionAtTheLargestScale) {
  kt::Rng rng = kt::makeRng(103);
  const double T = 0.01;
  int limited = 0;
  for (const auto& [name, w] : layouts()) {
    for (int k = 0; k < 300; ++k) {
      Instant x = randomInstant(rng, w, 1.0);  // up to 5x a wheel's torque
      // Some wheels near their speed limit, so the speed cut binds too.
      for (int i = 0; i < w.size(); ++i)
        if (k % 3 == 0 && i % 2 == 0) x.Omega[i] = 0.9999 * w.wheel(i).max_speed;
      x.h = w.momentum(x.Omega, x.omega);
      const WheelCommand cmd = allocateWheels(w, x.tau, x.omega, x.h, x.Omega, x.f, T);
      WheelVec lo(w.size()), hi(w.size());
      for (int i = 0; i < w.size(); ++i) {
        w.motorInterval(i, x.Omega[i], x.f[i], T, lo[i], hi[i]);
        EXPECT_GE(cmd.u[i], lo[i]) << name;
        EXPECT_LE(cmd.u[i], hi[i]) << name;
      }
      const WheelVec c = -(w.pinv() * x.tau), g = -(w.pinv() * x.omega.cross(w.axes() * x.h));
      const double s_star = largestScale(w, c, g, lo, hi);
      if (s_star < 0.0) {
        EXPECT_FALSE(cmd.compensated) << name;
        continue;
      }
      ASSERT_TRUE(cmd.compensated) << name << " draw " << k;
      limited += cmd.scale < 1.0;
      EXPECT_NEAR(cmd.scale, s_star, 1e-9) << name << " draw " << k;
      const Vec3 body = -(w.axes() * cmd.u) - x.omega.cross(w.axes() * x.h);
      EXPECT_LE((body - cmd.scale * x.tau).norm(), 1e-11) << name << ": the direction is kept";
    }
  }
  EXPECT_GT(limited, 500) << "the draws must exercise the limits";
}

TEST(Wheels, LimitChainFollowsBasilisksOrder) {
  WheelSpec s = spec(Vec3::UnitX(), 0.08, 0.2, 600.0);
  s.min_torque = 0.01;
  s.max_power = 10.0;  // 10 W at 100 rad/s is 0.1 N m
  const WheelArray limited = WheelArray::make({s, spec(Vec3::UnitY()), spec(Vec3::UnitZ())});
  const WheelArray plain = WheelArray::make({spec(Vec3::UnitX(), 0.08, 0.2, 600.0), spec(Vec3::UnitY()), spec(Vec3::UnitZ())});
  const auto one = [](const WheelArray& w, double u, double Om) {
    WheelVec uc = WheelVec::Zero(3), Omv = WheelVec::Zero(3), f = WheelVec::Zero(3);
    uc[0] = u;
    Omv[0] = Om;
    return w.limit(uc, Omv, f, 0.01, nullptr)[0];
  };
  EXPECT_EQ(one(limited, 0.5, 0.0), 0.2) << "1. the torque limit";
  EXPECT_EQ(one(limited, -0.005, 0.0), 0.0) << "2. the dead band";
  EXPECT_DOUBLE_EQ(one(limited, 0.2, 100.0), 0.1) << "3. the power limit";
  EXPECT_NEAR(one(plain, 0.2, 599.99), 0.08 * 0.01 / 0.01, 1e-12) << "4. the speed cut: just reaches 600 rad/s";
  EXPECT_EQ(one(plain, 0.05, 600.0), 0.0) << "at the limit, no torque that speeds it up";
  EXPECT_DOUBLE_EQ(one(plain, -0.05, 600.0), -0.05) << "... and any that slows it down";
  EXPECT_NEAR(one(plain, 0.0, 600.001), -0.08 * 0.001 / 0.01, 1e-12) << "past the limit, it brakes back";
}

double kineticEnergy(const RigidBody& body, const WheelArray& w, const Vec3& omega, const WheelVec& h) {
  double e = body.energy(omega);
  for (int i = 0; i < w.size(); ++i) e += 0.5 * h[i] * h[i] / w.wheel(i).spin_inertia;
  return e;
}

TEST(Wheels, EnergyRateIsMotorPowerPlusFrictionLoss) {
  kt::Rng rng = kt::makeRng(104);
  const RigidBody body = RigidBody::fromInertia((Mat3() << 250, 3, -2, 3, 400, 5, -2, 5, 300).finished());
  std::vector<WheelSpec> p = pyramid(0.9);
  for (WheelSpec& s : p) {
    s.coulomb = 5e-4;
    s.viscous = 1e-5;
  }
  const WheelArray w = WheelArray::make(p);
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    const Instant x = randomInstant(rng, w, 0.0);
    WheelVec u(4);
    for (int i = 0; i < 4; ++i) u[i] = kt::uniform(rng, -0.2, 0.2);
    const WheelVec a = u + w.friction(x.Omega, 0.01);
    // d/dt of the kinetic energy, by a central difference along (W1) with a held.
    const double dt = 1e-3;
    const auto energyAt = [&](double s) {
      const StoredMomentum sm{w.axes() * x.h, w.axes() * a, true};
      const RigidState y = rk4Step(body, RigidState{Mat3::Identity(), x.omega}, -(w.axes() * a), Disturbance::none(),
                                   0.0, s, sm);
      return kineticEnergy(body, w, y.omega_BN_B, x.h + s * a);
    };
    const double rate = (energyAt(dt) - energyAt(-dt)) / (2 * dt);
    double motor = 0.0, friction = 0.0;
    for (int i = 0; i < 4; ++i) {
      motor += x.Omega[i] * u[i];
      friction += x.Omega[i] * (a[i] - u[i]);
    }
    EXPECT_LE(friction, 0.0) << "friction only dissipates";
    const double err = std::abs(rate - (motor + friction)) / (std::abs(motor) + std::abs(friction));
    worst = std::max(worst, err);
    EXPECT_LE(err, 1e-7) << "draw " << k;
  }
  kt::report("energy rate vs motor power + friction loss (relative)", worst);
}

/// A scenario file with overrides.
Scenario load(const char* f, const std::vector<Override>& o = {}) { return loadScenario(scenarioPath(f), o); }

std::vector<Override> noDisturbance() { return {{"disturbance", "{model = \"none\"}"}}; }

TEST(Wheels, ConserveInertialMomentumWithoutExternalTorque) {
  for (const char* f : {"example1_wheels.toml", "smallsat_sun.toml"}) {
    std::vector<Override> o = noDisturbance();
    o.push_back({"actuator.wheels.viscous", "1e-7"});
    o.push_back({"actuator.wheels.coulomb", "1e-6"});
    const Scenario sc = load(f, o);
    const SimulationResult r = simulate(sc);
    ASSERT_TRUE(r.summary.momentum_drift_Nms.has_value());
    // Relative to the momentum in play: H_N(0), or the body's largest
    // momentum when H_N(0) = 0 (smallsat_sun starts at rest).
    double scale = r.samples.front().H_N.norm();
    for (const TrajectorySample& s : r.samples) scale = std::max(scale, (sc.inertia_B * s.omega_B).norm());
    const double rel = *r.summary.momentum_drift_Nms / scale;
    kt::report((std::string("momentum drift / |H_N(0)|: ") + f).c_str(), rel);
    EXPECT_LE(rel, 1e-10) << f;
    EXPECT_GT(r.summary.steps, 1000) << f;
  }
}

TEST(Wheels, SpeedAndTorqueLimitsHoldOverARun) {
  // Orthogonal wheels started at 99.9 % of their speed limit, no friction.
  const std::vector<Override> o = {{"actuator.wheels", "{layout = \"orthogonal3\", spin_inertia = 0.0796, "
                                                       "max_torque = 0.2, max_speed_rpm = 6000, initial_speed_rpm = 5994}"},
                                   {"initial.omega", "[0, 0, 0]"},
                                   {"controller.law", "\"geometric-pd\""},
                                   {"simulation.duration", "200"}};
  const SimulationResult r = simulate(load("example1_wheels.toml", o));
  EXPECT_GT(r.summary.wheel_speed_saturated_steps, 0) << "the test must reach the speed limit";
  EXPECT_GT(r.summary.wheel_torque_saturated_steps, 0) << "... and the torque limit";
  // Between control instants the body's turning about a spin axis moves a
  // wheel's relative speed by |g . d omega| (docs/actuators.md, "Limits"):
  // far below 1e-6 of the limit.
  EXPECT_LE(*r.summary.max_wheel_speed_rpm, 6000.0 * (1.0 + 1e-6));
  for (const TrajectorySample& s : r.samples)
    for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(s.wheel_torque[static_cast<std::size_t>(i)]), 0.2) << s.t;
  kt::report("peak wheel speed / limit - 1 (started at 99.9 %)", *r.summary.max_wheel_speed_rpm / 6000.0 - 1.0);
}

TEST(Wheels, AFailedWheelCoastsUnderFrictionAndThePyramidKeepsControl) {
  const std::vector<Override> o = {{"disturbance", "{model = \"none\"}"},
                                   {"actuator.wheels.failed", "[2]"},
                                   {"actuator.wheels.initial_speed_rpm", "300"},
                                   {"actuator.wheels.viscous", "1e-5"},
                                   {"controller.law", "\"geometric-pd\""},
                                   {"keep_out", "[]"}};
  const Scenario sc = load("example1_wheels.toml", o);
  const SimulationResult r = simulate(sc);
  ASSERT_TRUE(r.summary.settle_time_s.has_value()) << "three working wheels still control every axis";
  const WheelSpec& s = sc.wheels->wheel(1);
  for (const TrajectorySample& x : r.samples) {
    const double Om = x.wheel_speed[1];
    if (std::abs(Om) < 1.0) continue;
    const double friction = -std::copysign(s.viscous * std::abs(Om) + s.coulomb, Om);
    ASSERT_NEAR(x.wheel_torque[1], friction, 1e-15) << "t = " << x.t;
  }
  EXPECT_LT(std::abs(r.samples.back().wheel_speed[1]), std::abs(r.samples.front().wheel_speed[1]));
}

TEST(Wheels, LargeWheelsReproduceTheIdealActuator) {
  const std::vector<Override> big = {{"actuator.wheels.max_torque", "1000"}, {"actuator.wheels.max_speed_rpm", "1e7"},
                                     {"actuator.wheels.coulomb", "0"}};
  const SimulationResult wheels = simulate(load("example1_wheels.toml", big));
  const SimulationResult ideal = simulate(load("example1_wheels.toml", {{"actuator", "{type = \"ideal\"}"}}));
  ASSERT_TRUE(wheels.summary.settle_time_s && ideal.summary.settle_time_s);
  EXPECT_EQ(wheels.summary.wheel_torque_saturated_steps + wheels.summary.wheel_speed_saturated_steps, 0);
  EXPECT_NEAR(*wheels.summary.min_margin_deg, *ideal.summary.min_margin_deg, 0.01);
  EXPECT_NEAR(*wheels.summary.settle_time_s, *ideal.summary.settle_time_s, 1.0);
  kt::report("large wheels vs ideal: |min margin difference| [deg]",
             std::abs(*wheels.summary.min_margin_deg - *ideal.summary.min_margin_deg));
  kt::report("large wheels vs ideal: |settle time difference| [s]",
             std::abs(*wheels.summary.settle_time_s - *ideal.summary.settle_time_s));
}

std::string wheelLoadError(const std::vector<Override>& o) {
  try {
    load("example1_wheels.toml", o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Wheels, BadWheelInputNamesTheKey) {
  const auto expectKey = [](const std::vector<Override>& o, const std::string& key, const std::string& words) {
    const std::string e = wheelLoadError(o);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(words), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
  };
  expectKey({{"actuator.wheels.layout", "\"hexagon\""}}, "actuator.wheels.layout", "orthogonal3, pyramid4, custom");
  expectKey({{"actuator.wheels.spin_inertia", "0"}}, "actuator.wheels.spin_inertia", "> 0");
  expectKey({{"actuator.wheels.max_torque", "-1"}}, "actuator.wheels.max_torque", "> 0");
  expectKey({{"actuator.wheels.max_speed_rpm", "0"}}, "actuator.wheels.max_speed_rpm", "> 0");
  expectKey({{"actuator.wheels.failed", "[5]"}}, "actuator.wheels.failed", "does not exist");
  expectKey({{"actuator.wheels.failed", "[0]"}}, "actuator.wheels.failed", "in [1, 8]");
  expectKey({{"actuator.wheels.failed", "[1, 1]"}}, "actuator.wheels.failed", "twice");
  expectKey({{"actuator.wheels.failed", "[1, 3]"}}, "actuator.wheels.failed", "do not span");
  expectKey({{"actuator.wheels.initial_speed_rpm", "7000"}}, "actuator.wheels.initial_speed_rpm", "max_speed_rpm");
  expectKey({{"actuator.wheels.spin_inertia", "300"}}, "actuator.wheels.spin_inertia", "positive-definite");
  expectKey({{"actuator.max_torque", "[1, 1, 1]"}}, "actuator.max_torque", "not used with type = \"wheels\"");
  expectKey({{"actuator.wheels", "{layout = \"custom\", spin_inertia = 0.1, max_torque = 0.2, max_speed_rpm = 6000, "
                                 "wheel = [{axis = [1, 0, 0]}, {axis = [0, 1, 0]}, {axis = [1, 1, 0]}]}"}},
            "actuator.wheels.layout", "do not span");
}

TEST(GravityGradient, ClosedFormOnAPrincipalPlaneAndItsBound) {
  GravityGradient g;
  g.mean_motion = 0.0011;
  g.nadir0_N = Vec3::UnitX();
  g.orbit_normal_N = Vec3::UnitZ();
  g.inertia_B = Vec3(250, 400, 300).asDiagonal();
  const double n2 = g.mean_motion * g.mean_motion;
  for (const double th : {0.1, 0.5, std::numbers::pi / 4, 1.2}) {
    // Body turned by th about y: the nadir lies in the body x-z plane.
    const Mat3 R = kt::quatToMatrix(std::cos(th / 2), Vec3(0, std::sin(th / 2), 0));
    const Vec3 r = R.transpose() * Vec3::UnitX();
    const Vec3 tau = g.torqueB(0.0, R);
    EXPECT_NEAR(tau.y(), 3 * n2 * (250 - 300) * r.x() * r.z(), 1e-18);
    EXPECT_NEAR(tau.x(), 0.0, 1e-18);
    EXPECT_NEAR(tau.z(), 0.0, 1e-18);
  }
  // The bound 3 n^2 (I_max - I_min) / 2, reached at 45 deg in the x-y plane.
  EXPECT_DOUBLE_EQ(g.bound(), 1.5 * n2 * 150.0);
  const Mat3 R45 = kt::quatToMatrix(std::cos(std::numbers::pi / 8), Vec3(0, 0, std::sin(std::numbers::pi / 8)));
  EXPECT_NEAR(g.torqueB(0.0, R45).norm(), g.bound(), 1e-15);
  kt::Rng rng = kt::makeRng(105);
  for (int k = 0; k < 200; ++k) EXPECT_LE(g.torqueB(kt::uniform(rng, 0, 1e4), kt::randomRotation(rng)).norm(), g.bound() * (1 + 1e-12));
  // A quarter orbit turns the nadir to o x r(0).
  EXPECT_LE((g.nadirN(std::numbers::pi / 2 / g.mean_motion) - Vec3::UnitY()).norm(), 1e-15);
  // It adds to the time model.
  Disturbance d = Disturbance::sinusoid(Vec3(0.1, 0.2, 0.3), Vec3(1, 2, 3), Vec3::Zero());
  d.gravity_gradient = g;
  EXPECT_EQ(d.at(0.7, R45), Vec3(d.at(0.7) + g.torqueB(0.7, R45)));
  EXPECT_DOUBLE_EQ(d.amplitudeBound(), Vec3(0.1, 0.2, 0.3).norm() + g.bound());
}

}  // namespace
