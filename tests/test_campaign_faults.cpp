// Campaign faults stay inside their run: a run whose simulation throws, or
// whose draw is not a valid plant, becomes an error row with the reason in
// detail, the other runs are the rows they would have been, and the rows
// (error rows included) do not depend on the thread count. The throwing runs
// come from an injected simulation (McSimulate), which only tests set.

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "keepout/campaign/dispersion.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/campaign/sweep.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/sweep_grid.hpp"
#include "test_scenarios.hpp"

using namespace keepout;

namespace {

Scenario shortRuns(std::vector<Override> o = {}) {
  o.push_back({"simulation.duration", "10"});  // bookkeeping, not convergence
  return kt::scenario("example1.toml", o);
}

// simulate() as a campaign runs it, except that runs k = 3 (mod 5) throw.
RunSummary throwingEveryFifth(const Problem& p) {
  if (p.sensing.run % 5 == 3)
    throw std::runtime_error("injected fault in run " + std::to_string(p.sensing.run));
  SimulationOptions opt;
  opt.keep_trajectory = false;
  return simulate(p, opt).summary;
}

std::string csvRow(const McRow& r) {
  const std::string text = monteCarloCsv({r});
  return text.substr(text.find('\n') + 1);
}

}  // namespace

TEST(CampaignFaults, AThrowingRunIsAnErrorRowAndTheOthersGoOn) {
  const Scenario sc = shortRuns({{"montecarlo.inertia_percent", "10"}});
  const std::vector<McRow> clean = runMonteCarlo(sc, sc.montecarlo, 7, 0, 12, 2);
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 7, 0, 12, 2, {}, throwingEveryFifth);
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_EQ(errorCount(rows), 2);  // runs 3 and 8
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const McRow& r = rows[k];
    EXPECT_EQ(r.run, static_cast<long>(k));
    if (k % 5 == 3) {
      EXPECT_EQ(r.status, McOutcome::Error);
      EXPECT_EQ(r.detail, "exception in simulate: injected fault in run " + std::to_string(k));
      // The drawn inputs are kept, so that `simulate --mc-run K` replays the run.
      EXPECT_EQ(r.q0_NB.coeffs(), clean[k].q0_NB.coeffs());
      EXPECT_EQ(r.inertia_B, clean[k].inertia_B);
      EXPECT_FALSE(r.min_margin_deg);
      EXPECT_EQ(r.n_cones, 0);
    } else {
      EXPECT_NE(r.status, McOutcome::Error);
      EXPECT_EQ(csvRow(r), csvRow(clean[k])) << "run " << k << " must not feel its neighbour's fault";
    }
  }
}

TEST(CampaignFaults, ErrorRowsAreTheSameOnAnyThreadCount) {
  const Scenario sc = shortRuns({{"montecarlo.disturbance_scale", "0.3"}});
  const std::string one = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 3, 0, 16, 1, {}, throwingEveryFifth));
  const std::string two = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 3, 0, 16, 2, {}, throwingEveryFifth));
  const std::string five = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 3, 0, 16, 5, {}, throwingEveryFifth));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, five);
  EXPECT_NE(one.find(",error,exception in simulate: injected fault in run 13\n"), std::string::npos);
}

TEST(CampaignFaults, AnythingThrownIsCaught) {
  const Scenario sc = shortRuns();
  const McRow r = monteCarloRun(sc, sc.montecarlo, 1, 0, [](const Problem&) -> RunSummary { throw 42; });
  EXPECT_EQ(r.status, McOutcome::Error);
  EXPECT_EQ(r.detail, "exception in simulate: an exception that is not a std::exception");
}

// Without any hook: a problem built in code that the loader would refuse
// (the safety filter with no torque box) makes simulate() itself throw.
TEST(CampaignFaults, AnExceptionFromSimulateItselfIsContained) {
  Scenario sc = shortRuns();
  sc.safety.enabled = true;
  sc.actuator.enabled = false;
  ASSERT_ANY_THROW(simulate(sc));
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 3, 2);
  ASSERT_EQ(errorCount(rows), 3);
  EXPECT_EQ(rows[0].detail.rfind("exception in simulate: ", 0), 0u) << rows[0].detail;
}

