// keepout export (docs/export.md): the AEM and csv-mrp files are read back
// by parsers written here, independent of the writer, and give back the
// run's quaternions to 1e-12; the calendar arithmetic of the epochs; bad
// run directories.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

#include "keepout/io/export.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/simulator.hpp"

using namespace keepout;

namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() : path(std::filesystem::temp_directory_path() / ("keepout_export_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

// A short run of Example 1, written as `keepout simulate` writes it.
SimulationResult writeShortRun(const std::string& dir) {
  const Scenario sc = loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/example1.toml",
                                   {{"simulation.duration", "3"}, {"simulation.output_every", "7"}});
  SimulationResult r = simulate(sc);
  writeRun(dir, sc, r);
  return r;
}

// Seconds of the day of "YYYY-MM-DDThh:mm:ss.ffffff".
double secondsOfDay(const std::string& epoch) {
  return std::stod(epoch.substr(11, 2)) * 3600.0 + std::stod(epoch.substr(14, 2)) * 60.0 + std::stod(epoch.substr(17));
}

}  // namespace

TEST(Export, AemRoundTripGivesBackTheQuaternions) {
  TempDir tmp;
  const SimulationResult r = writeShortRun(tmp.path.string());
  AemOptions o;
  o.epoch = UtcEpoch::parse("2026-12-14T10:00:00");
  const std::string aem = aemText(readAttitudeHistory(tmp.path.string()), o);
  // An independent reader: the KVN keys, then the DATA lines "epoch Q1 Q2 Q3 QC".
  std::istringstream in(aem);
  std::string line;
  bool data = false;
  std::size_t k = 0;
  double worst = 0.0;
  std::map<std::string, std::string> meta;
  while (std::getline(in, line)) {
    if (line == "DATA_START") { data = true; continue; }
    if (line == "DATA_STOP") break;
    if (!data) {
      const auto eq = line.find('=');
      if (eq != std::string::npos) {
        std::string key = line.substr(0, eq);
        key.erase(key.find_last_not_of(' ') + 1);
        meta[key] = line.substr(eq + 2);
      }
      continue;
    }
    std::istringstream fields(line);
    std::string epoch;
    double q1, q2, q3, qc;
    ASSERT_TRUE(fields >> epoch >> q1 >> q2 >> q3 >> qc) << line;
    ASSERT_LT(k, r.samples.size());
    const TrajectorySample& s = r.samples[k++];
    EXPECT_NEAR(secondsOfDay(epoch) - 36000.0, s.t, 1e-6) << line;
    worst = std::max({worst, std::abs(qc - s.q_NB.w()), std::abs(q1 - s.q_NB.x()), std::abs(q2 - s.q_NB.y()),
                      std::abs(q3 - s.q_NB.z())});
  }
  EXPECT_EQ(k, r.samples.size());
  EXPECT_LE(worst, 1e-12);
  EXPECT_EQ(meta["CCSDS_AEM_VERS"], "1.0");
  EXPECT_EQ(meta["ATTITUDE_TYPE"], "QUATERNION");
  EXPECT_EQ(meta["QUATERNION_TYPE"], "LAST");
  EXPECT_EQ(meta["ATTITUDE_DIR"], "A2B");
  EXPECT_EQ(meta["START_TIME"], "2026-12-14T10:00:00.000000");
  EXPECT_EQ(meta["STOP_TIME"], "2026-12-14T10:00:03.000000");
}

TEST(Export, AemQuaternionIsTheRotationFromTheInertialToTheBodyAxes) {
  // Example 1 starts at R_NB = exp((pi/3) e3^): the body axes are the
  // inertial ones turned +60 deg about z, so A2B is (0, 0, sin 30, cos 30).
  TempDir tmp;
  writeShortRun(tmp.path.string());
  const std::string aem = aemText(readAttitudeHistory(tmp.path.string()), AemOptions{});
  const std::string first = aem.substr(aem.find("DATA_START\n") + 11);
  std::istringstream fields(first);
  std::string epoch;
  double q1, q2, q3, qc;
  fields >> epoch >> q1 >> q2 >> q3 >> qc;
  EXPECT_NEAR(q1, 0.0, 1e-15);
  EXPECT_NEAR(q2, 0.0, 1e-15);
  EXPECT_NEAR(q3, 0.5, 1e-15);
  EXPECT_NEAR(qc, std::sqrt(3.0) / 2.0, 1e-15);
}

