// The laws on the moving sky (issue 33's goal; docs/sky.md, "The laws on
// the moving sky"): with unbounded torque, ftsmc-tracking keeps every
// moving cone of leo_star_tracker.toml in 1000 runs with the epoch
// dispersed over a day, the start uniform at least 2 deg from the cones and
// omega_sigma = 0.002; the paper's ftsmc, which drops the dPsi/dt terms, runs
// on the same draws beside it. The oracle is the constraint itself: each
// recorded boresight's angle to the body's direction from the run's own sky,
// against the cone's half-angle (the limb's radius added for the Earth).

#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>

#include "keepout/campaign/montecarlo.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

namespace {

using namespace keepout;

constexpr double kLawsDegPerRad = 180.0 / std::numbers::pi;
constexpr long kLawsRuns = 1000;  // the campaign; docs/sky.md, "Goals", gives the same with the CLI

Scenario leoLawCampaign(const char* law) {
  return kt::scenario("leo_star_tracker.toml", {{"actuator", "{type = \"ideal\"}"},
                                                {"controller.law", law},
                                                {"montecarlo.initial_attitude", "uniform"},
                                                {"montecarlo.epoch_spread_s", "86400"},
                                                {"montecarlo.min_initial_margin_deg", "2"},
                                                {"montecarlo.omega_sigma", "0.002"}});
}

// The smallest margin of a run [rad], from its samples (every control
// instant: one RK4 step per period) and its own sky, each body's direction
// at the sample's t.
double skyOracleMargin(const Problem& p, const std::vector<TrajectorySample>& samples) {
  sky::SkyModel sky = *p.sky;
  double smallest = std::numeric_limits<double>::infinity();
  for (const TrajectorySample& x : samples) {
    EXPECT_TRUE(sky.update(x.t).ok());
    const sky::SkyState& s = sky.state();
    for (int i = 0; i < p.cones.size(); ++i) {
      const BodyBinding& b = p.cone_bodies[static_cast<std::size_t>(i)];
      EXPECT_TRUE(b.bound && p.cones[i].kind == ConstraintKind::KeepOut);
      const Vec3& g_N = x.sensor_b_N[static_cast<std::size_t>(p.cones[i].sensor)];
      const Vec3& u_N = s.body(b.body).u_N;
      const double theta = b.half_angle_rad + (b.body == sky::Body::Earth ? s.earthLimb().rho_rad : 0.0);
      smallest = std::min(smallest, std::atan2(g_N.cross(u_N).norm(), g_N.dot(u_N)) - theta);
    }
  }
  return smallest;
}

struct LawCampaign {
  std::vector<McRow> rows;
  std::map<std::string, double> oracle_rad;  // by the run's problem name
  long violated = 0;                         // runs whose oracle margin went <= 0
};

LawCampaign runLawCampaign(const char* law) {
  const Scenario nominal = leoLawCampaign(law);
  LawCampaign c;
  std::mutex m;
  const McSimulate withOracle = [&](const Problem& p) {
    SimulationOptions opt;
    opt.keep_trajectory = true;
    const SimulationResult r = simulate(p, opt);
    const double margin = skyOracleMargin(p, r.samples);
    const std::lock_guard<std::mutex> lock(m);
    c.oracle_rad[p.name] = margin;
    return r.summary;
  };
  c.rows = runMonteCarlo(nominal, nominal.montecarlo, 1, 0, kLawsRuns, 2, {}, withOracle);
  for (const auto& [name, margin] : c.oracle_rad) c.violated += margin <= 0.0;
  return c;
}

void reportLaw(const char* law, const LawCampaign& c) {
  const auto margin = [](const McRow& r) { return r.status == McOutcome::Error ? std::nullopt : r.min_margin_deg; };
  const MetricStats m = metricStats(c.rows, margin, true);
  const MetricStats st = metricStats(c.rows, [](const McRow& r) { return r.settle_time_s; }, false);
  long errors = errorCount(c.rows), unsettled = 0;
  for (const McRow& r : c.rows) unsettled += r.status == McOutcome::NotSettled;
  std::printf("[ campaign ] %s: %ld runs, %ld violated (oracle), %ld error, %ld not settled\n", law, kLawsRuns,
              c.violated, errors, unsettled);
  std::printf("[ campaign ] %s: min margin [deg] min %.4g p50 %.4g p95 %.4g max %.4g (worst run %ld)\n", law, m.min,
              m.p50, m.p95, m.max, m.worst_run);
  std::printf("[ campaign ] %s: settle time [s] n %ld min %.4g p50 %.4g p95 %.4g max %.4g\n", law, st.n, st.min,
              st.p50, st.p95, st.max);
}

TEST(SkyLaws, TrackingKeepsEveryMovingConeInTheDayCampaignAndTheLawWithoutDPsiDtDoesNot) {
  const LawCampaign tracking = runLawCampaign("ftsmc-tracking");
  const LawCampaign paper = runLawCampaign("ftsmc");
  reportLaw("ftsmc-tracking", tracking);
  reportLaw("ftsmc", paper);
  ASSERT_EQ(tracking.rows.size(), static_cast<std::size_t>(kLawsRuns));
  ASSERT_EQ(tracking.oracle_rad.size(), static_cast<std::size_t>(kLawsRuns));  // every run was drawn and simulated
  // ftsmc-tracking: every run keeps every cone, by the oracle and by its row.
  EXPECT_EQ(tracking.violated, 0);
  EXPECT_EQ(errorCount(tracking.rows), 0);
  double worst_agreement = 0;
  const std::string scenario_name = leoLawCampaign("ftsmc-tracking").name;
  for (const McRow& r : tracking.rows) {
    EXPECT_NE(r.status, McOutcome::Violated) << "run " << r.run;
    const std::string name = fmt::format("{} [mc run {}, seed 1]", scenario_name, r.run);
    ASSERT_TRUE(r.min_margin_deg && tracking.oracle_rad.count(name)) << name;
    worst_agreement = std::max(worst_agreement, std::abs(*r.min_margin_deg - tracking.oracle_rad.at(name) * kLawsDegPerRad));
  }
  kt::report("ftsmc-tracking campaign: row min margin vs the oracle [deg]", worst_agreement);
  EXPECT_LT(worst_agreement, 1e-6);
  // The same draws for both laws: the starts and the epochs.
  for (std::size_t k = 0; k < tracking.rows.size(); ++k) {
    EXPECT_EQ(tracking.rows[k].epoch_utc, paper.rows[k].epoch_utc);
    EXPECT_TRUE(tracking.rows[k].q0_NB.coeffs() == paper.rows[k].q0_NB.coeffs()) << "run " << k;
  }
  // Without the dPsi/dt terms the cones that move onto the boresight are
  // entered: the campaign tests what the tracking terms do.
  EXPECT_GT(paper.violated, 0);
}

}  // namespace
