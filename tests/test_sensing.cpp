// What the flight computer sees, in the closed loop (simulation/sensing.hpp;
// docs/sensing.md, E7 to E10): the estimate the law reads, the delay, the
// quantisation, the Sun's blindness, the streams and the loader's keys.
//
// Oracles:
//  * the estimate's consistency in the loop: the attitude NEES of every
//    control instant, over seeded campaign runs, is chi-square with 3
//    degrees of freedom (its mean within the two-sided 95 % bounds);
//  * the delay and the quantisation against their definitions on the
//    trajectory's own rows (the command of step k - d is the torque applied
//    at k; every applied torque is a multiple of the quantum);
//  * blindness against the geometry: a Sun on the tracker's boresight gives
//    no measurement for the whole run, so the blind time is the run's
//    duration and the covariance only grows;
//  * determinism: the same rows on one and two threads, and a replayed run
//    equal to its campaign row;
//  * the constraint itself: with the filter at 1 N m and the goal sensors,
//    no viable start enters a cone.

#include <gtest/gtest.h>

#include <cmath>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/simulator.hpp"

using namespace keepout;

namespace {

const std::string kDir = std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/";

/// The goal sensors of docs/sensing.md: a 5 arcsec tracker at 5 Hz, a
/// 0.01 deg/sqrt(h) gyro at the control rate, and one period of delay.
std::vector<Override> goalSensors(std::vector<Override> more = {}) {
  std::vector<Override> s = {{"estimator.type", "\"mekf\""},
                             {"sensors.star_tracker.noise_cross_arcsec", "5"},
                             {"sensors.star_tracker.rate_hz", "5"},
                             {"sensors.gyro.arw_deg_per_sqrt_h", "0.01"},
                             {"timing.delay_steps", "1"}};
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

std::string sensingErrorOf(const std::string& file, const std::vector<Override>& sets) {
  try {
    loadScenario(kDir + file, sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Sensing, TheEstimateIsConsistentInTheClosedLoop) {
  // 20 runs of Example 1's campaign, 100 s each, with a 10 Hz gyro on two
  // RK4 steps per period (the interval bookkeeping of the loop), sampled
  // every 5 s: 20 x 20 = 400 NEES values, about independent (the error's
  // memory is a few tracker periods, 1 s).
  const Scenario sc = loadScenario(kDir + "example1.toml",
                                   goalSensors({{"simulation.duration", "100"},
                                                {"simulation.substeps", "2"},
                                                {"sensors.gyro.rate_hz", "200"},
                                                {"simulation.output_every", "500"}}));
  double sum = 0.0;
  int n = 0;
  for (long k = 0; k < 20; ++k) {
    const SimulationResult r = simulate(disperse(sc, sc.montecarlo, 7, k));
    ASSERT_EQ(r.summary.status, DomainStatus::Ok);
    for (const TrajectorySample& s : r.samples) {
      if (s.t < 5.0) continue;  // the first tracker updates converge from the initial 0.1 deg
      ASSERT_TRUE(std::isfinite(s.est_nees));
      sum += s.est_nees;
      ++n;
    }
  }
  ASSERT_EQ(n, 20 * 20);
  // Two-sided 95 % bounds of the mean of n chi-square(3) values: chi2(3n) / n
  // by Wilson and Hilferty, z = 1.96.
  const double k = 3.0 * n, c = 2.0 / (9.0 * k);
  const double lo = k * std::pow(1.0 - c - 1.96 * std::sqrt(c), 3) / n;
  const double hi = k * std::pow(1.0 - c + 1.96 * std::sqrt(c), 3) / n;
  const double mean = sum / n;
  std::printf("[ accuracy ] closed-loop mean attitude NEES %.3f (95 %% bounds %.3f .. %.3f)\n", mean, lo, hi);
  EXPECT_GT(mean, lo);
  EXPECT_LT(mean, hi);
}

TEST(Sensing, TheDelayAppliesTheCommandOfDStepsBefore) {
  const Scenario sc =
      loadScenario(kDir + "example1.toml", goalSensors({{"timing.delay_steps", "3"}, {"simulation.duration", "5"}}));
  const SimulationResult r = simulate(sc);
  ASSERT_EQ(r.samples.size(), 501u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.samples[k].tau, Vec3::Zero()) << "step " << k;
  for (std::size_t k = 3; k < r.samples.size(); ++k)
    ASSERT_EQ(r.samples[k].tau, r.samples[k - 3].tau_cmd) << "step " << k;  // no box: applied = commanded, bit for bit
}

TEST(Sensing, TheQuantisedTorqueIsAMultipleOfTheQuantumNearestTheCommand) {
  const double q = 0.01;  // [N m]
  const Scenario sc = loadScenario(
      kDir + "example1.toml", {{"timing.torque_quantum_Nm", "0.01"}, {"simulation.duration", "20"}});
  const SimulationResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, DomainStatus::Ok);
  for (const TrajectorySample& s : r.samples)
    for (int i = 0; i < 3; ++i) {
      const double m = s.tau[i] / q;
      ASSERT_NEAR(m, std::round(m), 1e-9) << "t = " << s.t;
      ASSERT_LE(std::abs(s.tau[i] - s.tau_cmd[i]), 0.5 * q + 1e-12) << "t = " << s.t;
    }
}

TEST(Sensing, WithTheSunOnItsBoresightTheTrackerIsBlindForTheWholeRun) {
  // Example 1's tracker is its boresight x_b, which starts 60 deg from the
  // inertial x axis and ends on it: a 90 deg exclusion about x covers it.
  const Scenario sc = loadScenario(kDir + "example1.toml",
                                   goalSensors({{"sensors.star_tracker.sun_exclusion_deg", "90"},
                                                {"sensors.star_tracker.sun_direction", "[1, 0, 0]"},
                                                {"simulation.duration", "50"}}));
  const SimulationResult r = simulate(sc);
  ASSERT_EQ(r.summary.status, DomainStatus::Ok);
  EXPECT_NEAR(*r.summary.tracker_blind_s, 50.0, 1e-9);  // 250 epochs of 0.2 s, summed
  double prev = 0.0;
  for (const TrajectorySample& s : r.samples) {
    ASSERT_FALSE(s.tracker_valid) << "t = " << s.t;
    ASSERT_GE(s.est_3sigma_deg, prev) << "t = " << s.t;  // nothing shrinks the covariance
    prev = s.est_3sigma_deg;
  }
  // The estimate drifts by the initial error plus the integrated bias (1 deg/h
  // for 50 s, 0.014 deg), and stays inside what its covariance says.
  EXPECT_LT(r.samples.back().est_err_deg, r.samples.back().est_3sigma_deg);
  // Not blind: a Sun away from every attitude of the run.
  const Scenario seen = loadScenario(kDir + "example1.toml",
                                     goalSensors({{"sensors.star_tracker.sun_exclusion_deg", "30"},
                                                  {"sensors.star_tracker.sun_direction", "[-1, 0, 0]"},
                                                  {"simulation.duration", "50"}}));
  EXPECT_EQ(*simulate(seen).summary.tracker_blind_s, 0.0);
}

TEST(Sensing, TheStreamsDependOnlyOnTheSeedAndTheRun) {
  const Scenario sc = loadScenario(kDir + "example1.toml", goalSensors({{"simulation.duration", "20"}}));
  const std::vector<McRow> one = runMonteCarlo(sc, sc.montecarlo, 5, 0, 8, 1);
  const std::vector<McRow> two = runMonteCarlo(sc, sc.montecarlo, 5, 0, 8, 2);
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_TRUE(one[i].est_err_rms_deg && two[i].est_err_rms_deg);
    EXPECT_EQ(*one[i].est_err_rms_deg, *two[i].est_err_rms_deg) << "run " << i;
    EXPECT_EQ(one[i].final_err_angle_deg, two[i].final_err_angle_deg) << "run " << i;
  }
  // Run 5 again, on its own: the row's numbers.
  const RunSummary replay = simulate(disperse(sc, sc.montecarlo, 5, 5)).summary;
  EXPECT_EQ(*replay.est_err_max_deg, *one[5].est_err_max_deg);
  EXPECT_EQ(replay.chattering_Nm_per_s, one[5].chattering_Nm_per_s);
  // Different runs draw different noise.
  EXPECT_NE(*one[4].est_err_max_deg, *one[5].est_err_max_deg);
}

TEST(Sensing, TheFilterKeepsEveryViableStartOutOfTheConesWithTheGoalSensors) {
  // The sensing issue's combined goal at a test's size: Example 2's three
  // cones, 1 N m, the small disturbance, the filter reading the estimate.
  const Scenario sc = loadScenario(
      kDir + "example2.toml",
      goalSensors({{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""},
                   {"disturbance.model", "\"sinusoid\""}, {"disturbance.amplitude", "[0.05, 0.05, 0.05]"},
                   {"disturbance.frequency", "[0.6283185307179586, 0.3141592653589793, 0.15707963267948966]"},
                   {"disturbance.phase", "[0, 1.5707963267948966, 0]"}, {"disturbance.bound", "0.1"},
                   {"montecarlo.initial_attitude", "\"uniform\""}, {"montecarlo.min_initial_margin_deg", "2"},
                   {"simulation.duration", "150"}}));
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 40, 2);
  int viable = 0;
  for (const McRow& r : rows) {
    ASSERT_NE(r.status, McOutcome::Error) << "run " << r.run << ": " << r.detail;
    if (!r.viable_start) continue;
    ++viable;
    EXPECT_FALSE(r.violated) << "run " << r.run << " min margin " << *r.min_margin_deg << " deg";
  }
  EXPECT_GE(viable, 35);
}

TEST(Sensing, TheLoaderRefusesWhatTheLoopCannotRun) {
  struct Case { std::vector<Override> sets; const char* key; const char* says; };
  const Case cases[] = {
      {goalSensors({{"sensors.star_tracker.rate_hz", "3"}}), "sensors.star_tracker.rate_hz = 3",
       "must be a positive integer"},
      {goalSensors({{"sensors.star_tracker.rate_hz", "200"}}), "sensors.star_tracker.rate_hz = 200",
       "at most 100 Hz"},
      {goalSensors({{"sensors.gyro.rate_hz", "200"}}), "sensors.gyro.rate_hz = 200", "divides simulation.substeps = 1"},
      {goalSensors({{"sensors.gyro.rate_hz", "150"}}), "sensors.gyro.rate_hz = 150", "positive integer"},
      {goalSensors({{"sensors.star_tracker.sun_exclusion_deg", "30"}}), "sensors.star_tracker.sun_direction",
       "name a [[keep_out]] table `sun`"},
      {goalSensors({{"sensors.star_tracker.sensor", "\"camera\""}}), "sensors.star_tracker.sensor = \"camera\"",
       "the sensors are: boresight"},
      {goalSensors({{"sensors.star_tracker.noise_about_arcsec", "0"}}), "sensors.star_tracker.noise_about_arcsec = 0",
       "> 0"},
      {{{"timing.delay_steps", "65"}}, "timing.delay_steps = 65", "in [0, 64]"},
      {{{"estimator.type", "\"ukf\""}}, "estimator.type = \"ukf\"", "truth"},
  };
  for (const Case& c : cases) {
    const std::string e = sensingErrorOf("example1.toml", c.sets);
    EXPECT_NE(e.find(c.key), std::string::npos) << e;
    EXPECT_NE(e.find(c.says), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // The Sun from the keep-out named sun: multi_sensor.toml has one.
  const Scenario ms = loadScenario(kDir + "multi_sensor.toml",
                                   goalSensors({{"sensors.star_tracker.sun_exclusion_deg", "30"}}));
  EXPECT_GT(ms.sensing.tracker.sun_exclusion, 0.0);
  // Sensors with the truth estimator are read by nobody: a warning says so.
  const Scenario t = loadScenario(kDir + "example1.toml", {{"sensors.gyro.arw_deg_per_sqrt_h", "0.1"}});
  bool warned = false;
  for (const std::string& w : t.warnings) warned = warned || w.find("[sensors] is read only") != std::string::npos;
  EXPECT_TRUE(warned);
}
