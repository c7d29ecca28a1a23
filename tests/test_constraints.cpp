// Several sensors, keep-out and keep-in constraints (docs/constraints.md).
//
// Oracles (none uses the quantity under test):
//  * every margin and Psi from the constraints' definitions, written here
//    from the zone as a user states it (axis, half-angle, kind, sensor):
//    keep-out m = cos(theta) - y.R g, keep-in m = y.R g - cos(theta), the
//    barrier normalised by the largest margin, 1 + cos(theta) or
//    1 - cos(theta);
//  * e_r against central differences of Psi along R exp(t e_w^), and J
//    against central differences of e_r on SO(3), at random admissible
//    states and next to every constraint's edge;
//  * the closed loop: a campaign must keep every pair's margin positive;
//    the certify search's points must be stationary for Psi.
// Rotations are built from quaternions in test_support.hpp (not so3::exp).

#include <numbers>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "keepout/campaign/critical_points.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

/// A constraint as stated, independent of the library's keep-out form.
struct Zone {
  ConstraintKind kind;
  Vec3 axis;     // unit, the frame R maps into
  double theta;  // [rad]
  Vec3 g;        // unit boresight, body frame
};

double marginByDefinition(const Zone& z, const Mat3& R) {
  const double c = z.axis.dot(R * z.g);
  return z.kind == ConstraintKind::KeepOut ? std::cos(z.theta) - c : c - std::cos(z.theta);
}

double angularMarginByDefinition(const Zone& z, const Mat3& R) {
  const Vec3 b = R * z.g;
  const double angle = std::atan2(z.axis.cross(b).norm(), z.axis.dot(b));
  return z.kind == ConstraintKind::KeepOut ? angle - z.theta : z.theta - angle;
}

double psiByDefinition(const Mat3& R, const std::vector<Zone>& zones, double alpha) {
  const double psi_x = 2.0 - std::sqrt(1.0 + R.trace());
  double psi_y = 0.0;
  for (const Zone& z : zones) {
    const double top = z.kind == ConstraintKind::KeepOut ? 1.0 + std::cos(z.theta) : 1.0 - std::cos(z.theta);
    psi_y += std::log(marginByDefinition(z, R) / top) / alpha;
  }
  return psi_x * (1.0 - psi_y);
}

double minMarginByDefinition(const Mat3& R, const std::vector<Zone>& zones, int* which = nullptr) {
  double best = INFINITY;
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const double m = marginByDefinition(zones[i], R);
    if (m < best) {
      best = m;
      if (which) *which = static_cast<int>(i);
    }
  }
  return best;
}

/// The library's set of the zones: one sensor per distinct boresight.
ConeSet coneSetOf(const std::vector<Zone>& zones) {
  ConeSet set = kt::conesOn(zones.front().g);
  std::vector<Vec3> sensors{zones.front().g};
  for (const Zone& z : zones) {
    int k = 0;
    while (k < static_cast<int>(sensors.size()) && sensors[static_cast<std::size_t>(k)] != z.g) ++k;
    if (k == static_cast<int>(sensors.size())) {
      EXPECT_EQ(kt::ok(set.addSensor(z.g)), k);
      sensors.push_back(z.g);
    }
    kt::add(set, z.kind == ConstraintKind::KeepIn ? kt::keepInZone(z.axis, z.theta) : kt::cone(z.axis, z.theta), k);
  }
  return set;
}

/// Three sensors and five constraints, both kinds on one sensor and a
/// keep-in zone alone on another: a tracker (+y) away from a Sun and the
/// Earth, an antenna (-z) within 60 deg of the Earth, a telescope (+x)
/// away from a Moon and within 100 deg of an orbit normal.
std::vector<Zone> zonesOfThreeSensors() {
  const Vec3 tracker(0, 1, 0), antenna(0, 0, -1), telescope(1, 0, 0);
  const Vec3 earth(0, 0, -1), sun = Vec3(-0.95, 0.25, 0.17).normalized();
  return {{ConstraintKind::KeepOut, sun, kt::deg(25), tracker},
          {ConstraintKind::KeepOut, earth, kt::deg(40), tracker},
          {ConstraintKind::KeepIn, earth, kt::deg(60), antenna},
          {ConstraintKind::KeepOut, Vec3(0.3, -0.9, 0.3).normalized(), kt::deg(15), telescope},
          {ConstraintKind::KeepIn, Vec3(0, 1, 0), kt::deg(100), telescope}};
}

Mat3 randomAdmissibleFor(kt::Rng& rng, const std::vector<Zone>& zones, double min_margin, double min_s2) {
  for (;;) {
    const Mat3 R = kt::randomRotation(rng);
    if (minMarginByDefinition(R, zones) > min_margin && 1.0 + R.trace() > min_s2) return R;
  }
}

