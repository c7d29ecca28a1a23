// End-to-end runs of the shipped scenarios: the paper's claims, the reference
// figures of ERRATA.md, determinism, outputs, saturation and the domain guard.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>

#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"

using namespace keepout;

namespace {

using kt::scenario;

// First output time from which tr R_e stays above 3 - 1e-4 (the reference's
// convergence measure).
double trConvergedFrom(const SimulationResult& r) {
  double from = -1.0;
  for (const TrajectorySample& s : r.samples) {
    if (s.tr_Re > 3.0 - 1e-4) {
      if (from < 0.0) from = s.t;
    } else {
      from = -1.0;
    }
  }
  return from;
}

double maxAbsTorque(const SimulationResult& r) {
  double m = 0.0;
  for (std::size_t i = 0; i + 1 < r.samples.size(); ++i) m = std::max(m, r.samples[i].tau.cwiseAbs().maxCoeff());
  return m;
}

}  // namespace

TEST(EndToEnd, Example1ConstrainedNeverEntersTheConeAndSettles) {
  const SimulationResult r = simulate(scenario("example1.toml"));
  EXPECT_EQ(r.summary.status, DomainStatus::Ok);
  EXPECT_FALSE(r.summary.violated);
  ASSERT_TRUE(r.summary.min_margin_deg.has_value());
  EXPECT_GT(*r.summary.min_margin_deg, 0.0);
  ASSERT_TRUE(r.summary.settle_time_s.has_value());
  EXPECT_LT(*r.summary.settle_time_s, 100.0);
  for (const TrajectorySample& s : r.samples) ASSERT_GT(s.min_margin_deg, 0.0) << "t = " << s.t;
}

TEST(EndToEnd, Example1UnconstrainedEntersTheConeAndSettles) {
  const SimulationResult r = simulate(scenario("example1_unconstrained.toml"));
  EXPECT_EQ(r.summary.status, DomainStatus::Ok);
  EXPECT_TRUE(r.summary.violated);
  EXPECT_LT(*r.summary.min_margin_deg, 0.0);
  EXPECT_TRUE(r.summary.settle_time_s.has_value());
  // psi is the law's potential: Psi_x for the constraint-free law.
  for (const TrajectorySample& s : r.samples) ASSERT_EQ(s.psi, s.psi_x);
}

TEST(EndToEnd, Example2ConstrainedKeepsEveryMarginPositive) {
  const Scenario sc = scenario("example2.toml");
  EXPECT_FALSE(sc.assumption3_holds) << "ERRATA E9";
  const SimulationResult r = simulate(sc);
  EXPECT_EQ(r.summary.status, DomainStatus::Ok);
  EXPECT_FALSE(r.summary.violated);
  for (const TrajectorySample& s : r.samples)
    for (int i = 0; i < 3; ++i) ASSERT_GT(s.margin_deg[static_cast<std::size_t>(i)], 0.0) << "cone " << i + 1;
  EXPECT_TRUE(r.summary.settle_time_s.has_value());
  EXPECT_TRUE(simulate(scenario("example2_unconstrained.toml")).summary.violated);
}

// The independent reference of ERRATA.md ("Missing from the paper"):
// lambda = 0.001, 100 Hz ZOH, one RK4 step per period, tau_bar_d = 0.9.
TEST(EndToEnd, ReproducesTheReferenceFigures) {
  struct Ref { const char* file; double margin_deg, tr_from_s, peak_Nm; };
  for (const Ref ref : {Ref{"example1.toml", 0.672, 76.8, 8.56}, Ref{"example2.toml", 4.50, 73.1, 6.27}}) {
    const SimulationResult r = simulate(scenario(ref.file, {{"controller.lambda", "0.001"}}));
    EXPECT_NEAR(*r.summary.min_margin_deg, ref.margin_deg, 0.005) << ref.file;
    EXPECT_NEAR(trConvergedFrom(r), ref.tr_from_s, 0.1) << ref.file;
    EXPECT_NEAR(maxAbsTorque(r), ref.peak_Nm, 0.01) << ref.file;
    EXPECT_DOUBLE_EQ(r.summary.peak_torque_Nm, maxAbsTorque(r)) << "summary and rows agree";
  }
  // "The constraint-free Example 1 run passes within 0.46 deg of the cone's axis."
  const SimulationResult u = simulate(scenario("example1_unconstrained.toml", {{"controller.lambda", "0.001"}}));
  EXPECT_NEAR(12.0 + *u.summary.min_margin_deg, 0.46, 0.01);
}

