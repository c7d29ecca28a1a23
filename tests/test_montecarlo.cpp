// Monte Carlo: determinism across threads and slices, exact replay, the
// dispersions' constraints, and the order statistics.

#include <numbers>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/campaign/dispersion.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"

using namespace keepout;

namespace {

Scenario shortScenario(const std::string& file, std::vector<Override> o = {}) {
  o.push_back({"simulation.duration", "20"});  // short runs: these tests check bookkeeping, not convergence
  return kt::scenario(file, o);
}

}  // namespace

TEST(MonteCarlo, ThreadCountDoesNotChangeTheRows) {
  const Scenario sc = shortScenario("example2.toml", {{"montecarlo.inertia_percent", "10"},
                                                      {"montecarlo.inertia_axis_deg", "2"},
                                                      {"montecarlo.disturbance_scale", "0.2"},
                                                      {"montecarlo.disturbance_phase_deg", "30"}});
  const std::string one = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 42, 0, 24, 1));
  const std::string two = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 42, 0, 24, 2));
  const std::string four = monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 42, 0, 24, 4));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, four);
  EXPECT_NE(one, monteCarloCsv(runMonteCarlo(sc, sc.montecarlo, 43, 0, 24, 2))) << "the seed matters";
}

TEST(MonteCarlo, ARunDependsOnlyOnSeedAndIndex) {
  const Scenario sc = shortScenario("example1.toml");
  const std::vector<McRow> all = runMonteCarlo(sc, sc.montecarlo, 9, 0, 12, 2);
  const std::vector<McRow> slice = runMonteCarlo(sc, sc.montecarlo, 9, 7, 12, 2);
  ASSERT_EQ(slice.size(), 5u);
  EXPECT_EQ(monteCarloCsv(slice), monteCarloCsv({all.begin() + 7, all.end()}));
}

TEST(MonteCarlo, ReplayReproducesTheRow) {
  const Scenario sc = shortScenario("example1.toml", {{"montecarlo.inertia_percent", "5"}});
  const McRow row = monteCarloRun(sc, sc.montecarlo, 5, 3);
  const SimulationResult r = simulate(disperse(sc, sc.montecarlo, 5, 3));  // with its full trajectory
  EXPECT_EQ(r.summary.min_margin_deg, row.min_margin_deg);
  EXPECT_EQ(r.summary.peak_torque_Nm, row.peak_torque_Nm);
  EXPECT_EQ(r.summary.effort_Nms, row.effort_Nms);
  EXPECT_EQ(r.summary.final_err_angle_deg, row.final_err_angle_deg);
  EXPECT_EQ(so3::toQuaternion(r.samples.front().q_NB.toRotationMatrix()).coeffs(), row.q0_NB.coeffs());
}

TEST(MonteCarlo, DrawnStartsRespectTheRejectionRules) {
  Scenario sc = shortScenario("example2.toml", {{"montecarlo.min_initial_margin_deg", "5"},
                                                {"montecarlo.tr_margin", "0.5"},
                                                {"montecarlo.desired_attitude", "uniform"}});
  for (long k = 0; k < 300; ++k) {
    const Problem d = disperse(sc, sc.montecarlo, 11, k);
    for (int i = 0; i < d.cones.size(); ++i) {
      ASSERT_GE(d.cones.angularMargin(i, d.initial.R_NB) * 180.0 / std::numbers::pi, 5.0);
      ASSERT_GE(d.cones.angularMargin(i, d.R_ND0) * 180.0 / std::numbers::pi, 5.0);
    }
    ASSERT_GE((d.R_ND0.transpose() * d.initial.R_NB).trace(), -1.0 + 0.5);
    ASSERT_LT(so3::orthogonalityError(d.initial.R_NB), 1e-14);
  }
}

TEST(MonteCarlo, DispersedInertiaIsPhysical) {
  const Scenario sc = shortScenario("example1.toml", {{"montecarlo.inertia_percent", "30"},
                                                      {"montecarlo.inertia_axis_deg", "5"}});
  const Vec3 nominal(250.0, 300.0, 400.0);  // sorted principal moments
  for (long k = 0; k < 300; ++k) {
    const Mat3 I = disperse(sc, sc.montecarlo, 3, k).inertia_B;
    ASSERT_EQ(I, I.transpose());
    const Vec3 lam = Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues();
    ASSERT_GT(lam.minCoeff(), 0.0);
    ASSERT_LE(lam[2], lam[0] + lam[1]) << "triangle inequality";
    for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(lam[i] / nominal[i] - 1.0), 0.3 + 1e-9);
    ASSERT_EQ(disperse(sc, sc.montecarlo, 3, k).controller.ftsmc.inertia_B, sc.inertia_B) << "the controller keeps the nominal inertia";
  }
}

// Shoemake's sampling is Haar-uniform: each quaternion component squared has
// mean 1/4 and the rotation angle phi has density (1 - cos phi)/pi.
TEST(MonteCarlo, UniformRotationsAreHaar) {
  RunRng rng(1, 2, 3);
  const int n = 200000;
  Eigen::Vector4d m2 = Eigen::Vector4d::Zero();
  double mean_angle = 0.0;
  for (int k = 0; k < n; ++k) {
    const Quat q = rng.uniformRotation();
    m2 += q.coeffs().cwiseAbs2();
    mean_angle += so3::angle(q.toRotationMatrix());
  }
  m2 /= n;
  mean_angle /= n;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(m2[i], 0.25, 0.005);
  EXPECT_NEAR(mean_angle, std::numbers::pi / 2.0 + 2.0 / std::numbers::pi, 0.01) << "E[phi] = pi/2 + 2/pi under Haar measure";
}

TEST(MonteCarlo, GaussianDrawsHaveTheStatedSigma) {
  RunRng rng(8, 0, 1);
  const int n = 200000;
  double s = 0.0, s2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double x = rng.normal();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
}

TEST(MonteCarlo, NearestRankPercentiles) {
  std::vector<McRow> rows(100);
  for (long k = 0; k < 100; ++k) {
    rows[static_cast<std::size_t>(k)].run = k;
    rows[static_cast<std::size_t>(k)].peak_torque_Nm = static_cast<double>(100 - k);  // 100 .. 1
  }
  const MetricStats s = metricStats(rows, [](const McRow& r) { return std::optional<double>(r.peak_torque_Nm); }, false);
  EXPECT_EQ(s.n, 100);
  EXPECT_EQ(s.p50, 50.0);
  EXPECT_EQ(s.p95, 95.0);
  EXPECT_EQ(s.p99, 99.0);
  EXPECT_EQ(s.max, 100.0);
  EXPECT_EQ(s.worst_run, 0);
  const MetricStats m = metricStats(rows, [](const McRow& r) { return std::optional<double>(r.peak_torque_Nm); }, true);
  EXPECT_EQ(m.worst_run, 99);
}

TEST(MonteCarlo, ImpossibleDispersionIsAnErrorRowNotACrash) {
  const Scenario sc = shortScenario("example1.toml", {{"montecarlo.min_initial_margin_deg", "179"}});
  const McRow row = monteCarloRun(sc, sc.montecarlo, 1, 0);
  EXPECT_EQ(row.status, McOutcome::Error);
  EXPECT_NE(row.detail.find("min_initial_margin_deg"), std::string::npos);
}