/// Turns R (on the left) so that zone i's margin becomes m: the minimal
/// rotation taking b = R g to the direction at angle theta -+ acos-offset
/// from the axis. Domain: b not parallel to the axis.
Mat3 placeAtMargin(const Mat3& R, const Zone& z, double m) {
  const Vec3 b = R * z.g;
  const Vec3 n = (b - b.dot(z.axis) * z.axis).normalized();
  const double c = z.kind == ConstraintKind::KeepOut ? std::cos(z.theta) - m : std::cos(z.theta) + m;
  const Vec3 b2 = c * z.axis + std::sqrt(std::max(0.0, 1.0 - c * c)) * n;
  const Vec3 k = b.cross(b2);
  const double s = k.norm();
  if (s == 0.0) return R;
  return kt::expq((std::atan2(s, b.dot(b2)) / s) * k) * R;
}

using kt::scenario;

std::string errorOf(const std::string& text) {
  try {
    parseScenario(text, "c.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// A tracker (+y) and an antenna (-z); the start and the target admissible.
const std::string kTwoSensors = R"([spacecraft]
inertia = [[250, 0, 0], [0, 400, 0], [0, 0, 300]]
[[sensor]]
name = "tracker"
boresight = [0, 1, 0]
[[sensor]]
name = "antenna"
boresight = [0, 0, -1]
[[keep_out]]
name = "sun"
sensor = "tracker"
axis = [-1, 0, 0]
half_angle_deg = 25
[[keep_in]]
name = "earth_link"
sensor = "antenna"
axis = [0, 0, -1]
half_angle_deg = 60
[initial]
attitude = { rotvec = [0, 0, 1] }
[simulation]
duration = 10
)";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

// ---------------------------------------------------------------------------
// The keep-in zone as a mirrored keep-out cone (C2)
// ---------------------------------------------------------------------------

TEST(Constraints, AKeepInZoneIsItsMirroredKeepOutCone) {
  kt::Rng rng = kt::makeRng(401);
  double worst_m = 0.0, worst_a = 0.0, worst_log = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Zone z{ConstraintKind::KeepIn, kt::randomUnit(rng), kt::uniform(rng, 1e-3, std::numbers::pi - 1e-3), kt::randomUnit(rng)};
    ConeSet set = kt::conesOn(z.g);
    kt::add(set, kt::keepInZone(z.axis, z.theta));
    const Cone& c = set[0];
    EXPECT_EQ(c.kind, ConstraintKind::KeepIn);
    EXPECT_EQ(c.zoneHalfAngle(), z.theta) << "the stated half-angle, not pi - (pi - theta)";
    EXPECT_LE((c.zoneAxis() - z.axis).norm(), 1e-15);
    // ln(1 - cos theta) in long double: its cancellation costs at most
    // 1 / (1 - cos(1e-3)) = 2e6 of 1e-19.
    const long double th = z.theta;
    const double want = static_cast<double>(std::log(1.0L - std::cos(th)));
    worst_log = std::max(worst_log, std::abs(c.log_norm - want) / (1.0 + std::abs(want)));
    const Mat3 R = kt::randomRotation(rng);
    worst_m = std::max(worst_m, std::abs(set.margin(0, R) - marginByDefinition(z, R)));
    worst_a = std::max(worst_a, std::abs(set.angularMargin(0, R) - angularMarginByDefinition(z, R)));
  }
  kt::report("keep-in margin vs y.Rg - cos(theta)", worst_m);
  kt::report("keep-in angular margin vs theta - angle(g, y)", worst_a);
  kt::report("keep-in ln(1 - cos theta), error / (1 + |value|)", worst_log);
  EXPECT_LE(worst_m, 1e-15);
  EXPECT_LE(worst_a, 2e-15);
  EXPECT_LE(worst_log, 1e-15);
}

TEST(Constraints, EveryConeReadsItsOwnSensor) {
  ConeSet set;  // sensor 0: body x
  EXPECT_EQ(kt::ok(set.addSensor(Vec3(0, 2, 0))), 1);
  kt::add(set, kt::cone(Vec3::UnitY(), kt::deg(10)), 1);
  kt::add(set, kt::cone(Vec3::UnitY(), kt::deg(10)), 0);
  EXPECT_EQ(set[0].g, Vec3::UnitY()) << "normalised";
  EXPECT_EQ(set[1].g, Vec3::UnitX());
  // At the identity sensor 1 sits on the axis (inside), sensor 0 is 90 deg off.
  EXPECT_NEAR(set.angularMargin(0, Mat3::Identity()), -kt::deg(10), 1e-15);
  EXPECT_NEAR(set.angularMargin(1, Mat3::Identity()), kt::deg(80), 1e-15);
  EXPECT_FALSE(set.oneSensor());
  EXPECT_TRUE(ConeSet().oneSensor());
  kt::ok(set.setSensor(1, Vec3::UnitZ()));
  EXPECT_EQ(set[0].g, Vec3::UnitZ()) << "the cones on a sensor follow it";
  // Refusals leave the set as it was (tests/test_control_layer.cpp has the rest).
  EXPECT_FALSE(set.add(kt::cone(Vec3::UnitY(), 0.1), 2));
  EXPECT_FALSE(set.addSensor(Vec3::Zero()));
  EXPECT_EQ(set.size(), 2);
  EXPECT_EQ(set.sensorCount(), 2);
  // Cones on different sensors never overlap in Assumption 3's sense.
  std::array<ConeOverlap, 4> pairs;
  EXPECT_EQ(set.overlaps(pairs), 0);
  const ConeSetT<float> f = set.cast<float>();
  EXPECT_EQ(f.sensorCount(), 2);
  EXPECT_EQ(f[0].sensor, 1);
  EXPECT_EQ(f[0].g, Vec3T<float>::UnitZ());
}

// ---------------------------------------------------------------------------
// The potential over every (sensor, constraint) pair
// ---------------------------------------------------------------------------

TEST(Constraints, PsiOverEveryPairIsItsDefinition) {
  kt::Rng rng = kt::makeRng(402);
  const std::vector<Zone> zones = zonesOfThreeSensors();
  const ConeSet set = coneSetOf(zones);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Mat3 R = randomAdmissibleFor(rng, zones, 1e-3, 1e-2);
    const PotentialEval p = evaluatePotential(R, set, 20.0, true, false);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    int which = -1;
    minMarginByDefinition(R, zones, &which);
    EXPECT_EQ(p.worst_cone, which);
    const double d = psiByDefinition(R, zones, 20.0);
    worst = std::max(worst, std::abs(p.psi - d) / std::abs(d));
  }
  kt::report("Psi over 3 sensors, 5 constraints vs definition (relative)", worst);
  EXPECT_LE(worst, 1e-11);
}

