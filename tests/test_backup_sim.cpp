// The backup-set filter in the simulator (docs/safety.md, S10, "The filter
// in the simulator"): runs of leo_star_tracker.toml judged by the
// constraint itself against the sky evaluated directly, the start's
// verdict against what the run does (a start the backup cannot save, one
// that no torque can save), the harbours against the direct sky, the
// margins' rate bounds against finite differences, and a share of the
// campaign goal of docs/sky.md.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "keepout/campaign/check.hpp"
#include "keepout/campaign/dispersion.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/simulation/backup.hpp"
#include "keepout/simulation/simulator.hpp"
#include "keepout/sky/constants.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

namespace {

using namespace keepout;

constexpr double kSimDeg = std::numbers::pi / 180.0;

double directAngle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// Constraint i's angular margin at boresight b and time t, from the sky
/// evaluated directly (ERFA and the analytic orbit, no interpolation): the
/// stated half-angle, the Earth's plus asin(R_E / |r|). Every cone of
/// leo_star_tracker.toml is a keep-out bound to a body.
double directMargin(const Problem& p, int i, const Vec3& b_N, double t) {
  const sky::SkyState s = *p.sky->exact(t);
  const BodyBinding& bb = p.cone_bodies[static_cast<std::size_t>(i)];
  double theta = bb.half_angle_rad;
  if (bb.body == sky::Body::Earth) theta += std::asin(sky::kEarthRadius / p.sky->orbit()->at(t).r_N_km.norm());
  return directAngle(b_N, s.body(bb.body).u_N) - theta;
}

/// The smallest direct margin over a run's kept samples [rad].
double worstDirectMargin(const Problem& p, const SimulationResult& r) {
  double worst = std::numeric_limits<double>::infinity();
  for (const TrajectorySample& x : r.samples)
    for (int i = 0; i < p.cones.size(); ++i) worst = std::min(worst, directMargin(p, i, x.b_N, x.t));
  return worst;
}

// The cone-blind geometric PD slews straight through the Sun's cone, and
// the wheels (20 mN m each) cannot stop it in time: without the filter the
// run enters the cones; with it, every moving cone is kept at every sample
// (the constraint itself, against the direct sky) and the run settles.
TEST(BackupSim, ACrossingSlewKeepsEveryMovingConeOnlyWithTheFilter) {
  const std::vector<Override> blind = {{"controller.law", "\"geometric-pd\""}, {"controller.geometric-pd.kR", "0.05"}};
  std::vector<Override> on = blind;
  on.push_back({"safety.filter", "\"cbf\""});
  const Scenario with = kt::scenario("leo_star_tracker.toml", on);
  const Scenario without = kt::scenario("leo_star_tracker.toml", blind);
  ASSERT_TRUE(with.backup.has_value());
  ASSERT_GE(with.backup->n_harbours, 1);
  const SimulationResult a = simulate(with), b = simulate(without);
  const double kept = worstDirectMargin(with, a), entered = worstDirectMargin(without, b);
  kt::report("leo geometric-pd with the backup filter: smallest direct margin [deg]", kept / kSimDeg);
  kt::report("... without the filter [deg]", entered / kSimDeg);
  EXPECT_TRUE(a.summary.viable_start);
  EXPECT_FALSE(a.summary.violated);
  EXPECT_GT(kept, 0.0);
  EXPECT_TRUE(a.summary.settle_time_s.has_value()) << "the filter must not hold the slew at an edge for good";
  EXPECT_GT(a.summary.filter_active_steps, 0);
  EXPECT_TRUE(b.summary.violated) << "the test must be able to fail: the blind law enters a cone";
  EXPECT_LT(entered, -1.0 * kSimDeg);
  // Determinism: the same problem gives the same bits.
  const SimulationResult again = simulate(with);
  ASSERT_EQ(again.samples.size(), a.samples.size());
  EXPECT_EQ(again.samples.back().q_NB.coeffs(), a.samples.back().q_NB.coeffs());
  EXPECT_EQ(again.summary.min_barrier, a.summary.min_barrier);
}

// A start turning at 0.08 rad/s straight at the Sun's cone, 10.3 deg away:
// the wheels' 44 mN m about that axis stop it only after 42 deg. The backup
// cannot save it: check and the run say not viable, and the run with the
// filter on does enter the cone (the verdict is not a pretence either way).
TEST(BackupSim, AStartTheBackupCannotSaveIsReportedNotViable) {
  const std::vector<Override> on = {{"safety.filter", "\"cbf\""}};
  Scenario p = kt::scenario("leo_star_tracker.toml", on);
  const Vec3 b0 = p.initial.R_NB * p.cones.boresight(0);
  const Vec3 sun = p.cones[0].axis;  // the Sun's cone at t = 0 (cone 0, a keep-out)
  const Vec3 toward_N = b0.cross(sun).normalized() * 0.08;  // turns b toward the Sun [rad/s]
  p.initial.omega_BN_B = p.initial.R_NB.transpose() * toward_N;
  EXPECT_TRUE(backupStart(kt::scenario("leo_star_tracker.toml", on)).viable) << "the shipped start is viable";
  const BackupStart s = backupStart(p);
  EXPECT_FALSE(s.viable);
  EXPECT_LT(s.h_rad, 0.0);
  const CheckReport c = checkProblem(p);
  ASSERT_TRUE(c.viability.has_value());
  EXPECT_EQ(c.viability->bound, BrakingBound::Backup);
  EXPECT_FALSE(c.viability->viable);
  EXPECT_EQ(c.viability->barrier_rad, s.h_rad);
  const SimulationResult r = simulate(p);
  EXPECT_FALSE(r.summary.viable_start);
  EXPECT_TRUE(r.summary.violated) << "a non-viable start that the run keeps would make the verdict meaningless here";
  EXPECT_GT(r.summary.filter_infeasible_steps, 0) << "the filter applies the backup where h < 0";
}

// A fast Earth limb against a tiny actuator: the body at rest 0.2 deg
// ahead of the Earth's cone on its way, wheels of 0.2 mN m. The limb closes
// at |d m/dt| >= v (its axis's speed), and no torque turns the body faster
// than a_max = sum of the wheels' torques / lambda_min, so the margin falls
// below x0 - v^2 / (2 a_max) < 0 whatever is done (the bound checked here,
// from the cone itself). The start is reported not viable, by check and in
// the summary, and the run does enter the cone.
TEST(BackupSim, AStartAheadOfTheEarthsLimbThatNoTorqueCanSaveIsReportedNotViable) {
  Scenario p = kt::scenario("leo_star_tracker.toml", {{"safety.filter", "\"cbf\""},
                                                      {"actuator.wheels.max_torque", "0.0002"}});
  ASSERT_TRUE(p.backup.has_value());
  constexpr int kEarth = 2;
  ASSERT_EQ(p.cone_bodies[kEarth].body, sky::Body::Earth);
  const Cone& earth = p.cones[kEarth];
  const Vec3 y = earth.axis, dy = earth.axis_rate.cross(earth.axis);  // the axis and its velocity [-], [1/s]
  const double x0 = 0.2 * kSimDeg;
  const Vec3 b0 = Eigen::AngleAxisd(earth.half_angle + x0, y.cross(dy).normalized()) * y;  // on the limb's way
  p.initial.R_NB = Eigen::Quaterniond::FromTwoVectors(p.cones.boresight(0), b0).toRotationMatrix();
  p.initial.omega_BN_B = Vec3::Zero();
  ASSERT_NEAR(p.cones.angularMargin(kEarth, p.initial.R_NB), x0, 1e-9);
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Mat3>(p.inertia_B).eigenvalues().minCoeff();
  // [rad/s^2]: four wheels at their limit, all on one axis, and the disturbance's bound with them
  const double a_max = (4.0 * 0.0002 + p.disturbance_bound) / lambda_min;
  const double v = dy.norm();
  kt::report("leo limb: x0 - v^2 / (2 a_max) [deg]", (x0 - v * v / (2.0 * a_max)) / kSimDeg);
  ASSERT_LT(x0 - v * v / (2.0 * a_max), 0.0) << "the setup must be one no torque can save";
  const BackupStart s = backupStart(p);
  EXPECT_FALSE(s.viable);
  const CheckReport c = checkProblem(p);
  ASSERT_TRUE(c.viability.has_value());
  EXPECT_FALSE(c.viability->viable);
  const SimulationResult r = simulate(p);
  EXPECT_FALSE(r.summary.viable_start);
  EXPECT_TRUE(r.summary.violated);
  EXPECT_LT(worstDirectMargin(p, r), 0.0) << "the direct sky agrees";
}

// The harbours the loader kept clear every cone over the run by the
// required angle, checked against the sky evaluated directly every second
// (the check itself samples the interpolated sky and charges L dt / 2).
TEST(BackupSim, TheHarboursClearEveryConeOverTheRunAgainstTheDirectSky) {
  const Scenario p = kt::scenario("leo_star_tracker.toml", {{"safety.filter", "\"cbf\""}});
  ASSERT_TRUE(p.backup.has_value());
  const HarbourSearch h = searchHarbours(p, *p.backup, {});
  ASSERT_EQ(h.n_kept, p.backup->n_harbours);
  const double need = p.backup->terminal_half_angle + p.backup->buffer_rad;
  for (int k = 0; k < p.backup->n_harbours; ++k) {
    const Vec3& d = p.backup->harbours_N[static_cast<std::size_t>(k)];
    double worst = std::numeric_limits<double>::infinity();
    for (double t = 0.0; t <= p.sim.duration; t += 1.0)
      for (int i = 0; i < p.cones.size(); ++i) worst = std::min(worst, directMargin(p, i, d, t));
    kt::report("leo harbour clearance over the run, direct sky [deg]", worst / kSimDeg);
    EXPECT_GT(worst, need) << "harbour " << k;
    EXPECT_GE(worst, h.kept[static_cast<std::size_t>(k)].clearance_rad - 1e-6) << "the check's bound is a lower bound";
  }
  for (int j = 0; j < p.backup->n_harbours; ++j)
    for (int k = j + 1; k < p.backup->n_harbours; ++k)
      EXPECT_GE(directAngle(p.backup->harbours_N[static_cast<std::size_t>(j)],
                            p.backup->harbours_N[static_cast<std::size_t>(k)]),
                defaults::backup::kSeparation)
          << "harbours " << j << " and " << k;
}

// coneMarginRateBound bounds |dm/dt| of a fixed direction's margin: central
// differences of the direct sky's margins at 64 directions and 60 times.
TEST(BackupSim, TheMarginRateBoundsHoldAgainstFiniteDifferences) {
  const Scenario p = kt::scenario("leo_star_tracker.toml");
  kt::Rng rng = kt::makeRng(33);
  for (int i = 0; i < p.cones.size(); ++i) {
    const double L = coneMarginRateBound(p, i);
    double seen = 0.0;
    for (int k = 0; k < 64; ++k) {
      const Vec3 d = kt::randomUnit(rng);
      for (int j = 0; j < 60; ++j) {
        const double t = 10.0 + j * 19.7, dt = 0.5;
        const double rate = (directMargin(p, i, d, t + dt) - directMargin(p, i, d, t - dt)) / (2.0 * dt);
        seen = std::max(seen, std::abs(rate));
      }
    }
    kt::report("leo margin rate: seen / bound", seen / L);
    EXPECT_LE(seen, L) << "cone " << i;
    EXPECT_GT(seen, 0.3 * L) << "cone " << i << ": a bound far above the motion charges the check for nothing";
  }
}

// A share of docs/sky.md's campaign goal for the filter on moving cones
// (the 1000-run campaigns are recorded there): the epoch over a day, starts
// uniform at least 2 deg from the cones, omega_sigma = 0.002, the
// scenario's wheels, 1800 s (a uniform start's slew needs longer than the
// nominal's 1200 s: without the filter 75 of 1000 runs have not settled
// by then, 1 by 1800 s). Among viable starts no run enters a cone, at
// least 90 % of the draws are viable and at least 95 % of the viable runs
// settle; each row's viable_start is the check's verdict on its start; the
// five closest viable runs, replayed, keep every cone against the direct
// sky; and the same law without the filter enters a cone in 1000 runs.
TEST(BackupSim, ACampaignWithADispersedEpochKeepsEveryViableStart) {
  const std::vector<Override> base = {{"simulation.duration", "1800"},
                                      {"montecarlo.epoch_spread_s", "86400"},
                                      {"montecarlo.initial_attitude", "\"uniform\""},
                                      {"montecarlo.min_initial_margin_deg", "2"},
                                      {"montecarlo.omega_sigma", "0.002"}};
  std::vector<Override> on = base;
  on.push_back({"safety.filter", "\"cbf\""});
  const Scenario plain = kt::scenario("leo_star_tracker.toml", base);
  const Scenario filtered = kt::scenario("leo_star_tracker.toml", on);
  constexpr long kRuns = 100;
  const std::vector<McRow> rows = runMonteCarlo(filtered, filtered.montecarlo, 1, 0, kRuns, 2);
  long viable = 0, settled = 0, violated_viable = 0;
  std::vector<std::pair<double, long>> closest;  // (min margin, run) of the viable runs
  for (const McRow& row : rows) {
    ASSERT_NE(row.status, McOutcome::Error) << "run " << row.run << ": " << row.detail;
    const Problem p = disperse(filtered, filtered.montecarlo, 1, row.run);
    EXPECT_EQ(viableStart(p), row.viable_start) << "run " << row.run;
    if (!row.viable_start) continue;
    ++viable;
    violated_viable += row.violated;
    settled += row.settle_time_s.has_value();
    EXPECT_FALSE(row.violated) << "run " << row.run;
    EXPECT_EQ(row.wheel_speed_saturated_steps, 0) << "run " << row.run << ": the backup's momentum assumption";
    closest.emplace_back(row.min_margin_deg.value_or(0.0), row.run);
  }
  kt::report("leo backup campaign: viable share", static_cast<double>(viable) / kRuns);
  kt::report("... settled share of the viable", static_cast<double>(settled) / static_cast<double>(viable));
  EXPECT_EQ(violated_viable, 0);
  EXPECT_GE(viable, kRuns * 9 / 10);
  EXPECT_GE(20 * settled, 19 * viable);
  std::sort(closest.begin(), closest.end());
  for (std::size_t k = 0; k < std::min<std::size_t>(5, closest.size()); ++k) {
    const Problem p = disperse(filtered, filtered.montecarlo, 1, closest[k].second);
    const double m = worstDirectMargin(p, simulate(p));
    kt::report("... a closest viable run, direct sky [deg]", m / kSimDeg);
    EXPECT_GT(m, 0.0) << "run " << closest[k].second;
  }
  const std::vector<McRow> blind = runMonteCarlo(plain, plain.montecarlo, 1, 0, 1000, 2);
  const long violated_blind =
      std::count_if(blind.begin(), blind.end(), [](const McRow& r) { return r.status == McOutcome::Violated; });
  kt::report("... violations in 1000 runs without the filter", static_cast<double>(violated_blind));
  EXPECT_GT(violated_blind, 0) << "the campaign must be able to fail: the law alone enters a cone";
}

// Fixed cones keep the braking filter: the backup is only for moving ones.
TEST(BackupSim, FixedConesKeepTheBrakingFilter) {
  const Scenario p = kt::scenario("example2.toml", {{"safety.filter", "\"cbf\""}, {"actuator.max_torque", "[1, 1, 1]"}});
  EXPECT_TRUE(p.safety.enabled);
  EXPECT_FALSE(p.backup.has_value());
}

}  // namespace
