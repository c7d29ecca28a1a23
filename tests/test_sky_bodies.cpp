// The Sun, the Moon and the Earth seen from the spacecraft
// (include/keepout/sky/ephemeris.hpp, bodies.hpp; docs/sky.md, "Bodies";
// docs/theory.md, SK5-SK8). Oracles: Meeus' low-precision Sun and truncated
// lunar series with an IAU 1976 precession (tests/sky_oracles.hpp), the
// geometry of the parallax, asin(R_E/|r|), and finite differences in time.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "keepout/sky/bodies.hpp"
#include "keepout/sky/ephemeris.hpp"
#include "keepout/sky/sky_model.hpp"
#include "sky_oracles.hpp"
#include "test_support.hpp"

namespace sky_bodies_test {

using keepout::Vec3;
using keepout::sky::Body;
using keepout::sky::Epoch;
using keepout::sky::Orbit;
using keepout::sky::OrbitModel;
using keepout::sky::SkyModel;
using keepout::sky::SkyState;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Instants over 2020-2040: every 6 hours plus a drifting offset (so the
// samples fall at every time of day), then fixed-seed random ones.
template <typename F>
void over2020to2040(F&& f) {
  const Epoch e = Epoch::parse("2020-01-01T00:00:00Z").value();
  const double span = (Epoch::parse("2041-01-01T00:00:00Z")->tai(0).jd1 - e.tai(0).jd1) * 86400.0;
  for (double t = 0; t < span; t += 6 * 3600.0 + 613.0) f(e, t);
  kt::Rng rng = kt::makeRng(3321);
  for (int k = 0; k < 3000; ++k) f(e, kt::uniform(rng, 0.0, span));
}

TEST(SkyEphemeris, SunDirectionWithinAHundredthOfADegreeOfMeeus) {
  double worst = 0;
  over2020to2040([&](const Epoch& e, double t) {
    const auto sun = keepout::sky::sunGeocentric(e.tdb(t));
    const auto tt = e.tt(t);
    worst = std::max(worst, angle(sun.r_N_km, sky_oracle::sunDirection(tt.jd1 + tt.jd2)));
    const double au = sun.r_N_km.norm() / keepout::sky::kAu;
    ASSERT_GT(au, 0.9832);  // perihelion and aphelion distances
    ASSERT_LT(au, 1.0168);
    ASSERT_NEAR(sun.v_N_km_s.norm(), 29.78, 0.6);  // the Earth's orbital speed
  });
  kt::report("Sun: largest angle to Meeus' Sun, 2020-2040 [deg]", worst * kDegPerRad);
  EXPECT_LT(worst * kDegPerRad, 0.01);
}

TEST(SkyEphemeris, MoonDirectionWithinTwoHundredthsOfADegreeOfMeeus) {
  double worst = 0;
  over2020to2040([&](const Epoch& e, double t) {
    const auto tt = e.tt(t);
    const auto moon = keepout::sky::moonGeocentric(tt);
    worst = std::max(worst, angle(moon.r_N_km, sky_oracle::moonDirection(tt.jd1 + tt.jd2)));
    ASSERT_GT(moon.r_N_km.norm(), 356000.0);  // perigee and apogee extremes
    ASSERT_LT(moon.r_N_km.norm(), 407000.0);
  });
  kt::report("Moon: largest angle to Meeus' Moon, 2020-2040 [deg]", worst * kDegPerRad);
  EXPECT_LT(worst * kDegPerRad, 0.02);
}

TEST(SkyEphemeris, VelocitiesAreTheDerivativesOfThePositions) {
  // The Sun's from epv00 itself, the Moon's by construction (ephemeris.hpp),
  // against a central difference of the positions over +-60 s. Its error:
  // truncation h^2/6 |d^3r/dt^3| (7e-10 km/s for the Sun, 6e-9 for the Moon)
  // and the series' own rounding over 2h (epv00's positions carry ~4e-6 km
  // of it, moon98's ~2e-7 km, from arguments of 1e2 to 1e4 rad). moon98's
  // own velocity is off by up to 3e-6 km/s (its frame's precession).
  const Epoch e = Epoch::parse("2033-08-09T10:11:12Z").value();
  kt::Rng rng = kt::makeRng(3322);
  const double h = 60.0;
  double sun_worst = 0, moon_worst = 0;
  for (int k = 0; k < 50; ++k) {
    const double t = kt::uniform(rng, 0.0, 3e7);
    const auto sun = [&](double s) { return keepout::sky::sunGeocentric(e.tdb(s)); };
    const auto moon = [&](double s) { return keepout::sky::moonGeocentric(e.tt(s)); };
    const Vec3 sun_fd = (sun(t + h).r_N_km - sun(t - h).r_N_km) / (2 * h);
    const Vec3 moon_fd = (moon(t + h).r_N_km - moon(t - h).r_N_km) / (2 * h);
    sun_worst = std::max(sun_worst, (sun_fd - sun(t).v_N_km_s).norm());
    moon_worst = std::max(moon_worst, (moon_fd - moon(t).v_N_km_s).norm());
  }
  kt::report("Sun: velocity - difference of positions [km/s]", sun_worst);
  kt::report("Moon: velocity - difference of positions [km/s]", moon_worst);
  EXPECT_LT(sun_worst, 1e-7);   // of 30 km/s
  EXPECT_LT(moon_worst, 2e-8);  // of 1 km/s
}

// A circular LEO orbit whose position at t = 0 is perpendicular to the
// Moon's direction then.
Orbit orbitAcrossTheMoon(const Epoch& e, double radius_km) {
  const Vec3 m = keepout::sky::moonGeocentric(e.tt(0)).r_N_km.normalized();
  const Vec3 r = radius_km * m.cross(Vec3::UnitZ()).normalized();
  const Vec3 v = std::sqrt(keepout::sky::kMuEarth / radius_km) * m;
  return Orbit::fromState(OrbitModel::Kepler, r, v).value();
}

TEST(SkyBodies, MoonParallaxIsTheGeometryOfTheOffset) {
  const Epoch e = Epoch::parse("2027-06-01T00:00:00Z").value();
  const double radius = keepout::sky::kEarthRadius + 500.0;
  const SkyModel sky = SkyModel::create(e, orbitAcrossTheMoon(e, radius)).value();
  const SkyState s = sky.exact(0.0).value();
  const Vec3 geo = keepout::sky::moonGeocentric(e.tt(0)).r_N_km;
  // r perpendicular to the Moon: the parallax is atan(|r| / |r_moon|).
  const double parallax = angle(s.body(Body::Moon).u_N, geo);
  EXPECT_NEAR(parallax, std::atan(radius / geo.norm()), 1e-12);
  kt::report("Moon: parallax at 500 km, r across the Moon [deg]", parallax * kDegPerRad);
  EXPECT_GT(parallax * kDegPerRad, 1.0);  // the "up to about 1 deg"
  // The Sun's, by the triangle: s - r has |s| - r.s^ along s^ and |r_perp|
  // across it. At most |r|/|s|, 5e-5 rad.
  const Vec3 sun = keepout::sky::sunGeocentric(e.tdb(0)).r_N_km;
  const Vec3 r = s.spacecraft().r_N_km, along = sun.normalized();
  const double across = (r - r.dot(along) * along).norm();
  EXPECT_NEAR(angle(s.body(Body::Sun).u_N, sun), std::atan2(across, sun.norm() - r.dot(along)), 1e-14);
  EXPECT_LT(angle(s.body(Body::Sun).u_N, sun), radius / sun.norm());
}

// A smooth curve s(t) with its exact derivatives, for directionOf.
struct Curve {
  Vec3 s, ds, dds;
};
Curve curve(double t) {
  return {Vec3(3 + std::cos(t), 2 * std::sin(1.3 * t), 0.5 + t * t),
          Vec3(-std::sin(t), 2.6 * std::cos(1.3 * t), 2 * t),
          Vec3(-std::cos(t), -3.38 * std::sin(1.3 * t), 2.0)};
}

TEST(SkyBodies, DirectionRatesAreFiniteDifferences) {
  const double h = 1e-4;
  for (double t : {-1.0, 0.0, 0.37, 2.5}) {
    const Curve c = curve(t), ca = curve(t + h), cb = curve(t - h);
    const auto d = keepout::sky::directionOf(c.s, c.ds, c.dds);
    const auto da = keepout::sky::directionOf(ca.s, ca.ds, ca.dds);
    const auto db = keepout::sky::directionOf(cb.s, cb.ds, cb.dds);
    EXPECT_NEAR(d.u_N.norm(), 1.0, 1e-15);
    EXPECT_LT(((da.u_N - db.u_N) / (2 * h) - d.du_N).norm(), 1e-8);
    EXPECT_LT(((da.du_N - db.du_N) / (2 * h) - d.ddu_N).norm(), 1e-8);
    EXPECT_NEAR(d.u_N.dot(d.du_N), 0.0, 1e-15);  // a unit vector turns, it does not stretch
  }
}

TEST(SkyBodies, EveryBodysRatesAreFiniteDifferencesOfTheSky) {
  // On an eccentric orbit, so that the limb's rates are not zero: the first
  // and second derivatives of each direction and of the limb radius against
  // central differences, (1) of the per-step sky inside one segment of both
  // knot grids (the interpolant is smooth there), and (2) for the Earth, of
  // the direct sky (the analytic orbit; ERFA's series carry rounding that a
  // short difference would amplify, and their rates are tested above).
  const Epoch e = Epoch::parse("2029-02-03T04:05:06Z").value();
  const Orbit o = Orbit::fromElements(OrbitModel::J2, {9000.0, 0.25, 63.0, 40.0, 10.0, 30.0}).value();
  SkyModel sky = SkyModel::create(e, o).value();
  const double h = 0.1;  // [s]
  auto at = [&](double t) {
    EXPECT_TRUE(sky.update(t).ok());
    return sky.state();
  };
  auto expectRates = [&](const SkyState& s, const SkyState& a, const SkyState& b, Body body, double t) {
    const auto& d = s.body(body);
    const Vec3 du_fd = (a.body(body).u_N - b.body(body).u_N) / (2 * h);
    const Vec3 ddu_fd = (a.body(body).du_N - b.body(body).du_N) / (2 * h);
    EXPECT_LT((du_fd - d.du_N).norm(), 1e-7 * d.du_N.norm()) << toString(body) << " t = " << t;
    EXPECT_LT((ddu_fd - d.ddu_N).norm(), 1e-7 * d.ddu_N.norm()) << toString(body) << " t = " << t;
  };
  // The limb and the Earth's direction are functions of r: exactly in the
  // direct sky, to the interpolation's error (~1e-11 here) in the per-step one.
  auto expectLimb = [&](const SkyState& s, const SkyState& a, const SkyState& b, double t, double of_r) {
    const auto& L = s.earthLimb();
    EXPECT_NEAR((a.earthLimb().rho_rad - b.earthLimb().rho_rad) / (2 * h), L.drho_rad_s, 1e-7 * std::fabs(L.drho_rad_s))
        << t;
    EXPECT_NEAR((a.earthLimb().drho_rad_s - b.earthLimb().drho_rad_s) / (2 * h), L.ddrho_rad_s2,
                1e-7 * std::fabs(L.ddrho_rad_s2))
        << t;
    EXPECT_NEAR(L.rho_rad, std::asin(keepout::sky::kEarthRadius / s.spacecraft().r_N_km.norm()), of_r) << t;
    EXPECT_LT((s.body(Body::Earth).u_N + s.spacecraft().r_N_km.normalized()).norm(), of_r) << t;  // the nadir
  };
  kt::Rng rng = kt::makeRng(3323);
  for (int k = 0; k < 40; ++k) {
    // Mid-segment of the 60 s orbit grid (so inside a 600 s body segment too).
    const double t = 60.0 * static_cast<int>(kt::uniform(rng, 0.0, 1440.0)) + kt::uniform(rng, 10.0, 50.0);
    const SkyState s = at(t), a = at(t + h), b = at(t - h);
    for (Body body : {Body::Sun, Body::Moon, Body::Earth}) expectRates(s, a, b, body, t);
    expectLimb(s, a, b, t, 1e-10);
    const SkyState xs = *sky.exact(t), xa = *sky.exact(t + h), xb = *sky.exact(t - h);
    expectRates(xs, xa, xb, Body::Earth, t);
    expectLimb(xs, xa, xb, t, 1e-15);
  }
}

TEST(SkyBodies, LimbIsStillAtPerigeeAndApogee) {
  // On a Kepler ellipse |r| is extreme there: rho_dot = 0, and rho_ddot
  // has the sign that makes rho largest at perigee.
  const Orbit o = Orbit::fromElements(OrbitModel::Kepler, {9000.0, 0.25, 63.0, 40.0, 10.0, 0.0}).value();
  const auto at = [&](double t) {
    const auto s = o.at(t);
    return keepout::sky::earthLimb(s.r_N_km, s.v_N_km_s, s.a_N_km_s2);
  };
  const auto peri = at(0.0), apo = at(o.period_s() / 2);
  EXPECT_NEAR(peri.drho_rad_s, 0.0, 1e-15);
  EXPECT_NEAR(apo.drho_rad_s, 0.0, 1e-15);
  EXPECT_LT(peri.ddrho_rad_s2, 0.0);
  EXPECT_GT(apo.ddrho_rad_s2, 0.0);
  EXPECT_NEAR(peri.rho_rad, std::asin(keepout::sky::kEarthRadius / 6750.0), 1e-14);
}

}  // namespace sky_bodies_test