TEST(Constraints, ErIsTheGradientOfPsiOverEveryPair) {
  kt::Rng rng = kt::makeRng(403);
  const std::vector<Zone> zones = zonesOfThreeSensors();
  const ConeSet set = coneSetOf(zones);
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    const Mat3 R = randomAdmissibleFor(rng, zones, 1e-3, 1e-2);
    const Vec3 ew = kt::randomUnit(rng);
    const PotentialEval p = evaluatePotential(R, set, 20.0, true, false);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    const double h = std::min(1e-3, 3e-3 * minMarginByDefinition(R, zones));
    const auto psi = [&](double t) { return psiByDefinition(R * kt::expq(t * ew), zones, 20.0); };
    worst = std::max(worst, std::abs(kt::centralDiff4Scalar(psi, h) - ew.dot(p.e_r)) / p.e_r.norm());
  }
  kt::report("e_r vs FD of Psi's definition, 3 sensors, 5 constraints", worst);
  EXPECT_LE(worst, 1e-8);
}

TEST(Constraints, JacobianMatchesFiniteDifferencesOverEveryPair) {
  kt::Rng rng = kt::makeRng(404);
  const std::vector<Zone> zones = zonesOfThreeSensors();
  const ConeSet set = coneSetOf(zones);
  const auto er = [&](const Mat3& Q) { return evaluatePotential(Q, set, 20.0, true, false).e_r; };
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    const Mat3 R = randomAdmissibleFor(rng, zones, 1e-2, 1e-2);
    const PotentialEval p = evaluatePotential(R, set, 20.0, true, true);
    ASSERT_EQ(p.status, DomainStatus::Ok);
    worst = std::max(worst, kt::relErr(p.J_er_wrt_dR(), kt::fdJacobianSO3(er, R, 1e-6)));
    // the applied rate is the matrix's product
    const Vec3 ew = kt::randomUnit(rng);
    EXPECT_LE((p.erRate(ew) - p.J_er_wrt_dR() * ew).norm(), 1e-12 * (1.0 + p.J_er_wrt_dR().norm()));
  }
  kt::report("J vs FD of e_r, 3 sensors, 5 constraints", worst);
  EXPECT_LE(worst, 1e-7);
}

