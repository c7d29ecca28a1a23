// The sky in campaigns and in the plant (docs/montecarlo.md, "A dispersed
// epoch"; docs/sky.md): a shifted epoch and orbit are the same sky later,
// a dispersed run's sky at t = 0 is the nominal sky at its offset, its start
// keeps min_initial_margin_deg from those cones, its row records the epoch,
// and the gravity gradient of an orbit is r(t)'s at every RK4 stage.

#include <gtest/gtest.h>

#include <cmath>

#include "keepout/campaign/dispersion.hpp"
#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/sky/constants.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

namespace {

using namespace keepout;

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

double unitAngle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// The LEO scenario with an unbounded ideal actuator and the issue's
// campaign: the epoch over a day, starts at least 2 deg from the cones.
Scenario leoDayCampaign(std::vector<Override> extra = {}) {
  std::vector<Override> o = {{"actuator", "{type = \"ideal\"}"},
                             {"montecarlo.epoch_spread_s", "86400"},
                             {"montecarlo.min_initial_margin_deg", "2"},
                             {"montecarlo.omega_sigma", "0.002"}};
  o.insert(o.end(), extra.begin(), extra.end());
  return kt::scenario("leo_star_tracker.toml", o);
}

// Seconds from TT a to TT b (two-part Julian dates).
double ttSeconds(const sky::JulianDate& a, const sky::JulianDate& b) {
  return ((b.jd1 - a.jd1) + (b.jd2 - a.jd2)) * sky::kSecondsPerDay;
}

// shifted(dt).at(t) = at(t + dt): the node and the perigee turned by their
// rates, the mean anomaly advanced; on an eccentric orbit near perigee too.
TEST(SkyCampaign, AShiftedOrbitIsTheSameMotionLater) {
  const sky::OrbitElements leo{6878.137, 0.0, 97.4, 206.0, 0.0, 163.4};
  const sky::OrbitElements molniya{26600.0, 0.74, 63.4, 30.0, 270.0, -20.0};
  double worst_r = 0, worst_v = 0;
  for (const sky::OrbitModel model : {sky::OrbitModel::Kepler, sky::OrbitModel::J2})
    for (const sky::OrbitElements& el : {leo, molniya}) {
      const sky::Orbit o = kt::ok(sky::Orbit::fromElements(model, el));
      for (const double dt : {0.0, 0.37, 5400.1, 63072.5, 86400.0, -3000.0}) {
        const sky::Orbit later = o.shifted(dt);
        for (const double t : {0.0, 1.5, 777.25, 3600.0}) {
          const sky::OrbitState a = later.at(t), b = o.at(t + dt);
          worst_r = std::max(worst_r, (a.r_N_km - b.r_N_km).norm() / b.r_N_km.norm());
          worst_v = std::max(worst_v, (a.v_N_km_s - b.v_N_km_s).norm() / b.v_N_km_s.norm());
        }
      }
    }
  kt::report("Orbit::shifted(dt).at(t) vs at(t + dt), |dr|/|r|", worst_r);
  EXPECT_LT(worst_r, 1e-11);
  EXPECT_LT(worst_v, 1e-11);
  // The shift is a real one: a day later the LEO spacecraft is elsewhere.
  const sky::Orbit o = kt::ok(sky::Orbit::fromElements(sky::OrbitModel::J2, leo));
  EXPECT_GT((o.shifted(1000.0).at(0.0).r_N_km - o.at(0.0).r_N_km).norm(), 1000.0);
}

// Epoch::shifted is the UTC instant dt later, across the leap second at the
// end of 2016, and its TT at t = 0 is the original's at dt, to the ns.
TEST(SkyCampaign, AShiftedEpochIsTheInstantLaterAcrossALeapSecond) {
  const sky::Epoch e = kt::ok(sky::Epoch::parse("2016-12-31T23:59:00Z"));
  const sky::Epoch in_leap = kt::ok(e.shifted(60.5));
  EXPECT_EQ(kt::ok(in_leap.formatUtc(0.0, 3)).view(), "2016-12-31T23:59:60.500Z");
  const sky::Epoch after = kt::ok(e.shifted(61.0));
  EXPECT_EQ(kt::ok(after.formatUtc(0.0, 3)).view(), "2017-01-01T00:00:00.000Z");
  double worst = 0;
  for (const double dt : {0.0, 60.5, 61.0, 0.123456789, 86400.0, 31.5e6})
    worst = std::max(worst, std::abs(ttSeconds(e.tt(dt), kt::ok(e.shifted(dt)).tt(0.0))));
  kt::report("Epoch::shifted(dt).tt(0) - tt(dt) [s]", worst);
  EXPECT_LT(worst, 2e-9);
  EXPECT_FALSE(e.shifted(1e12).ok());  // past 2100: refused, not a wrong date
}

// Run k's sky at t = 0 is the nominal sky at t = epochOffset(k): the Sun,
// the Moon, the orbit's phase and the Earth's cone, checked against the
// nominal sky evaluated directly there (ERFA and the analytic orbit).
TEST(SkyCampaign, ADispersedRunsSkyIsTheNominalSkyAtItsOffset) {
  const Scenario nominal = leoDayCampaign();
  const DispersionSpec& d = nominal.montecarlo;
  ASSERT_EQ(d.epoch_spread_s, 86400.0);
  double worst_axis = 0, worst_half = 0, worst_r = 0, lo = 1e300, hi = -1e300;
  for (long k = 0; k < 12; ++k) {
    const double offset = epochOffset(d, 7, k);
    lo = std::min(lo, offset);
    hi = std::max(hi, offset);
    const Problem run = disperse(nominal, d, 7, k);
    const sky::SkyState want = kt::ok(nominal.sky->exact(offset));
    ConeSet cones_want = nominal.cones;
    ASSERT_TRUE(placeBodyCones(nominal, want, cones_want).ok());
    const Environment env(run);  // at t = 0 of the run
    for (int i = 0; i < cones_want.size(); ++i) {
      worst_axis = std::max(worst_axis, unitAngle(env.cones()[i].axis, cones_want[i].axis));
      worst_half = std::max(worst_half, std::abs(env.cones()[i].half_angle - cones_want[i].half_angle));
    }
    worst_r = std::max(worst_r, (run.sky->orbit()->at(0.0).r_N_km - nominal.sky->orbit()->at(offset).r_N_km).norm());
  }
  kt::report("dispersed epoch: body axes at t = 0 vs the nominal sky at the offset [rad]", worst_axis);
  EXPECT_LT(worst_axis, 1e-9);
  EXPECT_LT(worst_half, 1e-9);
  EXPECT_LT(worst_r, 1e-6);  // [km]
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 86400.0);
  EXPECT_GT(hi - lo, 3600.0);  // spread over the day, not one instant
}

