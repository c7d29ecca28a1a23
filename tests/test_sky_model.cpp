// The per-step sky (include/keepout/sky/sky_model.hpp; docs/sky.md, "The
// per-step model"; docs/theory.md, SK9). Oracle: the direct evaluation,
// SkyModel::exact (ERFA and the analytic orbit at t itself), over a day,
// at and across every knot, and on the most eccentric orbit allowed; the
// cache's history independence against fresh models; the leap second.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "keepout/sky/constants.hpp"
#include "keepout/sky/sky_model.hpp"
#include "test_support.hpp"

namespace sky_model_test {

using keepout::Vec3;
using keepout::sky::Body;
using keepout::sky::Epoch;
using keepout::sky::Orbit;
using keepout::sky::OrbitModel;
using keepout::sky::SkyModel;
using keepout::sky::SkyOptions;
using keepout::sky::SkyState;

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Epoch epoch2027() { return Epoch::parse("2027-06-01T00:00:00Z").value(); }
Orbit sso() { return Orbit::circular(OrbitModel::J2, 500.0, 97.4, 30.0, 0.0).value(); }

// The worst errors of the interpolated sky against the direct one.
struct Errors {
  double direction[3] = {0, 0, 0};  // [rad]
  double rate[3] = {0, 0, 0};       // [rad/s]
  double accel[3] = {0, 0, 0};      // [rad/s^2]
  double limb = 0, limb_rate = 0, limb_accel = 0, r_km = 0;