// Next to every edge, keep-in edges included: the barrier's scale is the
// margin m, so the stencil's step is m / 100 on the 5-point rule.
TEST(Constraints, GradientAndJacobianHoldNextToEveryEdge) {
  kt::Rng rng = kt::makeRng(405);
  const std::vector<Zone> zones = zonesOfThreeSensors();
  const ConeSet set = coneSetOf(zones);
  const auto er = [&](const Mat3& Q) { return evaluatePotential(Q, set, 20.0, true, false).e_r; };
  int tried = 0;
  double worst_g = 0.0, worst_J = 0.0;
  for (std::size_t i = 0; i < zones.size(); ++i)
    for (int k = 0; k < 40; ++k) {
      const Mat3 R0 = randomAdmissibleFor(rng, zones, 1e-2, 1e-2);
      for (double m : {1e-3, 1e-4, 1e-5}) {
        const Mat3 R = placeAtMargin(R0, zones[i], m);
        int which = -1;
        const double mm = minMarginByDefinition(R, zones, &which);
        if (which != static_cast<int>(i) || 1.0 + R.trace() < 1e-2) continue;
        ASSERT_NEAR(mm, m, 1e-15);
        const PotentialEval p = evaluatePotential(R, set, 20.0, true, true);
        ASSERT_EQ(p.status, DomainStatus::Ok);
        EXPECT_EQ(p.worst_cone, static_cast<int>(i));
        const double h = 1e-2 * m;
        const Vec3 ew = kt::randomUnit(rng);
        const auto psi = [&](double t) { return psiByDefinition(R * kt::expq(t * ew), zones, 20.0); };
        worst_g = std::max(worst_g, std::abs(kt::centralDiff4Scalar(psi, h) - ew.dot(p.e_r)) / p.e_r.norm());
        worst_J = std::max(worst_J, kt::relErr(p.J_er_wrt_dR(), kt::fdJacobianSO3_4(er, R, h)));
        ++tried;
      }
    }
  kt::report("e_r vs FD of Psi next to every edge (m = 1e-3 .. 1e-5)", worst_g);
  kt::report("J vs FD of e_r next to every edge (m = 1e-3 .. 1e-5)", worst_J);
  EXPECT_GE(tried, 300);
  EXPECT_LE(worst_g, 1e-7);
  EXPECT_LE(worst_J, 1e-6);
}

// At 1e-9 inside a keep-in zone the state is admissible and finite; at
// 1e-9 outside it, or on its edge, it is InsideCone with the zone named.
TEST(Constraints, AtAKeepInEdge) {
  kt::Rng rng = kt::makeRng(406);
  const std::vector<Zone> zones = zonesOfThreeSensors();
  const ConeSet set = coneSetOf(zones);
  int tried = 0;
  for (const int i : {2, 4})
    for (int k = 0; k < 30; ++k) {
      const Mat3 R0 = randomAdmissibleFor(rng, zones, 1e-2, 1e-2);
      const Mat3 in = placeAtMargin(R0, zones[static_cast<std::size_t>(i)], 1e-9);
      int which = -1;
      minMarginByDefinition(in, zones, &which);
      if (which != i || 1.0 + in.trace() < 1e-2) continue;
      const PotentialEval p = evaluatePotential(in, set, 20.0, true, true);
      ASSERT_EQ(p.status, DomainStatus::Ok);
      EXPECT_TRUE(std::isfinite(p.psi) && p.e_r.allFinite() && p.J_er_wrt_dR().allFinite());
      for (double m : {0.0, -1e-9, -1e-3}) {
        const PotentialEval q = evaluatePotential(placeAtMargin(R0, zones[static_cast<std::size_t>(i)], m), set, 20.0,
                                                  true, true);
        EXPECT_EQ(q.status, DomainStatus::InsideCone) << "m = " << m;
        EXPECT_EQ(q.worst_cone, i);
      }
      ++tried;
    }
  EXPECT_GE(tried, 30);
}

// ---------------------------------------------------------------------------
// The loader (C3, C4)
// ---------------------------------------------------------------------------

TEST(Constraints, TheLoaderReadsSensorsAndBothKinds) {
  const Scenario s = parseScenario(kTwoSensors, "c.toml");
  ASSERT_EQ(s.cones.size(), 2);
  EXPECT_EQ(s.cones.sensorCount(), 2);
  EXPECT_EQ(s.sensor_names, (std::vector<std::string>{"tracker", "antenna"}));
  EXPECT_EQ(s.cone_names, (std::vector<std::string>{"sun", "earth_link"}));
  EXPECT_EQ(s.cones[0].kind, ConstraintKind::KeepOut);
  EXPECT_EQ(s.cones[0].sensor, 0);
  EXPECT_EQ(s.cones[1].kind, ConstraintKind::KeepIn);
  EXPECT_EQ(s.cones[1].sensor, 1);
  EXPECT_EQ(s.cones[1].g, Vec3(0, 0, -1));
  EXPECT_EQ(s.cones.boresight(), Vec3::UnitY()) << "the first sensor is sensor 0";
  EXPECT_EQ(constraintLabel(s, 1), "keep_in earth_link");
  // Without [[sensor]] every constraint is on spacecraft.boresight, named so.
  const Scenario one = scenario("example2.toml");
  EXPECT_EQ(one.sensor_names, std::vector<std::string>{"boresight"});
  EXPECT_EQ(constraintLabel(one, 1), "keep_out 2");
}