// The offsets are U(0, span): their mean and spread over 4000 runs, each
// run's offset a function of (seed, k) alone, a whole number of ns.
TEST(SkyCampaign, EpochOffsetsAreUniformOverTheSpan) {
  DispersionSpec d;
  d.epoch_spread_s = 86400.0;
  double sum = 0, sum2 = 0;
  const long n = 4000;
  for (long k = 0; k < n; ++k) {
    const double x = epochOffset(d, 3, k);
    ASSERT_GE(x, 0.0);
    ASSERT_LE(x, 86400.0);
    ASSERT_EQ(x, epochOffset(d, 3, k));
    EXPECT_EQ(std::round(x * 1e9) / 1e9, x);  // already on the ns grid
    sum += x / 86400.0;
    sum2 += (x / 86400.0) * (x / 86400.0);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 4.0 * std::sqrt(1.0 / 12.0 / n));  // 4 sigma of the mean of U(0, 1)
  EXPECT_NEAR(var, 1.0 / 12.0, 0.005);
  EXPECT_NE(epochOffset(d, 3, 0), epochOffset(d, 4, 0));
  d.epoch_spread_s = 0.0;
  EXPECT_EQ(epochOffset(d, 3, 5), 0.0);
}

// min_initial_margin_deg holds against the cones of the run's own epoch at
// t = 0. The check can fail: the same starts are often within the margin
// of the nominal epoch's cones, which the rejection did not use.
TEST(SkyCampaign, TheStartKeepsTheMarginFromTheDispersedCones) {
  const Scenario nominal = leoDayCampaign({{"montecarlo.min_initial_margin_deg", "10"}});
  const DispersionSpec& d = nominal.montecarlo;
  const double margin = 10.0 / kDegPerRad;
  double smallest = 1e300;
  int close_to_nominal_cones = 0;
  for (long k = 0; k < 40; ++k) {
    const Problem run = disperse(nominal, d, 1, k);
    const sky::SkyState sky0 = kt::ok(nominal.sky->exact(epochOffset(d, 1, k)));
    // The constraint itself: the boresight's angle to each body's direction.
    for (int i = 0; i < run.cones.size(); ++i) {
      const Vec3 b_N = run.initial.R_NB * run.cones[i].g;
      const BodyBinding& bind = run.cone_bodies[static_cast<std::size_t>(i)];
      const double theta = bind.half_angle_rad + (bind.body == sky::Body::Earth ? sky0.earthLimb().rho_rad : 0.0);
      smallest = std::min(smallest, unitAngle(b_N, sky0.body(bind.body).u_N) - theta);
    }
    close_to_nominal_cones += nominal.cones.minAngularMargin(run.initial.R_NB) < margin;
  }
  kt::report("dispersed epoch: smallest start margin, min_initial_margin 10 deg [deg]", smallest * kDegPerRad);
  EXPECT_GE(smallest, margin - 1e-9);
  EXPECT_GT(close_to_nominal_cones, 0);
}