  void add(const SkyState& s, const SkyState& x) {
    for (int b = 0; b < 3; ++b) {
      const auto p = s.body(static_cast<Body>(b)), q = x.body(static_cast<Body>(b));
      direction[b] = std::max(direction[b], angle(p.u_N, q.u_N));
      rate[b] = std::max(rate[b], (p.du_N - q.du_N).norm());
      accel[b] = std::max(accel[b], (p.ddu_N - q.ddu_N).norm());
    }
    limb = std::max(limb, std::fabs(s.earthLimb().rho_rad - x.earthLimb().rho_rad));
    limb_rate = std::max(limb_rate, std::fabs(s.earthLimb().drho_rad_s - x.earthLimb().drho_rad_s));
    limb_accel = std::max(limb_accel, std::fabs(s.earthLimb().ddrho_rad_s2 - x.earthLimb().ddrho_rad_s2));
    r_km = std::max(r_km, (s.spacecraft().r_N_km - x.spacecraft().r_N_km).norm());
  }
  void report(const char* what) const {
    const std::string w(what);
    const char* names[3] = {"Sun", "Moon", "Earth"};
    for (int b = 0; b < 3; ++b) {
      kt::report((w + ": " + names[b] + " direction [rad]").c_str(), direction[b]);
      kt::report((w + ": " + names[b] + " rate [rad/s]").c_str(), rate[b]);
      kt::report((w + ": " + names[b] + " 2nd derivative [rad/s^2]").c_str(), accel[b]);
    }
    kt::report((w + ": limb radius [rad]").c_str(), limb);
    kt::report((w + ": limb rate [rad/s]").c_str(), limb_rate);
    kt::report((w + ": r_N [km]").c_str(), r_km);
  }
  void expectBelow(double dir, double rate_bound, double accel_bound) const {
    for (int b = 0; b < 3; ++b) {
      EXPECT_LT(direction[b], dir) << b;
      EXPECT_LT(rate[b], rate_bound) << b;
      EXPECT_LT(accel[b], accel_bound) << b;
    }
    EXPECT_LT(limb, dir);
    EXPECT_LT(limb_rate, rate_bound);
    EXPECT_LT(limb_accel, accel_bound);
  }
};

TEST(SkyModel, InterpolationErrorOverADayIsFarBelowAMicroradian) {
  SkyModel sky = SkyModel::create(epoch2027(), sso()).value();
  Errors err;
  double unit = 0, turn = 0;
  for (double t = 0; t <= 86400.0; t += 9.7) {  // 8900 samples, none on a knot's phase twice
    ASSERT_TRUE(sky.update(t).ok());
    err.add(sky.state(), *sky.exact(t));
    for (Body b : {Body::Sun, Body::Moon, Body::Earth}) {
      const auto d = sky.state().body(b);
      unit = std::max(unit, std::fabs(d.u_N.norm() - 1.0));
      turn = std::max(turn, std::fabs(d.u_N.dot(d.du_N)));
    }
  }
  err.report("a day, default knots");
  // The directions are unit, and their rates perpendicular, to the
  // interpolation's error (sky_model.hpp).
  kt::report("a day: largest | |u| - 1 |", unit);
  kt::report("a day: largest |u . du/dt| [1/s]", turn);
  EXPECT_LT(unit, 1e-11);
  EXPECT_LT(turn, 1e-13);
  err.expectBelow(1e-9, 1e-12, 1e-12);  // the issue asks for 1e-6 rad
}

TEST(SkyModel, InterpolationErrorAtAndAcrossEveryKnot) {
  SkyModel sky = SkyModel::create(epoch2027(), sso()).value();
  const SkyOptions o = sky.options();
  Errors err;
  double jump_u = 0, jump_du = 0;
  for (int k = 1; k <= 300; ++k) {
    // The sky's knots (every 30 s) and the ephemeris' (every 600 s) among them.
    const double knot = k * o.knot_s;
    for (double dt : {-1e-6, 0.0, 1e-6, 0.5 * o.knot_s}) {
      ASSERT_TRUE(sky.update(knot + dt).ok());
      err.add(sky.state(), *sky.exact(knot + dt));
    }
    // Continuity: the two segments meet with equal directions and rates.
    SkyModel left = sky, right = sky;
    ASSERT_TRUE(left.update(std::nextafter(knot, 0.0)).ok());
    ASSERT_TRUE(right.update(knot).ok());
    for (int b = 0; b < 3; ++b) {
      const auto p = left.state().body(static_cast<Body>(b)), q = right.state().body(static_cast<Body>(b));
      jump_u = std::max(jump_u, angle(p.u_N, q.u_N));
      jump_du = std::max(jump_du, (p.du_N - q.du_N).norm());
    }
  }
  err.report("at knots");
  err.expectBelow(1e-9, 1e-12, 1e-12);
  kt::report("largest jump of a direction across a knot [rad]", jump_u);
  kt::report("largest jump of a direction rate across a knot [rad/s]", jump_du);
  EXPECT_LT(jump_u, 1e-13);
  EXPECT_LT(jump_du, 1e-15);
}

TEST(SkyModel, InterpolationErrorOnTheMostEccentricOrbitAtPerigee) {
  // Perigee 10 km above the surface and apogee at the Hill-sphere limit:
  // the fastest motion any orbit of the domain has (11.2 km/s at perigee).
  const double rp = keepout::sky::kEarthRadius + 10.0, ra = 0.999 * keepout::sky::kMaxApogee_km;
  const double a = 0.5 * (rp + ra), e = (ra - rp) / (ra + rp);
  const auto made = Orbit::fromElements(OrbitModel::J2, {a, e, 35.0, 0.0, 0.0, 0.0});
  ASSERT_TRUE(made.ok()) << made.error().message;
  const Orbit o = *made;
  for (double knot : {30.0, 60.0}) {
    SkyModel sky = SkyModel::create(epoch2027(), o, SkyOptions{600.0, knot}).value();
    Errors err;
    for (double t = -1500.0; t <= 1500.0; t += 1.3) {
      ASSERT_TRUE(sky.update(t).ok());
      err.add(sky.state(), *sky.exact(t));
    }
    err.report(knot == 30.0 ? "perigee of e = 0.99, 30 s knots" : "perigee of e = 0.99, 60 s knots");
    EXPECT_LT(err.direction[2], 1e-6);
    EXPECT_LT(err.limb, 1e-6);
  }
}

TEST(SkyModel, TheLargestBodyKnotsStayFarBelowAMicroradian) {
  SkyModel sky = SkyModel::create(epoch2027(), sso(), SkyOptions{3600.0, 30.0}).value();
  Errors err;
  for (double t = 0; t <= 86400.0; t += 97.0) {
    ASSERT_TRUE(sky.update(t).ok());
    err.add(sky.state(), *sky.exact(t));
  }
  err.report("a day, 3600 s body knots");
  EXPECT_LT(err.direction[0], 1e-8);
  EXPECT_LT(err.direction[1], 1e-8);
}

bool sameBits(const SkyState& a, const SkyState& b) {
  const auto& x = a.jet;
  const auto& y = b.jet;
  const std::size_t n = sizeof(double) * keepout::sky::SkyStack::SizeAtCompileTime;
  return std::memcmp(x.x.data(), y.x.data(), n) == 0 && std::memcmp(x.dx.data(), y.dx.data(), n) == 0 &&
         std::memcmp(x.ddx.data(), y.ddx.data(), n) == 0;
}

TEST(SkyModel, TheStateAtTDoesNotDependOnTheTimesBefore) {
  const SkyModel fresh = SkyModel::create(epoch2027(), sso()).value();
  std::vector<double> times;
  for (double t = 0; t < 4000.0; t += 0.01 * 137) times.push_back(t);  // forward, across knots
  SkyModel forward = fresh;
  std::vector<SkyState> seen;
  for (double t : times) {
    ASSERT_TRUE(forward.update(t).ok());
    seen.push_back(forward.state());
  }
  // The same times in a random order (backwards jumps included), and each
  // from a model that saw nothing before: bit for bit the same.
  kt::Rng rng = kt::makeRng(3331);
  std::vector<std::size_t> order(times.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  SkyModel shuffled = fresh;
  for (std::size_t i : order) {
    ASSERT_TRUE(shuffled.update(times[i]).ok());
    ASSERT_TRUE(sameBits(shuffled.state(), seen[i])) << "t = " << times[i];
    SkyModel alone = fresh;
    ASSERT_TRUE(alone.update(times[i]).ok());
    ASSERT_TRUE(sameBits(alone.state(), seen[i])) << "t = " << times[i];
  }
}

TEST(SkyModel, WithoutAnOrbitTheSkyIsGeocentric) {
  SkyModel sky = SkyModel::create(epoch2027(), std::nullopt).value();
  for (double t : {0.0, 1234.5, 86400.0}) {
    ASSERT_TRUE(sky.update(t).ok());
    const SkyState& s = sky.state();
    EXPECT_FALSE(s.has_orbit);
    EXPECT_EQ(s.body(Body::Earth).u_N, Vec3::Zero());
    EXPECT_EQ(s.spacecraft().r_N_km, Vec3::Zero());
    EXPECT_EQ(s.earthLimb().rho_rad, 0.0);
    const Vec3 sun = keepout::sky::sunGeocentric(sky.epoch().tdb(t)).r_N_km;
    EXPECT_LT(angle(s.body(Body::Sun).u_N, sun), 1e-12);
  }
}

TEST(SkyModel, ALeapSecondInsideARunIsOneMoreSecondOfT) {
  // Two seconds of t from 2016-12-31T23:59:59 is 2017-01-01T00:00:00: the
  // Moon (the fastest body) there agrees with a run that starts then.
  SkyModel before = SkyModel::create(Epoch::parse("2016-12-31T23:59:59Z").value(), std::nullopt).value();
  SkyModel after = SkyModel::create(Epoch::parse("2017-01-01T00:00:00Z").value(), std::nullopt).value();
  ASSERT_TRUE(before.update(2.0).ok());
  ASSERT_TRUE(after.update(0.0).ok());
  const double gap = angle(before.state().body(Body::Moon).u_N, after.state().body(Body::Moon).u_N);
  EXPECT_LT(gap, 1e-12);
  // One second off would be the Moon's own motion in a second, 2.7e-6 rad.
  ASSERT_TRUE(before.update(1.0).ok());
  EXPECT_GT(angle(before.state().body(Body::Moon).u_N, after.state().body(Body::Moon).u_N), 1e-6);
}

TEST(SkyModel, RefusesBadKnotsAndTimes) {
  const Epoch e = epoch2027();
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{0.5, 30.0}).ok());
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{4000.0, 30.0}).ok());
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{std::nan(""), 30.0}).ok());
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{600.0, 61.0}).ok());
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{600.0, 0.0}).ok());
  EXPECT_FALSE(SkyModel::create(e, sso(), SkyOptions{600.0, 35.0}).ok());  // 600/35 is not whole
  EXPECT_TRUE(SkyModel::create(e, sso(), SkyOptions{600.0, 7.5}).ok());
  SkyModel sky = SkyModel::create(e, sso()).value();
  ASSERT_TRUE(sky.update(10.0).ok());
  const SkyState kept = sky.state();
  for (double t : {std::nan(""), std::numeric_limits<double>::infinity(), 1e10, -1e10}) {
    const auto s = sky.update(t);
    ASSERT_FALSE(s.ok()) << t;
    EXPECT_NE(std::string(s.error().message).find("finite"), std::string::npos);
    EXPECT_TRUE(sameBits(sky.state(), kept)) << "a refused time changed the state";
    EXPECT_FALSE(sky.exact(t).ok());
  }
}

}  // namespace sky_model_test