TEST(Constraints, TheLoaderRejectsWithTheConstraintNamed) {
  // the start outside the keep-in zone: the antenna 90 deg off the Earth
  EXPECT_EQ(errorOf(replaced(kTwoSensors, "rotvec = [0, 0, 1]", "rotvec = [1.5707963, 0, 0]")),
            "c.toml: initial.attitude = {rotvec = [1.5708, 0, 0]}: sensor antenna is outside or on the boundary of "
            "keep_in earth_link (angular margin -30 deg, must be > 0): choose an attitude that keeps every keep_out "
            "and keep_in constraint");
  // the target inside the keep-out cone: the tracker on the Sun
  EXPECT_NE(errorOf(kTwoSensors + "[desired]\nattitude = { rotvec = [0, 0, 1.5707963] }\n")
                .find("desired.attitude = {rotvec = [0, 0, 1.5708]}: sensor tracker is inside or on the boundary "
                      "of keep_out sun"),
            std::string::npos);
  EXPECT_EQ(errorOf(replaced(kTwoSensors, "sensor = \"antenna\"", "sensor = \"camera\"")),
            "c.toml: keep_in.0.sensor = \"camera\": is not a sensor; the sensors are: tracker, antenna");
  EXPECT_EQ(errorOf(replaced(kTwoSensors, "[[sensor]]", "boresight = [1, 0, 0]\n[[sensor]]")),
            "c.toml: spacecraft.boresight = [1, 0, 0]: give either spacecraft.boresight (one sensor) or [[sensor]] "
            "tables, not both");
  EXPECT_EQ(errorOf(replaced(kTwoSensors, "name = \"earth_link\"", "name = \"sun\"")),
            "c.toml: keep_in.0.name = \"sun\": is already the name of another constraint (keep_out or keep_in): "
            "names must be unique");
  // a keep-in zone inside a keep-out cone of the same sensor: no attitude at all
  const std::string covered = kTwoSensors + "[[keep_out]]\nname = \"nadir\"\nsensor = \"antenna\"\naxis = [0, 0, -1]\n"
                                            "half_angle_deg = 70\n";
  EXPECT_EQ(errorOf(covered),
            "c.toml: keep_in.0.half_angle_deg = 60: keep_in earth_link lies inside keep_out nadir (axes 0 deg apart + "
            "60 deg <= 70 deg): no attitude keeps sensor antenna admissible, the target's included; widen or move the "
            "zones");
  // two disjoint keep-in zones on one sensor
  const std::string apart = kTwoSensors + "[[keep_in]]\nname = \"sky\"\nsensor = \"antenna\"\naxis = [0, 0, 1]\n"
                                          "half_angle_deg = 30\n";
  EXPECT_NE(errorOf(apart).find("keep_in earth_link and keep_in sky do not intersect (axes 180 deg apart >= 60 + 30 "
                                "deg)"),
            std::string::npos);
}

TEST(Constraints, OverlapsAreWarnedAboutPerSensor) {
  // a keep-out cone reaching the keep-in zone's edge on the antenna
  const Scenario s = parseScenario(kTwoSensors + "[[keep_out]]\nname = \"glint\"\nsensor = \"antenna\"\n"
                                                 "axis = [0.7071067811865476, 0, -0.7071067811865476]\n"
                                                 "half_angle_deg = 20\n",
                                   "c.toml");
  EXPECT_FALSE(s.assumption3_holds);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0],
            "keep_out glint reaches the edge of keep_in earth_link: axes 45 deg apart + 20 >= 60 deg (Assumption 3 "
            "fails, ERRATA E9)");
  // a cone well inside the zone, 35 deg off its axis: no warning
  const Scenario inside = parseScenario(kTwoSensors + "[[keep_out]]\nname = \"glint\"\nsensor = \"antenna\"\n"
                                                      "axis = [0.573576436351046, 0, -0.819152044288992]\nhalf_angle_deg = 10\n",
                                        "c.toml");
  EXPECT_TRUE(inside.assumption3_holds);
  // the Sun cone of the tracker and the antenna's zone: different sensors
  EXPECT_TRUE(parseScenario(kTwoSensors, "c.toml").assumption3_holds);
}

// ---------------------------------------------------------------------------
// Runs, outputs and campaigns over every pair (C5, C6)
// ---------------------------------------------------------------------------

// Each constraint's smallest margin in summary.json against its column of a
// run written at every step (the summary also sees the RK4 substeps).
TEST(Constraints, EachConstraintsMinimumIsItsColumnsMinimum) {
  const Scenario sc = scenario("multi_sensor.toml", {{"simulation.output_every", "1"}});
  const SimulationResult r = simulate(sc);
  const nlohmann::ordered_json j = summaryJson(sc, r.summary);
  ASSERT_EQ(j["cones"].size(), 3u);
  const std::string csv = trajectoryCsv(r, sc);
  const std::string header = csv.substr(0, csv.find('\n'));
  for (int i = 0; i < sc.cones.size(); ++i) {
    const nlohmann::ordered_json& c = j["cones"][static_cast<std::size_t>(i)];
    EXPECT_EQ(c["name"], sc.cone_names[static_cast<std::size_t>(i)]);
    EXPECT_NE(header.find("margin_" + sc.cone_names[static_cast<std::size_t>(i)] + "_deg"), std::string::npos);
    double col_min = INFINITY, col_t = 0.0;
    for (const TrajectorySample& s : r.samples)
      if (s.margin_deg[static_cast<std::size_t>(i)] < col_min) {
        col_min = s.margin_deg[static_cast<std::size_t>(i)];
        col_t = s.t;
      }
    EXPECT_NEAR(c["min_margin_deg"].get<double>(), col_min, 1e-12) << c["name"];
    EXPECT_NEAR(c["min_margin_t_s"].get<double>(), col_t, 1e-12) << c["name"];
  }
  EXPECT_EQ(j["cones"][2]["kind"], "keep_in");
  EXPECT_EQ(j["cones"][2]["sensor"], "antenna");
  EXPECT_NEAR(j["cones"][2]["half_angle_deg"].get<double>(), 60.0, 1e-12);
  EXPECT_EQ(j["min_margin_constraint"], "sun");
  EXPECT_NE(header.find("b_tracker_x,b_tracker_y,b_tracker_z,b_antenna_x"), std::string::npos);
}