// The crash of issue 38, #1: an inertia axis dispersion of 1e308 overflows
// the drawn rotation to NaN. The draw is refused with the key to change.
TEST(CampaignFaults, AnInvalidDrawnPlantIsAnErrorRowNamingTheKey) {
  const Scenario sc = shortRuns();
  DispersionSpec d = sc.montecarlo;
  d.inertia_axis_deg = 1e308;
  EXPECT_THROW(disperse(sc, d, 1, 0), DispersionError);
  const McRow r = monteCarloRun(sc, d, 1, 0);
  EXPECT_EQ(r.status, McOutcome::Error);
  EXPECT_NE(r.detail.find("the drawn inertia is not a finite symmetric positive-definite matrix"), std::string::npos);
  EXPECT_NE(r.detail.find("montecarlo.inertia_axis_deg (1e+308)"), std::string::npos) << r.detail;
  EXPECT_TRUE(r.inertia_B.allFinite()) << "an error row writes no NaN input";
  d = sc.montecarlo;
  d.omega_sigma = std::numeric_limits<double>::infinity();  // the loader refuses it; code can set it
  EXPECT_NE(monteCarloRun(sc, d, 1, 0).detail.find("montecarlo.omega_sigma"), std::string::npos);
}

TEST(CampaignFaults, TheSummaryListsTheErrorsByDetail) {
  const Scenario sc = shortRuns();
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 7, 0, 10, 2, {}, [](const Problem& p) -> RunSummary {
    if (p.sensing.run % 2 == 1) throw std::invalid_argument("odd");
    throw std::invalid_argument(p.sensing.run == 4 ? "four" : "even");
  });
  const nlohmann::ordered_json j = monteCarloSummaryJson(sc, 7, rows);
  EXPECT_EQ(j["status_counts"]["error"], 10);
  ASSERT_EQ(j["errors"].size(), 3u);  // in order of their first run
  EXPECT_EQ(j["errors"][0]["detail"], "exception in simulate: even");
  EXPECT_EQ(j["errors"][0]["runs"], 4);
  EXPECT_EQ(j["errors"][0]["first_run"], 0);
  EXPECT_EQ(j["errors"][1]["detail"], "exception in simulate: odd");
  EXPECT_EQ(j["errors"][1]["runs"], 5);
  EXPECT_EQ(j["errors"][2]["first_run"], 4);
  EXPECT_EQ(j["errors_unlisted"], 0);
  EXPECT_EQ(j["metrics"]["peak_torque_Nm"]["n"], 0) << "error rows are left out of the statistics";
}

TEST(CampaignFaults, TheSummaryListsAtMostTheLimitOfDetails) {
  const Scenario sc = shortRuns();
  const long n = static_cast<long>(limits::kMaxSummaryErrorDetails) + 5;
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 7, 0, n, 2, {}, [](const Problem& p) -> RunSummary {
    throw std::invalid_argument("run " + std::to_string(p.sensing.run));
  });
  const nlohmann::ordered_json j = monteCarloSummaryJson(sc, 7, rows);
  ASSERT_EQ(j["errors"].size(), limits::kMaxSummaryErrorDetails);
  EXPECT_EQ(j["errors"].back()["first_run"], static_cast<long>(limits::kMaxSummaryErrorDetails) - 1);
  EXPECT_EQ(j["errors_unlisted"], 5);
}

TEST(CampaignFaults, ASweepCountsTheErrorsOfItsPoints) {
  const std::string file = kt::scenarioPath("example1.toml");
  const std::vector<SweepCase> grid =
      loadSweepGrid(file, {{"simulation.duration", "10"}}, {{"controller.alpha", {"10", "20"}}});
  // runs 0..4 of each point: run 3 throws
  const std::vector<SweepPoint> mc = runSweep(grid, 5, 2, 2, {}, throwingEveryFifth);
  ASSERT_EQ(mc.size(), 2u);
  for (const SweepPoint& p : mc) {
    EXPECT_EQ(p.errors, 1);
    EXPECT_EQ(p.first_error, "exception in simulate: injected fault in run 3");
  }
  EXPECT_EQ(errorCount(mc), 2);
  // nominal points: the one whose alpha is 20 throws, the other is its clean run
  const std::vector<SweepPoint> nominal = runSweep(grid, 0, 1, 2, {}, [](const Problem& p) -> RunSummary {
    if (p.controller.ftsmc.alpha == 20.0) throw std::runtime_error("alpha 20");
    return simulate(p, {.keep_trajectory = false, .progress = {}, .make_actuator = {}}).summary;
  });
  const std::vector<SweepPoint> clean = runSweep(grid, 0, 1, 2);
  EXPECT_EQ(nominal[0].errors, 0);
  EXPECT_EQ(nominal[0].peak_torque_Nm, clean[0].peak_torque_Nm);
  EXPECT_EQ(nominal[1].errors, 1);
  EXPECT_EQ(nominal[1].first_error, "exception in simulate: alpha 20");
  EXPECT_EQ(errorCount(clean), 0);
}
