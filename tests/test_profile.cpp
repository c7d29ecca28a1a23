// Reference profiles from files ([desired] model = "table"; docs/tracking.md,
// "Imported profiles"): the right Jacobian and its rate, the C^2
// interpolant of a profile's rows, the CSV reader and the loader.
//
// Oracles (none uses the quantity under test):
//  * body rates as central differences of the attitude, skew(R^T dR/dt),
//    and their rates as central differences of the rates;
//  * analytic profiles (the scan of scripts/make_scan_profile.py, and a
//    tumble), built with the test's own quaternion formula, whose rows the
//    interpolant must pass through and toward which it must converge at
//    the order its construction predicts;
//  * the constraint itself: a campaign on the imported profile must keep
//    every margin positive.

#include <numbers>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/profile.hpp"
#include "keepout/simulation/reference.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

/// The body rate of R(.) at t by central differences: skew part of
/// R(t)^T (R(t+h) - R(t-h)) / 2h, O(h^2).
template <typename F>
Vec3 bodyRateFd(const F& R, double t, double h) {
  const Mat3 A = R(t).transpose() * (R(t + h) - R(t - h)) / (2.0 * h);
  return 0.5 * Vec3(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

/// The rotation angle between two attitudes, from the quaternion-free
/// formula atan2(|skew|, (tr - 1)/2).
double rotationAngle(const Mat3& A, const Mat3& B) {
  const Mat3 E = A.transpose() * B;
  const Vec3 v(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
  return std::atan2(0.5 * v.norm(), 0.5 * (E.trace() - 1.0));
}

// The scan of scripts/make_scan_profile.py: R = Rz(psi) Ry(theta), with its
// exact rate omega_DN_D.
struct Scan {
  static constexpr double kW = 2.0 * std::numbers::pi / 120.0;
  static double psi(double t) { return 0.5 * std::sin(kW * t); }
  static double theta(double t) { return -0.3 + 0.6 * t / 300.0; }
  static Mat3 R(double t) {
    const double z = 0.5 * psi(t), y = 0.5 * theta(t);
    return kt::quatToMatrix(std::cos(z) * std::cos(y),
                            Vec3(-std::sin(z) * std::sin(y), std::cos(z) * std::sin(y), std::cos(y) * std::sin(z)));
  }
  static Vec3 omega(double t) {
    const double dpsi = 0.5 * kW * std::cos(kW * t), dtheta = 0.6 / 300.0;
    return Vec3(-dpsi * std::sin(theta(t)), dtheta, dpsi * std::cos(theta(t)));
  }
};

// A tumble about a wandering axis, through large angles: R = expq(phi(t)).
Mat3 tumble(double t) { return kt::expq(Vec3(0.8 * std::sin(0.3 * t), 0.5 * std::cos(0.2 * t) - 0.5, 0.4 * t)); }

struct Rows {
  std::vector<double> t;
  std::vector<Mat3> R;
  std::vector<Vec3> omega;
};

/// Rows of curve R at times 0, ~h, ~2h, ... up to `span`, each spacing
/// jittered by up to +-30 % (a profile need not be uniform).
template <typename F>
Rows sample(const F& R, double span, double h, kt::Rng& rng) {
  Rows r;
  for (double t = 0.0; t <= span; t += h * kt::uniform(rng, 0.7, 1.3)) {
    r.t.push_back(t);
    r.R.push_back(R(t));
  }
  return r;
}

/// The largest attitude error of the interpolant against the curve, on a
/// grid 20 times finer than the rows [rad].
template <typename F>
double maxError(const ReferenceTrajectory& ref, const F& R, double span) {
  double worst = 0.0;
  for (double t = 0.0; t <= span; t += span / 20000.0) worst = std::max(worst, rotationAngle(ref.at(t).R_ND, R(t)));
  return worst;
}

struct ProfileDir {
  std::filesystem::path path;
  ProfileDir() : path(std::filesystem::temp_directory_path() / ("keepout_profile_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~ProfileDir() { std::filesystem::remove_all(path); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path / name) << text; }
};

std::string errorOfProfile(const std::string& text) {
  try {
    parseProfile(text, "p.csv");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

// J_r(u) du/dt is the body rate of exp(u(t)^), on both sides of the series
// threshold and at large angles.
TEST(Profile, RightJacobianIsTheBodyRateOfExp) {
  kt::Rng rng = kt::makeRng(501);
  double worst = 0.0;
  for (double angle : {1e-7, 5e-3, 0.00999, 0.01001, 0.3, 1.5, 3.0}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 u = angle * kt::randomUnit(rng), du = kt::randomInBall(rng, 1.0);
      const Vec3 fd = bodyRateFd([&](double t) { return kt::expq(u + t * du); }, 0.0, 1e-5);
      worst = std::max(worst, (so3::rightJacobian(u, du) - fd).norm() / du.norm());
      EXPECT_LE(so3::rightJacobian(u, du).norm(), du.norm() * (1.0 + 1e-15)) << "||J_r|| <= 1";
    }
  }
  kt::report("J_r(u) du vs FD body rate of exp (relative)", worst);
  EXPECT_LT(worst, 1e-9);
}

// d/dt [J_r(u) du/dt] = J_r(u) d2u/dt2 + rightJacobianRate(u, du/dt), on
// both sides of tol::kJacobianRateSeriesAngle, where the two branches
// must also agree.
TEST(Profile, RightJacobianRateIsTheDerivativeOfTheBodyRate) {
  kt::Rng rng = kt::makeRng(502);
  const double c = tol::kJacobianRateSeriesAngle;
  double worst = 0.0;
  for (double angle : {1e-7, 1e-3, 0.05, c * (1 - 1e-3), c * (1 + 1e-3), 0.7, 2.5}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 u0 = angle * kt::randomUnit(rng), u1 = kt::randomInBall(rng, 1.0), u2 = kt::randomInBall(rng, 1.0);
      const auto omega = [&](double t) { return so3::rightJacobian(u0 + t * u1 + t * t * u2, u1 + 2.0 * t * u2); };
      const double h = 1e-5;
      const Vec3 fd = (omega(h) - omega(-h)) / (2.0 * h);
      const Vec3 got = so3::rightJacobian(u0, 2.0 * u2) + so3::rightJacobianRate(u0, u1);
      worst = std::max(worst, (got - fd).norm() / (u1.squaredNorm() + u2.norm()));
    }
  }
  kt::report("d/dt J_r(u) du vs FD in time (relative)", worst);
  EXPECT_LT(worst, 1e-8);
  // Across the threshold the branches meet.
  for (int k = 0; k < 20; ++k) {
    const Vec3 u = kt::randomUnit(rng), du = kt::randomInBall(rng, 1.0);
    const Vec3 below = so3::rightJacobianRate(c * (1 - 1e-12) * u, du), above = so3::rightJacobianRate(c * (1 + 1e-12) * u, du);
    EXPECT_LT((below - above).norm(), 1e-13 * du.squaredNorm()) << k;
  }
}

// R_d(t_k) is the row's attitude exactly, and with rates given omega_d(t_k)
// is the row's rate; between rows omega_d is the derivative of R_d and
// domega_d/dt the derivative of omega_d.
TEST(Profile, TheInterpolantPassesThroughEveryRowAndIsDifferentiated) {
  kt::Rng rng = kt::makeRng(503);
  for (bool given : {false, true}) {
    Rows rows = sample(Scan::R, 300.0, 0.5, rng);
    if (given)
      for (double t : rows.t) rows.omega.push_back(Scan::omega(t));
    const ReferenceTrajectory ref = ReferenceTrajectory::table(rows.t, rows.R, rows.omega);
    double at_rows = 0.0, rate_rows = 0.0;
    for (std::size_t k = 0; k < rows.t.size(); ++k) {
      at_rows = std::max(at_rows, (ref.at(rows.t[k]).R_ND - rows.R[k]).cwiseAbs().maxCoeff());
      if (given) rate_rows = std::max(rate_rows, (ref.at(rows.t[k]).omega_DN_D - rows.omega[k]).norm());
    }
    kt::report(given ? "rows reproduced, with omega (max |R entry|)" : "rows reproduced (max |R entry|)", at_rows);
    EXPECT_LE(at_rows, 1e-12);
    EXPECT_LE(rate_rows, 1e-12);
    double rate = 0.0, accel = 0.0;
    for (int k = 0; k < 300; ++k) {
      const double t = kt::uniform(rng, 0.01, 299.99), h = 1e-4;
      const Vec3 w = ref.at(t).omega_DN_D;
      rate = std::max(rate, (w - bodyRateFd([&](double s) { return ref.at(s).R_ND; }, t, h)).norm());
      const Vec3 dw = (ref.at(t + h).omega_DN_D - ref.at(t - h).omega_DN_D) / (2.0 * h);
      accel = std::max(accel, (ref.at(t).omega_dot_DN_D - dw).norm());
    }
    kt::report("omega_d vs FD of R_d [rad/s]", rate);
    kt::report("domega_d/dt vs FD of omega_d [rad/s^2]", accel);
    EXPECT_LT(rate, 1e-10);
    EXPECT_LT(accel, 1e-9);
  }
}

// C^2, measured: at every interior row, omega_d and domega_d/dt just before
// the row (the left interval at tau -> 1) and at it (the right one at
// tau = 0) differ by no more than their slopes times the gap; a C^1-only
// interpolant (a cubic) would show domega_d/dt jumps of order |omega_dot|.
TEST(Profile, TheInterpolantIsC2AcrossEveryRow) {
  kt::Rng rng = kt::makeRng(504);
  const Rows rows = sample(tumble, 60.0, 0.5, rng);
  const ReferenceTrajectory ref = ReferenceTrajectory::table(rows.t, rows.R, {});
  const double eps = 1e-9;  // [s]
  double jump_R = 0.0, jump_w = 0.0, jump_dw = 0.0, scale_dw = 0.0;
  for (std::size_t k = 1; k + 1 < rows.t.size(); ++k) {
    const AttitudeReference before = ref.at(rows.t[k] - eps), at = ref.at(rows.t[k]);
    jump_R = std::max(jump_R, rotationAngle(before.R_ND, at.R_ND));
    jump_w = std::max(jump_w, (before.omega_DN_D - at.omega_DN_D).norm());
    jump_dw = std::max(jump_dw, (before.omega_dot_DN_D - at.omega_dot_DN_D).norm());
    scale_dw = std::max(scale_dw, at.omega_dot_DN_D.norm());
  }
  kt::report("C0: largest attitude jump over 1e-9 s at a row [rad]", jump_R);
  kt::report("C1: largest omega_d jump over 1e-9 s at a row [rad/s]", jump_w);
  kt::report("C2: largest domega_d/dt jump over 1e-9 s at a row [rad/s^2]", jump_dw);
  EXPECT_LT(jump_R, 1e-9);
  EXPECT_LT(jump_w, 1e-9);
  EXPECT_LT(jump_dw, 1e-6 * scale_dw);
  // The third derivative is bounded, so domega_d/dt is Lipschitz.
  double jerk = 0.0;
  for (double t = 0.01; t < 59.99; t += 0.01)
    jerk = std::max(jerk, (ref.at(t + 1e-3).omega_dot_DN_D - ref.at(t).omega_dot_DN_D).norm() / 1e-3);
  kt::report("largest |d3/dt3| of the tumble's interpolant [rad/s^3]", jerk);
  EXPECT_LT(jerk, 10.0);
}

// Halving the spacing divides the error by 2^order: third order from the
// attitudes alone (the rows' rates are second-order estimates), fourth
// with the rates given.
TEST(Profile, TheInterpolantConvergesAtItsOrder) {
  for (bool given : {false, true}) {
    double err[2];
    for (int level = 0; level < 2; ++level) {
      kt::Rng rng = kt::makeRng(505);
      Rows rows = sample(Scan::R, 120.0, level == 0 ? 4.0 : 2.0, rng);
      if (given)
        for (double t : rows.t) rows.omega.push_back(Scan::omega(t));
      err[level] = maxError(ReferenceTrajectory::table(rows.t, rows.R, rows.omega), Scan::R, rows.t.back());
    }
    const double order = std::log2(err[0] / err[1]);
    kt::report(given ? "convergence order, rates given" : "convergence order, attitudes only", order);
    EXPECT_GT(order, given ? 3.6 : 2.6) << err[0] << " " << err[1];
  }
}

// Every bad row is refused in one line naming the file, the line and the
// column, with what is allowed.
TEST(Profile, TheReaderRefusesBadRowsNamingLineAndColumn) {
  const std::string head = "t, q_w, q_x, q_y, q_z\n";
  const std::string ok = head + "0, 1, 0, 0, 0\n1, 1, 0, 0, 0\n";
  EXPECT_EQ(errorOfProfile("t, q_w, q_x, q_y\n0, 1, 0, 0\n"),
            "p.csv: line 1: missing column 'q_z' in the header (a profile has t, q_w, q_x, q_y, q_z, and optionally "
            "omega_x, omega_y, omega_z)");
  EXPECT_EQ(errorOfProfile("0, 1, 0, 0, 0\n"),
            "p.csv: line 1: unknown column '0' in the header, the first line that is not blank or a # comment "
            "(allowed: t, q_w, q_x, q_y, q_z, and optionally omega_x, omega_y, omega_z)");
  EXPECT_EQ(errorOfProfile("t, q_w, q_x, q_y, q_z, q_w\n"), "p.csv: line 1: column 'q_w' appears twice in the header");
  EXPECT_EQ(errorOfProfile("t, q_w, q_x, q_y, q_z, omega_x\n"),
            "p.csv: line 1: the header has 1 of omega_x, omega_y, omega_z: give all three or none");
  EXPECT_EQ(errorOfProfile(head + "0, 1, 0, 0, 0\n1, 1, 0, 0\n"),
            "p.csv: line 3: 4 cells where the header has 5: column 'q_z' is missing");
  EXPECT_EQ(errorOfProfile(head + "0, 1, 0, 0, 0, 7\n"), "p.csv: line 2: 6 cells where the header has 5");
  EXPECT_EQ(errorOfProfile(head + "# c\n\n0, 1, 0, x, 0\n"), "p.csv: line 4: column q_y = 'x': not a finite number");
  EXPECT_EQ(errorOfProfile(head + "0, 1, 0, nan, 0\n"), "p.csv: line 2: column q_y = 'nan': not a finite number");
  EXPECT_EQ(errorOfProfile(head + "0, 1, 0, , 0\n"), "p.csv: line 2: column q_y = '': not a finite number");
  EXPECT_EQ(errorOfProfile(head + "0.5, 1, 0, 0, 0\n"),
            "p.csv: line 2: column t = 0.5: the first row must be at t = 0 s, the scenario's start (shift the times)");
  EXPECT_EQ(errorOfProfile(ok + "1, 1, 0, 0, 0\n"),
            "p.csv: line 4: column t = 1: times must increase strictly (line 3 has t = 1)");
  EXPECT_EQ(errorOfProfile(ok + "1.0000000001, 1, 0, 0, 0\n"),
            "p.csv: line 4: column t = 1.0000000001: 1e-10 s after line 3; rows must be at least 1e-06 s apart "
            "(docs/scenario.md, \"Limits\")");
  EXPECT_EQ(errorOfProfile(ok + "2e9, 1, 0, 0, 0\n"),
            "p.csv: line 4: column t = 2000000000: a profile spans at most 1e+09 s (docs/scenario.md, \"Limits\"): "
            "are the times seconds from the start?");
  EXPECT_EQ(errorOfProfile(ok + "2, 1, 0.01, 0, 0\n"),
            "p.csv: line 4: columns q_w, q_x, q_y, q_z = [1, 0.01, 0, 0]: the quaternion's norm is 1.00005, not 1 "
            "(to 1e-06)");
  EXPECT_EQ(errorOfProfile(ok + "2, 0, 0, 0, 0\n"),
            "p.csv: line 4: columns q_w, q_x, q_y, q_z = [0, 0, 0, 0]: the quaternion's norm is 0, not 1 (to 1e-06)");
  EXPECT_EQ(errorOfProfile(ok + "2, 0.6, 0.8, 0, 0\n"),
            "p.csv: line 4: the attitude turns 106.26 deg from the row of line 3; at most 90 deg is allowed between "
            "rows (docs/scenario.md, \"Limits\"): sample the profile more finely");
  EXPECT_EQ(errorOfProfile(head + "0, 1, 0, 0, 0\n"), "p.csv: 1 data row: a profile needs at least two");
  EXPECT_EQ(errorOfProfile("# only a comment\n"),
            "p.csv: no header line (a profile has columns t, q_w, q_x, q_y, q_z, and optionally omega_x, omega_y, "
            "omega_z)");
  EXPECT_EQ(errorOfProfile(""), "p.csv: no header line (a profile has columns t, q_w, q_x, q_y, q_z, and optionally "
                                "omega_x, omega_y, omega_z)");
}

// What a spreadsheet or another tool writes is read: a byte-order mark,
// CRLF line ends, comments, blank lines, any column order, signs of q.
TEST(Profile, TheReaderTakesWhatToolsWrite) {
  const std::string text =
      "\xEF\xBB\xBF# exported\r\nq_z,q_y,q_x,q_w,t,omega_z,omega_y,omega_x\r\n\r\n0,0,0,1,0,0.1,0,0\r\n"
      "  # a comment\r\n-0.0499791692706783,0,0,-0.998750260394966,1,0.1,0,0\r\n";
  const ReferenceProfile p = parseProfile(text, "p.csv");
  ASSERT_EQ(p.t_s.size(), 2u);
  EXPECT_EQ(p.line, (std::vector<long>{4, 6}));
  EXPECT_EQ(p.omega_D[1], Vec3(0, 0, 0.1));
  EXPECT_LT(rotationAngle(p.R_ND[1], kt::expq(Vec3(0, 0, 0.1))), 1e-15) << "-q is the rotation of q";
  try {
    readProfile("/nonexistent/p.csv");
    ADD_FAILURE() << "read a file that does not exist";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/p.csv: cannot open file");
  }
}

namespace {

// A scenario beside its profile: one keep-out cone on +x's side, the
// profile a 40 deg yaw over 20 s that passes 10 deg from the cone.
const char* kTableScenario = R"(
[spacecraft]
inertia = [[250.0, 0.0, 0.0], [0.0, 400.0, 0.0], [0.0, 0.0, 300.0]]
boresight = [1.0, 0.0, 0.0]
[[keep_out]]
name = "sun"
axis = [0.0, 1.0, 0.0]
half_angle_deg = 40.0
[initial]
attitude = { rotvec = [0.0, 0.0, 0.0] }
[desired]
model = "table"
file = "yaw.csv"
[controller]
law = "ftsmc-tracking"
[simulation]
duration = 20.0
)";

/// A yaw profile from 0 to `end_deg` over 20 rows dt apart (quintic in
/// time), with rates in the desired frame scaled by omega_scale (0: no omega
/// columns).
std::string yawProfile(double end_deg, double omega_scale, double dt = 1.0) {
  std::string s = omega_scale != 0.0 ? "t, q_w, q_x, q_y, q_z, omega_x, omega_y, omega_z\n" : "t, q_w, q_x, q_y, q_z\n";
  for (int k = 0; k <= 20; ++k) {
    const double tau = k / 20.0, a = end_deg * std::numbers::pi / 180.0 * tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double rate = end_deg * std::numbers::pi / 180.0 * 30.0 * tau * tau * (1 - tau) * (1 - tau) / (20.0 * dt);
    s += fmt::format("{}, {:.17g}, 0, 0, {:.17g}", k * dt, std::cos(a / 2), std::sin(a / 2));
    if (omega_scale != 0.0) s += fmt::format(", 0, 0, {:.17g}", omega_scale * rate);
    s += "\n";
  }
  return s;
}

}  // namespace

// The loader reads the file beside the scenario, validates the profile
// against every constraint over the run, and warns where the profile and
// the run disagree.
TEST(Profile, TheLoaderReadsValidatesAndWarns) {
  const ProfileDir dir;
  dir.write("s.toml", kTableScenario);
  const std::string path = (dir.path / "s.toml").string();
  dir.write("yaw.csv", yawProfile(40.0, 1.0));
  {
    const Scenario s = loadScenario(path);
    EXPECT_EQ(s.reference.model, ReferenceModel::Table);
    EXPECT_EQ(s.reference.segments().size(), 21u) << "20 intervals and the spin after the last row";
    EXPECT_LT(rotationAngle(s.reference.at(20.0).R_ND, kt::expq(Vec3(0, 0, 40.0 * std::numbers::pi / 180.0))), 1e-15);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  }
  // Through the cone: refused with the time and the constraint's name.
  dir.write("yaw.csv", yawProfile(60.0, 0.0));
  try {
    loadScenario(path);
    ADD_FAILURE() << "a profile through the cone loaded";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(": desired.model = \"table\": the reference enters or touches keep_out sun at "
                                         "t = "),
              std::string::npos)
        << e.what();
  }
  // Rates in deg/s: refused at the first row they contradict.
  dir.write("yaw.csv", yawProfile(40.0, 180.0 / std::numbers::pi));
  try {
    loadScenario(path);
    ADD_FAILURE() << "rates in deg/s loaded";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("yaw.csv: line 4: columns omega_x, omega_y, omega_z = [0, 0, 0.486] differ "
                                         "from the rate the attitudes imply, [0, 0, 0.00888503] rad/s, by 12.7 % of "
                                         "the profile's peak rate 3.75 rad/s (at most 10 %)"),
              std::string::npos)
        << e.what();
  }
  // Past the profile's end, the reference spins at the last row's rate.
  dir.write("yaw.csv", yawProfile(40.0, 1.0));
  {
    const Scenario s = loadScenario(path, {{"simulation.duration", "30"}});
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("desired.file ends at t = 20 s, before simulation.duration = 30 s"),
              std::string::npos)
        << s.warnings[0];
  }
  const auto error = [&](const std::vector<Override>& o) {
    try {
      loadScenario(path, o);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(error({{"desired.file", "\"missing.csv\""}}).find("missing.csv: cannot open file"), std::string::npos);
  EXPECT_NE(error({{"desired.attitude.rotvec", "[0, 0, 1]"}}).find("desired.attitude"), std::string::npos)
      << "the profile's first row is R_ND0";
  // The same yaw in 1 s: 1.3 rad/s at its peak, more than 0.5 rad per
  // control period of 0.5 s.
  dir.write("yaw.csv", yawProfile(40.0, 1.0, 0.05));
  EXPECT_NE(error({{"simulation.control_period", "0.5"}, {"simulation.duration", "1"}})
                .find("desired.file = \"yaw.csv\": the reference turns up to "),
            std::string::npos)
      << error({{"simulation.control_period", "0.5"}, {"simulation.duration", "1"}});
}

// An imported survey scan between two cones: with unlimited torque, every
// run of a 100-run campaign joins the scan and keeps both margins.
TEST(Profile, ACampaignOnTheImportedScanKeepsEveryMargin) {
  const Scenario sc = loadScenario(std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/profile_scan.toml");
  ASSERT_EQ(sc.reference.model, ReferenceModel::Table);
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 100, 2);
  double worst = INFINITY, final_err = 0.0;
  for (const McRow& row : rows) {
    EXPECT_EQ(row.status, McOutcome::Ok) << "run " << row.run << ": " << row.detail;
    worst = std::min(worst, row.min_margin_deg.value_or(INFINITY));
    final_err = std::max(final_err, row.final_err_angle_deg);
  }
  kt::report("profile_scan.toml, 100 runs: smallest margin [deg]", worst);
  kt::report("profile_scan.toml, 100 runs: largest final error [deg]", final_err);
  EXPECT_GT(worst, 0.0);
  EXPECT_LT(final_err, 0.05);
}