// The issue's campaign: 1000 dispersed runs with unlimited torque, none of
// which may bring any sensor across any of its constraints.
TEST(Constraints, AThousandRunsKeepEveryPair) {
  const Scenario sc = scenario("multi_sensor.toml");
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 1000, 2);
  ASSERT_EQ(rows.size(), 1000u);
  double worst = INFINITY;
  for (const McRow& row : rows) {
    EXPECT_EQ(row.status, McOutcome::Ok) << "run " << row.run << ": " << row.detail;
    EXPECT_FALSE(row.violated) << "run " << row.run;
    worst = std::min(worst, row.min_margin_deg.value_or(INFINITY));
  }
  kt::report("multi_sensor.toml, 1000 runs: smallest margin [deg]", worst);
  EXPECT_GT(worst, 0.0);
}

// Under a torque limit without the filter the paper's law enters its zones:
// each run's smallest margin is its constraints' smallest, and the
// campaign's summary.json counts each constraint's violations and names its
// worst run.
TEST(Constraints, ACampaignReportsEachConstraint) {
  const Scenario sc = scenario("multi_sensor.toml", {{"actuator.max_torque", "[0.3, 0.3, 0.3]"}});
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 60, 2);
  std::vector<long> violated(static_cast<std::size_t>(sc.cones.size()), 0);
  std::vector<double> worst(static_cast<std::size_t>(sc.cones.size()), INFINITY);
  long any = 0;
  for (const McRow& row : rows) {
    ASSERT_EQ(row.n_cones, sc.cones.size());
    double m = INFINITY;
    for (std::size_t i = 0; i < violated.size(); ++i) {
      m = std::min(m, row.cone_min_margin_deg[i]);
      violated[i] += row.cone_min_margin_deg[i] <= 0.0;
      worst[i] = std::min(worst[i], row.cone_min_margin_deg[i]);
    }
    EXPECT_EQ(m, *row.min_margin_deg) << "run " << row.run;
    EXPECT_EQ(row.violated, m <= 0.0) << "run " << row.run;
    any += row.violated;
  }
  EXPECT_GT(any, 0) << "the case must have violations to count";
  const nlohmann::ordered_json j = monteCarloSummaryJson(sc, 1, rows);
  ASSERT_EQ(j["cones"].size(), violated.size());
  for (std::size_t i = 0; i < violated.size(); ++i) {
    EXPECT_EQ(j["cones"][i]["name"], sc.cone_names[i]);
    EXPECT_EQ(j["cones"][i]["violated_runs"].get<long>(), violated[i]) << i;
    EXPECT_EQ(j["cones"][i]["min_margin_deg"]["min"].get<double>(), worst[i]) << i;
  }
}

// With a torque limit and the safety filter the filter works over every pair:
// no viable start is violated (docs/safety.md's goal, here with a keep-in zone).
TEST(Constraints, TheSafetyFilterKeepsEveryPairUnderATorqueLimit) {
  const Scenario sc = scenario("multi_sensor.toml", {{"actuator.max_torque", "[1, 1, 1]"},
                                                     {"safety.filter", "\"cbf\""},
                                                     {"disturbance.model", "\"none\""},
                                                     {"disturbance.bound", "0"}});
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 200, 2);
  int viable = 0;
  for (const McRow& row : rows) {
    if (!row.viable_start) continue;
    ++viable;
    EXPECT_FALSE(row.violated) << "run " << row.run;
  }
  EXPECT_GE(viable, 150);
}

TEST(Constraints, CertifyClassifiesTheCriticalPointsOfAKeepInScenario) {
  const Scenario sc = scenario("multi_sensor.toml");
  const ConeSet cones_D = sc.cones.inFrame(sc.R_ND0);
  CertifyOptions opt;
  opt.starts = 200;
  const CertifyReport rep = certifyCriticalPoints(cones_D, 20.0, true, 0.1, opt);
  ASSERT_FALSE(rep.points.empty());
  EXPECT_EQ(rep.points[0].type, CriticalPointType::Minimum);
  EXPECT_LT(so3::angle(rep.points[0].R_DB), 1e-9) << "the target is the lowest point";
  for (const CriticalPoint& c : rep.points) {
    EXPECT_NE(c.type, CriticalPointType::Degenerate);
    // stationary along every body axis (central differences), and admissible
    for (int j = 0; j < 3; ++j) {
      const auto psi = [&](double h) {
        return evaluatePotential(c.R_DB * kt::expq(h * Vec3::Unit(j)), cones_D, 20.0, true, false).psi;
      };
      EXPECT_LT(std::abs(kt::centralDiff4Scalar(psi, 1e-6)), 1e-7) << toString(c.type);
    }
    for (int i = 0; i < cones_D.size(); ++i) EXPECT_GT(c.margin[static_cast<std::size_t>(i)], 0.0);
  }
}

