// keepout sweep: grid parsing, grid order, validation before running, and
// agreement with single runs.

#include <gtest/gtest.h>

#include "keepout/simulation/simulator.hpp"
#include "keepout/io/sweep_grid.hpp"

using namespace keepout;

namespace {
const std::string kExample1File = std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/example1.toml";
}

TEST(Sweep, SplitsValuesOutsideBrackets) {
  const SweepAxis a = parseSweepAxis("initial.omega=[0,0,0],[0.1, 0, 0]");
  EXPECT_EQ(a.key, "initial.omega");
  ASSERT_EQ(a.values.size(), 2u);
  EXPECT_EQ(a.values[0], "[0,0,0]");
  EXPECT_EQ(a.values[1], "[0.1, 0, 0]");
  EXPECT_EQ(parseSweepAxis("controller.alpha=5,10,20").values.size(), 3u);
  EXPECT_THROW(parseSweepAxis("controller.alpha=5,,20"), ScenarioError);
  EXPECT_THROW(parseSweepAxis("controller.alpha"), ScenarioError);
}

TEST(Sweep, GridOrderAndAgreementWithSingleRuns) {
  const std::vector<Override> base = {{"simulation.duration", "30"}};
  const std::vector<SweepAxis> axes = {{"controller.alpha", {"5", "20"}}, {"controller.beta1", {"0.05", "0.1"}}};
  const std::vector<SweepPoint> pts = runSweep(loadSweepGrid(kExample1File, base, axes), 0, 1, 2);
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_EQ(pts[1].values, (std::vector<std::string>{"5", "0.1"})) << "last axis fastest";
  for (const SweepPoint& p : pts) {
    const RunSummary s = simulate(loadScenario(kExample1File, {base[0], {"controller.alpha", p.values[0]},
                                                           {"controller.beta1", p.values[1]}}))
                             .summary;
    EXPECT_EQ(p.min_margin_deg, s.min_margin_deg);
    EXPECT_EQ(p.peak_torque_Nm, s.peak_torque_Nm);
    EXPECT_EQ(p.effort_Nms, s.effort_Nms);
    EXPECT_EQ(p.runs, 1);
  }
}

TEST(Sweep, ABadGridValueFailsWhileLoadingTheGrid) {
  EXPECT_THROW(loadSweepGrid(kExample1File, {}, {{"controller.p", {"0.5", "1.5"}}}), ScenarioError);
}

TEST(Sweep, MonteCarloPerPoint) {
  const std::vector<SweepPoint> pts =
      runSweep(loadSweepGrid(kExample1File, {{"simulation.duration", "20"}}, {{"controller.alpha", {"10", "20"}}}), 6, 3, 2);
  ASSERT_EQ(pts.size(), 2u);
  for (const SweepPoint& p : pts) {
    EXPECT_EQ(p.runs, 6);
    EXPECT_EQ(p.violations, 0);
  }
}

// A scenario's [montecarlo] table must not leak into the nominal runs of a
// sweep: tracking_spin.toml draws spin references in campaigns.
TEST(Sweep, NominalPointsIgnoreTheMonteCarloTable) {
  const std::string spin = std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/tracking_spin.toml";
  const std::vector<SweepPoint> pts = runSweep(loadSweepGrid(spin, {{"simulation.duration", "20"}}, {{"controller.alpha", {"20"}}}), 0, 1, 1);
  const RunSummary s = simulate(loadScenario(spin, {{"simulation.duration", "20"}, {"controller.alpha", "20"}})).summary;
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].min_margin_deg, s.min_margin_deg);
  EXPECT_EQ(pts[0].peak_torque_Nm, s.peak_torque_Nm);
}