// Each row records its run's epoch: the offset, and the UTC instant that
// replays it ([epoch] utc = epoch_utc); rows do not depend on the threads.
TEST(SkyCampaign, RowsRecordEachRunsEpoch) {
  const Scenario nominal = leoDayCampaign({{"simulation.duration", "20"}});
  const std::vector<McRow> rows = runMonteCarlo(nominal, nominal.montecarlo, 5, 0, 4, 2);
  for (const McRow& r : rows) {
    ASSERT_TRUE(r.epoch_offset_s.has_value());
    EXPECT_EQ(*r.epoch_offset_s, epochOffset(nominal.montecarlo, 5, r.run));
    const sky::Epoch e = kt::ok(sky::Epoch::parse(r.epoch_utc));
    EXPECT_LT(std::abs(ttSeconds(nominal.sky->epoch().tt(*r.epoch_offset_s), e.tt(0.0))), 2e-9) << r.epoch_utc;
  }
  EXPECT_EQ(monteCarloCsv(rows), monteCarloCsv(runMonteCarlo(nominal, nominal.montecarlo, 5, 0, 4, 1)));
  // Without [epoch] the columns are empty.
  const Scenario undated = kt::scenario("example1.toml", {{"simulation.duration", "0.1"}});
  const McRow plain = monteCarloRun(undated, undated.montecarlo, 5, 0);
  EXPECT_FALSE(plain.epoch_offset_s.has_value());
  EXPECT_TRUE(plain.epoch_utc.empty());
}

// ---- the gravity gradient of an orbit, at every RK4 stage -----------------

struct GgState {
  Quat q = Quat::Identity();  // body -> inertial
  Vec3 w = Vec3::Zero();      // [rad/s], body frame
};

// (G1) with the orbit's own r(t): 3 mu/|r|^5 r_B x (J r_B), r_B = R^T r.
Vec3 pointMassGradient(const sky::Orbit& orbit, double t, const Mat3& R_NB, const Mat3& J) {
  const Vec3 r_B = R_NB.transpose() * orbit.at(t).r_N_km;
  const double d = r_B.norm();
  return 3.0 * sky::kMuEarth / (d * d * d * d * d) * r_B.cross(J * r_B);
}

// The body's slopes at t: quaternion kinematics and Euler's equation, with
// the gravity gradient at r(t_gg) (t_gg = t: the orbit's own; t_gg held:
// the wrong model the test must tell apart).
GgState ggSlope(const GgState& x, const Vec3& tau, const sky::Orbit& orbit, double t_gg, const Mat3& J) {
  const Vec3 g = tau + pointMassGradient(orbit, t_gg, x.q.normalized().toRotationMatrix(), J);
  GgState s;
  s.q.coeffs() = (x.q * Quat(0.0, 0.5 * x.w.x(), 0.5 * x.w.y(), 0.5 * x.w.z())).coeffs();
  s.w = J.inverse() * (g - x.w.cross(J * x.w));
  return s;
}

GgState ggAxpy(const GgState& x, double a, const GgState& s) {
  GgState out;
  out.q.coeffs() = x.q.coeffs() + a * s.q.coeffs();
  out.w = x.w + a * s.w;
  return out;
}