// ---------------------------------------------------------------------------
// Turning axes (C7)
// ---------------------------------------------------------------------------

// The whole configuration moves at once: the body at a constant rate, the
// desired frame at a constant rate, and each axis at its own axis_rate. The
// law's rates of e_r, Psi and sigma (ftsmc-tracking's, with the turning
// axes' terms) against central differences in time of the potential
// evaluated at each instant.
TEST(Constraints, TurningAxesTermsMatchCentralDifferencesInTime) {
  kt::Rng rng = kt::makeRng(407);
  std::vector<Zone> zones = zonesOfThreeSensors();
  double worst_er = 0.0, worst_psi = 0.0, worst_sigma = 0.0, worst_kappa = 0.0, size_own = 0.0;
  int tried = 0;
  for (int k = 0; k < 200; ++k) {
    ConeSet cones_N = coneSetOf(zones);
    {
      ConeSet turned = kt::conesOn(cones_N.boresight(0));
      for (int s = 1; s < cones_N.sensorCount(); ++s) kt::ok(turned.addSensor(cones_N.boresight(s)));
      for (int i = 0; i < cones_N.size(); ++i) {
        Cone c = cones_N[i];
        if (i != 3) c.axis_rate = kt::uniform(rng, 0.0, 0.3) * kt::randomUnit(rng);  // one axis stays fixed
        kt::add(turned, c, c.sensor);
      }
      cones_N = turned;
    }
    const Mat3 R0 = randomAdmissibleFor(rng, zones, 2e-2, 1e-1);
    const Mat3 Rd0 = kt::expq(kt::randomInBall(rng, 0.3));
    const Vec3 w0 = kt::uniform(rng, 0.0, 0.3) * kt::randomUnit(rng);   // body rate, body frame [rad/s]
    const Vec3 wd = kt::uniform(rng, 0.0, 0.3) * kt::randomUnit(rng);   // desired rate, desired frame [rad/s]
    const auto at = [&](double t) {
      const Mat3 R_NB = R0 * kt::expq(t * w0), R_ND = Rd0 * kt::expq(t * wd);
      const Mat3 R_DB = R_ND.transpose() * R_NB;
      return std::make_pair(R_DB, evaluatePotential(R_DB, cones_N.atTime(t).inFrame(R_ND), 20.0, true, true));
    };
    const auto [R_DB, p] = at(0.0);
    if (p.status != DomainStatus::Ok) continue;
    const Vec3 nu = R_DB.transpose() * wd, e_w = w0 - nu;
    const Vec3 er_dot = p.erRate(e_w) + p.erRateAxes(nu) + p.erRateOwnAxes();
    const double psi_dot = e_w.dot(p.e_r) + nu.dot(p.e_b) + p.psiRateOwnAxes();
    const Vec3 nu_dot = nu.cross(e_w);  // constant omega_d in the desired frame
    const TrackingShift sh = trackingShift(p, e_w, nu, nu_dot, er_dot, 0.5);
    // sigma and kappa at time t, from the same formulas at that instant
    const auto shiftAt = [&](double t) {
      const auto [Rt, pt] = at(t);
      const Vec3 nut = Rt.transpose() * wd, ewt = w0 - nut;
      const Vec3 ert = pt.erRate(ewt) + pt.erRateAxes(nut) + pt.erRateOwnAxes();
      return trackingShift(pt, ewt, nut, nut.cross(ewt), ert, 0.5);
    };
    const double h = 1e-4;
    const Vec3 er_fd = kt::centralDiff4([&](double t) { return at(t).second.e_r; }, h);
    const double psi_fd = kt::centralDiff4Scalar([&](double t) { return at(t).second.psi; }, h);
    const double sigma_fd = kt::centralDiff4Scalar([&](double t) { return shiftAt(t).sigma; }, h);
    const Vec3 kappa_fd = kt::centralDiff4([&](double t) { return shiftAt(t).kappa; }, h);
    const double scale_er = 1.0 + er_dot.norm(), scale_psi = 1.0 + std::abs(psi_dot);
    worst_er = std::max(worst_er, (er_fd - er_dot).norm() / scale_er);
    worst_psi = std::max(worst_psi, std::abs(psi_fd - psi_dot) / scale_psi);
    worst_sigma = std::max(worst_sigma, std::abs(sigma_fd - sh.sigma_dot) / (1.0 + std::abs(sh.sigma_dot)));
    worst_kappa = std::max(worst_kappa, (kappa_fd - sh.kappa_dot).norm() / (1.0 + sh.kappa_dot.norm()));
    size_own = std::max(size_own, p.erRateOwnAxes().norm() / (1.0 + er_dot.norm()));
    ++tried;
  }
  kt::report("de_r/dt with turning axes vs FD in time", worst_er);
  kt::report("dPsi/dt with turning axes vs FD in time", worst_psi);
  kt::report("dsigma/dt with turning axes vs FD in time", worst_sigma);
  kt::report("dkappa/dt with turning axes vs FD in time", worst_kappa);
  kt::report("largest share of the turning axes' own term in de_r/dt", size_own);
  EXPECT_GE(tried, 150);
  EXPECT_LE(worst_er, 1e-8);
  EXPECT_LE(worst_psi, 1e-8);
  EXPECT_LE(worst_sigma, 1e-8);
  EXPECT_LE(worst_kappa, 1e-8);
  EXPECT_GT(size_own, 0.1) << "the test must exercise the axes' own term";
}