TEST(EndToEnd, DeterministicOutputs) {
  const Scenario sc = scenario("example2.toml", {{"simulation.duration", "20"}});
  const SimulationResult a = simulate(sc), b = simulate(sc);
  EXPECT_EQ(trajectoryCsv(a, sc), trajectoryCsv(b, sc));
  nlohmann::ordered_json ja = summaryJson(sc, a.summary), jb = summaryJson(sc, b.summary);
  ja.erase("wall_time_s");
  jb.erase("wall_time_s");
  EXPECT_EQ(ja.dump(), jb.dump());
}

TEST(EndToEnd, WritesTrajectoryAndSummary) {
  const Scenario sc = scenario("example2.toml", {{"simulation.duration", "2"}, {"simulation.output_every", "10"}});
  const SimulationResult r = simulate(sc);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "keepout_e2e_write";
  std::filesystem::remove_all(dir);
  writeRun(dir.string(), sc, r);
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* col : {"t", "q_w", "omega_x", "tr_Re", "err_angle_deg", "psi", "psi_x", "ew_x", "tau_cmd_x",
                          "tau_x", "taud_x", "S_x", "b_x", "margin_deg", "margin_keep_out_1_deg", "margin_keep_out_3_deg"}) {
    std::string needle = ",";  // appended, not concatenated: g++ 12's -Wrestrict misfires on "," + s + ","
    needle += col;
    needle += ',';
    EXPECT_NE(("," + header + ",").find(needle), std::string::npos) << col;
  }
  long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 200 / 10 + 1) << "every 10th of 200 steps, plus the final state";
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  for (const char* key : {"scenario", "law", "steps", "wall_time_s", "min_margin_deg", "min_margin_t_s", "violated",
                          "assumption3_holds", "settle_time_s", "final_err_angle_deg", "final_ew_norm",
                          "peak_torque_Nm", "effort_Nms", "lambda", "alpha1_star", "alpha2_star", "T_r_bound_s",
                          "T_s_bound_s", "warnings"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv.tmp"));
  std::filesystem::remove_all(dir);
}

TEST(EndToEnd, ActuatorLimitClipsTheAppliedTorqueOnly) {
  const SimulationResult r =
      simulate(scenario("example1.toml", {{"actuator.max_torque", "[1.5, 1.5, 1.5]"}, {"simulation.duration", "30"}}));
  bool clipped = false;
  for (const TrajectorySample& s : r.samples) {
    ASSERT_LE(s.tau.cwiseAbs().maxCoeff(), 1.5);
    if (s.tau_cmd.cwiseAbs().maxCoeff() > 1.5) clipped = true;
  }
  EXPECT_TRUE(clipped);
  EXPECT_GT(r.summary.saturated_steps, 0);
  EXPECT_LE(r.summary.peak_torque_Nm, 1.5);
}

// A weak actuator cannot stop a fast spin into the cone: the constrained run
// must stop with a status, write finite rows and never a NaN torque.
TEST(EndToEnd, LeavingTheDomainStopsTheRunWithAStatus) {
  const Scenario sc = scenario(
      "example1.toml", {{"initial.omega", "[0.0, 0.0, -0.05]"}, {"actuator.max_torque", "[0.01, 0.01, 0.01]"}});
  const SimulationResult r = simulate(sc);
  EXPECT_EQ(r.summary.status, DomainStatus::InsideCone);
  ASSERT_TRUE(r.summary.terminated_t_s.has_value());
  EXPECT_TRUE(r.summary.violated);
  EXPECT_FALSE(r.summary.settle_time_s.has_value());
  for (const TrajectorySample& s : r.samples) ASSERT_TRUE(s.tau_cmd.allFinite());
  EXPECT_EQ(r.samples.back().status, DomainStatus::InsideCone);
  EXPECT_EQ(r.samples.back().tau_cmd, Vec3::Zero()) << "no torque outside the domain";
  const std::string csv = trajectoryCsv(r, sc);
  EXPECT_NE(csv.find(",inside_cone\n"), std::string::npos) << "the last row says why";
  EXPECT_EQ(csv.find("nan"), std::string::npos);
}

// A step far too long for the dynamics (gravity gradient at n = 1000 rad/s
// on a 0.06 kg m^2 axis, h = 0.2 s) makes RK4 diverge to inf and NaN. The
// run stops with status non_finite and says why, and every sample and every
// summary figure comes from the finite states before it (fuzz finding).
TEST(EndToEnd, ADivergedIntegrationStopsTheRunBeforeAnyNonFiniteSample) {
  const Scenario sc = scenario("smallsat_sun.toml", {{"disturbance.gravity_gradient.mean_motion", "1000"}});
  const SimulationResult r = simulate(sc);
  EXPECT_EQ(r.summary.status, DomainStatus::NonFinite);
  ASSERT_TRUE(r.summary.terminated_t_s.has_value());
  ASSERT_FALSE(r.samples.empty());
  EXPECT_LT(r.samples.back().t, *r.summary.terminated_t_s);
  for (const TrajectorySample& s : r.samples) {
    ASSERT_TRUE(s.q_NB.coeffs().allFinite() && s.omega_B.allFinite() && s.tau.allFinite()) << "t = " << s.t;
    EXPECT_EQ(s.status, DomainStatus::Ok);
  }
  EXPECT_TRUE(std::isfinite(r.summary.min_margin_deg.value()) && std::isfinite(r.summary.peak_torque_Nm) &&
              std::isfinite(r.summary.momentum_drift_Nms.value()));
  EXPECT_TRUE(std::any_of(r.summary.warnings.begin(), r.summary.warnings.end(), [](const std::string& w) {
    return w.find("diverged to a non-finite state") != std::string::npos;
  }));
  EXPECT_EQ(trajectoryCsv(r, sc).find("nan"), std::string::npos);
}

// The loop gates the atan2 of the margins and of the settle angle behind
// cosine comparisons (src/sim/margin_tracker.hpp, settle_gate.hpp). With a
// sample at every control step the summary must equal what the samples'
// exact angles give: the smallest margin to the bit, at the same step and
// cone, and the settle time of the last sample above settle_tol_deg.
// Example 1 unconstrained crosses its cone (margins below zero), Example 2
// has three cones.
TEST(EndToEnd, GatedMarginsAndSettleTimeEqualTheExactAnglesAtEveryStep) {
  for (const char* file : {"example1.toml", "example2.toml", "example1_unconstrained.toml"}) {
    const Scenario sc = scenario(file, {{"simulation.output_every", "1"}});
    const SimulationResult r = simulate(sc);
    ASSERT_EQ(r.samples.size(), static_cast<std::size_t>(r.summary.steps + 1)) << file;
    double min_deg = INFINITY, t_min = 0.0;
    int cone = -1;
    long last_unsettled = -1;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const TrajectorySample& s = r.samples[k];
      for (int i = 0; i < sc.cones.size(); ++i)
        if (s.margin_deg[static_cast<std::size_t>(i)] < min_deg) {
          min_deg = s.margin_deg[static_cast<std::size_t>(i)];
          t_min = s.t;
          cone = i;
        }
      if (s.err_angle_deg > sc.sim.settle_tol_deg) last_unsettled = static_cast<long>(k);
    }
    ASSERT_TRUE(r.summary.min_margin_deg.has_value()) << file;
    EXPECT_EQ(*r.summary.min_margin_deg, min_deg) << file;
    EXPECT_NEAR(*r.summary.min_margin_t_s, t_min, 1e-9) << file;
    EXPECT_EQ(r.summary.min_margin_cone, cone) << file;
    ASSERT_TRUE(r.summary.settle_time_s.has_value()) << file;
    EXPECT_EQ(*r.summary.settle_time_s, static_cast<double>(last_unsettled + 1) * sc.sim.control_period) << file;
    EXPECT_EQ(r.summary.final_err_angle_deg, r.samples.back().err_angle_deg) << file;
  }
}