TEST(Export, MrpRoundTripGivesBackTheQuaternions) {
  TempDir tmp;
  const SimulationResult r = writeShortRun(tmp.path.string());
  std::istringstream in(mrpCsvText(readAttitudeHistory(tmp.path.string())));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,sigma_BN_1,sigma_BN_2,sigma_BN_3,omega_BN_B_1,omega_BN_B_2,omega_BN_B_3");
  std::size_t k = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    double v[7];
    std::istringstream cells(line);
    for (double& x : v) {
      std::string c;
      std::getline(cells, c, ',');
      x = std::stod(c);
    }
    const TrajectorySample& s = r.samples[k++];
    // q from sigma: w = (1 - |s|^2)/(1 + |s|^2), v = 2 s/(1 + |s|^2) (Schaub and Junkins).
    const Vec3 sigma(v[1], v[2], v[3]);
    const double n2 = sigma.squaredNorm();
    EXPECT_LE(n2, 1.0 + 1e-15) << "the short set";
    worst = std::max({worst, std::abs((1.0 - n2) / (1.0 + n2) - s.q_NB.w()),
                      (2.0 * sigma / (1.0 + n2) - s.q_NB.vec()).cwiseAbs().maxCoeff()});
    EXPECT_EQ(v[0], s.t);
    EXPECT_EQ(v[4], s.omega_B.x());
  }
  EXPECT_EQ(k, r.samples.size());
  EXPECT_LE(worst, 1e-12);
}

TEST(Export, EpochsCarryAcrossDaysMonthsAndLeapYears) {
  EXPECT_EQ(UtcEpoch::parse("2024-02-28T23:59:59.5").plus(1.0), "2024-02-29T00:00:00.500000");
  EXPECT_EQ(UtcEpoch::parse("2023-02-28T23:59:59.5").plus(1.0), "2023-03-01T00:00:00.500000");
  EXPECT_EQ(UtcEpoch::parse("2023-12-31T23:59:59").plus(1.0), "2024-01-01T00:00:00.000000");
  EXPECT_EQ(UtcEpoch::parse("2000-01-01T12:00:00").plus(86400.0 * 366), "2001-01-01T12:00:00.000000");
  EXPECT_EQ(UtcEpoch::parse("1999-12-31T00:00:00").plus(0.000001), "1999-12-31T00:00:00.000001");
  for (const char* bad : {"2023-02-29T00:00:00", "2023-13-01T00:00:00", "2023-01-01 00:00:00", "2023-01-01T24:00:00",
                          "2023-01-01T00:00:60", "yesterday", "2023-01-01T00:00:00Z"})
    EXPECT_THROW(UtcEpoch::parse(bad), std::invalid_argument) << bad;
}

TEST(Export, BadRunDirectoriesNameTheFileLineAndColumn) {
  TempDir tmp;
  const std::string dir = tmp.path.string();
  const auto error = [&]() -> std::string {
    try {
      readAttitudeHistory(dir);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error().find("summary.json: cannot open"), std::string::npos);
  writeShortRun(dir);
  EXPECT_EQ(error(), "");
  const std::string csv = dir + "/trajectory.csv";
  std::ifstream f(csv);
  std::stringstream text;
  text << f.rdbuf();
  f.close();
  std::string s = text.str();
  const std::string first_row = s.substr(s.find('\n') + 1, s.find('\n', s.find('\n') + 1) - s.find('\n') - 1);
  std::ofstream(csv) << s.substr(0, s.find('\n') + 1) << first_row << "\n" << first_row << "\n";
  EXPECT_NE(error().find("line 3, column 't'"), std::string::npos) << error();
  std::ofstream(csv) << "t,q_w,q_x,q_y\n0,1,0,0\n";
  EXPECT_NE(error().find("missing column 'q_z'"), std::string::npos) << error();
}

TEST(Outputs, TrajectorySizeEstimateMatchesTheFileAndOutputEveryBringsItDown) {
  TempDir tmp;
  const Scenario sc = loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/example2.toml",
                                   {{"simulation.duration", "20"}});
  writeRun(tmp.path.string(), sc, simulate(sc));
  const double actual = static_cast<double>(std::filesystem::file_size(tmp.path / "trajectory.csv"));
  const double estimate = trajectoryBytesEstimate(sc);
  EXPECT_NEAR(estimate / actual, 1.0, 0.1) << estimate << " vs " << actual;
  // The suggested output_every is the smallest that fits the target.
  const double target = estimate / 7.3;
  const int k = outputEveryFor(sc, target);
  Problem p = sc;
  p.sim.output_every = k;
  EXPECT_LE(trajectoryBytesEstimate(p), target);
  p.sim.output_every = k - 1;
  EXPECT_GT(trajectoryBytesEstimate(p), target);
}