TEST(Constraints, TurningAxesAreCheckedOverTheRun) {
  // the Earth zone turns away from a fixed target: it leaves the antenna at
  // 60 deg / 0.2 rad/s = 5.236 s
  const std::string turning = replaced(kTwoSensors, "axis = [0, 0, -1]\nhalf_angle_deg = 60",
                                       "axis = [0, 0, -1]\naxis_rate = [0, 0.2, 0]\nhalf_angle_deg = 60");
  EXPECT_EQ(errorOf(turning),
            "c.toml: desired.model = \"constant\" (default): the reference leaves or touches the edge of keep_in "
            "earth_link at t = 5.23599 s (angular margin 2.544e-14 deg): Assumption 2 needs R_d(t) admissible for the "
            "whole run; change the reference or the duration");
  const std::string slow = replaced(turning, "axis_rate = [0, 0.2, 0]", "axis_rate = [0, 0.001, 0]");
  const Scenario s = parseScenario(slow, "c.toml");
  EXPECT_TRUE(s.cones.moving());
  EXPECT_EQ(s.cones[1].axis_rate, Vec3(0, 0.001, 0));
  EXPECT_NEAR((s.cones.atTime(10.0)[1].zoneAxis() - Vec3(-std::sin(0.01), 0, -std::cos(0.01))).norm(), 0.0, 1e-15);
  EXPECT_NE(s.warnings.back().find("takes them as fixed"), std::string::npos) << "ftsmc drops the terms";
  EXPECT_NE(errorOf(slow + "[actuator]\nmax_torque = [1, 1, 1]\n[safety]\nfilter = \"cbf\"\n")
                .find("safety.filter = \"cbf\": with moving constraints is the backup filter (docs/safety.md, "
                      "S10), which keeps the constraints of the first sensor only"),
            std::string::npos)
      << "two sensors: the backup filter on moving cones refuses them";
}

// A nadir-pointing campaign with the Earth's direction turning at the orbit
// rate: ftsmc-tracking keeps every pair in every run.
TEST(Constraints, AnOrbitCampaignWithTurningAxesKeepsEveryPair) {
  const Scenario sc = scenario("multi_sensor_orbit.toml");
  ASSERT_TRUE(sc.cones.moving());
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, 1, 0, 200, 2);
  double worst = INFINITY;
  for (const McRow& row : rows) {
    EXPECT_EQ(row.status, McOutcome::Ok) << "run " << row.run << ": " << row.detail;
    worst = std::min(worst, row.min_margin_deg.value_or(INFINITY));
  }
  kt::report("multi_sensor_orbit.toml, 200 runs: smallest margin [deg]", worst);
  EXPECT_GT(worst, 0.0);
}

// A turning axis is refused at load, in milliseconds, where it would alias
// or make the run's march unbounded (docs/scenario.md, "Limits").
TEST(Constraints, TurningAxesHaveLimits) {
  const std::string turning = replaced(kTwoSensors, "axis = [-1, 0, 0]\nhalf_angle_deg = 25",
                                       "axis = [-1, 0, 0]\naxis_rate = [0, 0, 1e6]\nhalf_angle_deg = 25");
  EXPECT_NE(errorOf(turning).find("c.toml: keep_out.0.axis_rate = [0, 0, 1e+06]: the reference turns up to 1e+04 rad "
                                  "per control period"),
            std::string::npos)
      << errorOf(turning);
  const std::string long_run = replaced(replaced(turning, "axis_rate = [0, 0, 1e6]", "axis_rate = [0, 0, 1e-3]"),
                                        "duration = 10", "duration = 1e9\ncontrol_period = 1");
  EXPECT_EQ(errorOf(long_run), "c.toml: keep_out.0.axis_rate = [0, 0, 0.001]: the axis turns 1e+06 rad over the run "
                               "(0.001 rad/s * 1e+09 s); at most 100000 rad is allowed (docs/scenario.md, \"Limits\"): "
                               "lower the rate or shorten simulation.duration");
}