// A classical RK4 on the quaternion, n steps over [t0, t0 + T] with the
// torque tau held; the gravity gradient at each stage's time, or held at t0.
GgState ggReference(GgState x, const Vec3& tau, const sky::Orbit& orbit, const Mat3& J, double t0, double T, int n,
                    bool held) {
  const double h = T / n;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * h;
    const auto at = [&](double c) { return held ? t0 : t + c * h; };
    const GgState k1 = ggSlope(x, tau, orbit, at(0.0), J);
    const GgState k2 = ggSlope(ggAxpy(x, 0.5 * h, k1), tau, orbit, at(0.5), J);
    const GgState k3 = ggSlope(ggAxpy(x, 0.5 * h, k2), tau, orbit, at(0.5), J);
    const GgState k4 = ggSlope(ggAxpy(x, h, k3), tau, orbit, at(1.0), J);
    x.q.coeffs() += h / 6.0 * (k1.q.coeffs() + 2.0 * k2.q.coeffs() + 2.0 * k3.q.coeffs() + k4.q.coeffs());
    x.w += h / 6.0 * (k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w);
    x.q.normalize();
  }
  return x;
}

// The simulator's gravity gradient with [orbit]: each control period of a
// run (1 s, one RK4 step) is integrated again by the test's own fine RK4
// (200 steps) from the recorded state, with the recorded torque and the
// closed form of the point-mass gradient at r(t). The run matches it to
// the RK4's own error; a gradient held over the period at the control
// instant's r (the wrong model) misses it by far more, so the check can fail.
TEST(SkyCampaign, TheGravityGradientFollowsTheOrbitAtEveryRk4Stage) {
  // An eccentric orbit (n^2 changes along it) and the LEO star tracker's body.
  const Scenario p = kt::scenario(
      "leo_star_tracker.toml", {{"actuator", "{type = \"ideal\"}"},
                                {"orbit", "{model = \"j2\", a_km = 7500.0, e = 0.1, i_deg = 97.4, raan_deg = 206.0, "
                                          "argp_deg = 30.0, nu_deg = 170.0}"},
                                {"keep_out.2.half_angle_deg", "5"},
                                {"simulation.duration", "60"},
                                {"simulation.control_period", "1"}});
  ASSERT_TRUE(p.sky && p.sky->orbit() && p.disturbance.gravity_gradient);
  const sky::Orbit& orbit = *p.sky->orbit();
  SimulationOptions opt;
  opt.keep_trajectory = true;
  const SimulationResult res = simulate(p, opt);
  ASSERT_GE(res.samples.size(), 61u);
  const Mat3 J = p.inertia_B;
  double err_stage = 0, err_held = 0, err_tau_d = 0, gg_size = 0;
  for (std::size_t k = 0; k + 1 < res.samples.size(); ++k) {
    const TrajectorySample& a = res.samples[k];
    const TrajectorySample& b = res.samples[k + 1];
    const GgState x0{a.q_NB, a.omega_B};
    const GgState fine = ggReference(x0, a.tau, orbit, J, a.t, b.t - a.t, 200, false);
    const GgState held = ggReference(x0, a.tau, orbit, J, a.t, b.t - a.t, 200, true);
    err_stage = std::max(err_stage, (fine.w - b.omega_B).norm());
    err_held = std::max(err_held, (held.w - b.omega_B).norm());
    // The recorded disturbance is the same closed form at the sample.
    const Vec3 g = pointMassGradient(orbit, a.t, a.q_NB.toRotationMatrix(), J);
    err_tau_d = std::max(err_tau_d, (a.tau_d - g).norm());
    gg_size = std::max(gg_size, g.norm());
  }
  kt::report("gravity gradient from the orbit: |d omega| per 1 s period vs fine RK4 [rad/s]", err_stage);
  kt::report("... the same with the gradient held at the control instant [rad/s]", err_held);
  kt::report("... recorded tau_d vs 3 mu/|r|^5 r_B x J r_B, relative", err_tau_d / gg_size);
  EXPECT_GT(gg_size, 1e-6);  // [N*m]: the gradient is there
  EXPECT_LT(err_tau_d, 1e-12 * gg_size);
  EXPECT_LT(err_stage, 1e-13);
  EXPECT_GT(err_held, 100.0 * err_stage);
}

}  // namespace
