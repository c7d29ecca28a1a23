// The sky in a run (docs/sky.md, "What the simulator does"): the body cones
// the Environment gives against the sky evaluated directly, the columns of
// trajectory.csv, the summary's epoch, and what the loader builds.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "keepout/io/columns.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/sky/constants.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

namespace {

using namespace keepout;

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// The Environment's cones at t are where the direct sky (ERFA and the
// analytic orbit, no interpolation) puts them, to the interpolation's
// error (docs/sky.md, "Accuracy": 1e-12 rad in LEO); the rates too.
TEST(SkyRun, TheEnvironmentsBodyConesAreWhereTheDirectSkyPutsThem) {
  const Scenario p = kt::scenario("leo_star_tracker.toml");
  ASSERT_TRUE(p.sky.has_value());
  Environment env(p);
  double worst_axis = 0, worst_half = 0, worst_rate = 0, worst_margin = 0;
  for (const double t : {0.0, 0.1, 37.3, 600.05, 1199.9}) {
    env.step(t);
    const sky::SkyState exact = *p.sky->exact(t);
    const ConeSet& got = env.cones();
    ConeSet want = p.cones;
    ASSERT_TRUE(placeBodyCones(p, exact, want).ok());
    const Mat3 R = so3::exp(Vec3(0.3, -1.1, 0.7 + t * 1e-3));  // any attitude
    for (int i = 0; i < got.size(); ++i) {
      worst_axis = std::max(worst_axis, angle(got[i].axis, want[i].axis));
      worst_half = std::max(worst_half, std::abs(got[i].half_angle - want[i].half_angle));
      worst_rate = std::max(worst_rate, (got[i].axis_rate.cross(got[i].axis) - want[i].axis_rate.cross(want[i].axis)).norm());
      worst_margin = std::max(worst_margin, std::abs(got.angularMargin(i, R) - want.angularMargin(i, R)));
    }
  }
  kt::report("leo_star_tracker: Environment's body cones vs the direct sky, axis [rad]", worst_axis);
  kt::report("leo_star_tracker: ... margin [rad]", worst_margin);
  EXPECT_LT(worst_axis, 1e-9);
  EXPECT_LT(worst_half, 1e-9);
  EXPECT_LT(worst_rate, 1e-12);  // [rad/s]
  EXPECT_LT(worst_margin, 1e-9);
}

// The Earth cone's half-angle is the stated one plus asin(R_E / |r|), and
// its axis is -r: checked from the analytic orbit alone.
TEST(SkyRun, TheEarthConeIsTheLimbPlusTheStatedAngleAroundNadir) {
  const Scenario p = kt::scenario("leo_star_tracker.toml");
  Environment env(p);
  const int earth = 2;
  ASSERT_TRUE(p.cone_bodies[earth].bound);
  ASSERT_EQ(p.cone_bodies[earth].body, sky::Body::Earth);
  for (const double t : {0.0, 250.0, 1000.0}) {
    env.step(t);
    const Vec3 r = p.sky->orbit()->at(t).r_N_km;
    EXPECT_LT(angle(env.cones()[earth].axis, -r), 1e-9) << t;
    EXPECT_NEAR(env.cones()[earth].half_angle, 15.0 * std::numbers::pi / 180.0 + std::asin(sky::kEarthRadius / r.norm()),
                1e-9)
        << t;
  }
}

// A keep-in zone bound to a body is stored mirrored: its zone axis is the body's.
TEST(SkyRun, AKeepInZoneOnABodyIsStoredAsItsMirror) {
  const Scenario p = kt::scenario("example1_dated.toml");
  std::string toml = "name = \"x\"\n[epoch]\nutc = \"2027-04-10T09:00:00Z\"\n[spacecraft]\n"
                     "inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nboresight = [1, 0, 0]\n"
                     "[[keep_in]]\nbody = \"sun\"\nhalf_angle_deg = 30.0\n[initial]\nattitude = { rotvec = [0, 0, 0.3] }\n"
                     "[desired]\nattitude = { rotvec = [0, 0, 0.3] }\n";
  const Scenario in = parseScenario(toml, "keep_in_sun.toml");
  EXPECT_EQ(in.cones[0].kind, ConstraintKind::KeepIn);
  EXPECT_LT(angle(in.cones[0].zoneAxis(), p.cones[0].zoneAxis()), 1e-12);
  EXPECT_NEAR(in.cones[0].zoneHalfAngle(), 30.0 * std::numbers::pi / 180.0, 1e-15);
}

// The columns: r_N with an orbit, an axis per moving constraint, a
// half-angle for the Earth's; their cells the analytic orbit's position
// and the direct sky's directions.
TEST(SkyRun, TrajectoryColumnsCarryTheOrbitAndTheMovingCones) {
  const Scenario p = kt::scenario("leo_star_tracker.toml", {{"simulation.duration", "20"}});
  const SimulationResult r = simulate(p);
  const std::vector<TrajectoryColumn> cols = trajectoryColumns(TrajectoryLayout::of(p));
  const auto find = [&](const std::string& name) -> const TrajectoryColumn* {
    for (const TrajectoryColumn& c : cols)
      if (c.name == name) return &c;
    return nullptr;
  };
  for (const char* n : {"r_N_x", "r_N_z", "axis_sun_x", "axis_moon_y", "axis_earth_z", "half_angle_earth_deg"})
    ASSERT_NE(find(n), nullptr) << n;
  EXPECT_EQ(find("half_angle_sun_deg"), nullptr);  // the Sun's size does not change
  const TrajectorySample& last = r.samples.back();
  const Vec3 r_N = p.sky->orbit()->at(last.t).r_N_km;
  EXPECT_NEAR(*find("r_N_x")->real(last), r_N.x(), 1e-6);
  EXPECT_NEAR(*find("r_N_z")->real(last), r_N.z(), 1e-6);
  const sky::SkyState exact = *p.sky->exact(last.t);
  EXPECT_NEAR(*find("axis_moon_y")->real(last), exact.body(sky::Body::Moon).u_N.y(), 1e-9);
  EXPECT_NEAR(*find("half_angle_earth_deg")->real(last),
              15.0 + exact.earthLimb().rho_rad * 180.0 / std::numbers::pi, 1e-7);
  // Without a sky: none of them (the demo runs' columns are unchanged).
  for (const TrajectoryColumn& c : trajectoryColumns(TrajectoryLayout::of(kt::scenario("example1.toml"))))
    EXPECT_TRUE(c.name.rfind("axis_", 0) != 0 && c.name.rfind("r_N", 0) != 0 && c.name.rfind("half_angle", 0) != 0)
        << c.name;
}

// The loader's round trip: the epoch as given comes back in summary.json,
// with the end's UTC; the body cones start where the direct sky has them.
TEST(SkyRun, TheSummaryRecordsTheEpochAndTheEnd) {
  const Scenario p = kt::scenario("example1_dated.toml", {{"simulation.duration", "2"}});
  const nlohmann::ordered_json j = summaryJson(p, simulate(p).summary);
  EXPECT_EQ(j["epoch_utc"], "2027-04-10T09:00:00.000Z");
  EXPECT_EQ(j["end_utc"], "2027-04-10T09:00:02.000Z");
  EXPECT_EQ(j["cones"][0]["body"], "sun");
  EXPECT_EQ(p.settings["epoch"]["utc"], "2027-04-10T09:00:00Z");
  const sky::SkyState at0 = *p.sky->exact(0.0);
  EXPECT_LT(angle(p.cones[0].axis, at0.body(sky::Body::Sun).u_N), 1e-9);
  // The scenario's premise: the Sun within 8.6 deg of Example 1's axis.
  EXPECT_LT(angle(p.cones[0].axis, Vec3(0.9276, 0.3736, 0.0).normalized()), 8.6 * std::numbers::pi / 180.0);
}

// The shipped sky scenarios keep every cone (the law extrapolates its cones
// from t = 0 until it takes them per step; the margins are the true sky's).
TEST(SkyRun, TheShippedSkyScenariosKeepEveryConeAndSettle) {
  for (const char* f : {"example1_dated.toml", "leo_star_tracker.toml"}) {
    const SimulationResult r = simulate(kt::scenario(f));
    EXPECT_FALSE(r.summary.violated) << f;
    EXPECT_TRUE(r.summary.settle_time_s.has_value()) << f;
    kt::report((std::string(f) + ": smallest margin [deg]").c_str(), *r.summary.min_margin_deg);
  }
}

}  // namespace
