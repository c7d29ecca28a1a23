// Kepler's equation and the analytic orbit (include/keepout/sky/kepler.hpp,
// orbit.hpp; docs/theory.md, SK2-SK4). Oracles: the residual of Kepler's
// equation in long double, the period, the energy and the angular momentum
// of the two-body problem, the sun-synchronous node drift (360 deg per
// tropical year) measured from the ascending-node crossings of the orbit
// itself, and finite differences in time.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "keepout/sky/constants.hpp"
#include "keepout/sky/kepler.hpp"
#include "keepout/sky/orbit.hpp"
#include "keepout/tolerances.hpp"
#include "test_support.hpp"

namespace sky_orbit_test {

using keepout::Vec3;
using keepout::sky::Orbit;
using keepout::sky::OrbitElements;
using keepout::sky::OrbitModel;
using keepout::sky::OrbitState;
constexpr double kPi = std::numbers::pi;
constexpr double kMu = keepout::sky::kMuEarth;
constexpr double kRE = keepout::sky::kEarthRadius;

Orbit orbitOf(OrbitModel m, const OrbitElements& el) {
  auto o = Orbit::fromElements(m, el);
  EXPECT_TRUE(o.ok()) << (o.ok() ? "" : o.error().message);
  return o.ok() ? *o : *Orbit::circular(m, 500.0, 0.0, 0.0, 0.0);
}

// A spread of orbits: LEO, sun-synchronous, Molniya, GTO, an eccentric
// low-perigee one and a near-equatorial GEO.
std::vector<OrbitElements> someOrbits() {
  return {{kRE + 500.0, 0.0, 97.4, 30.0, 0.0, 10.0},        {kRE + 420.0, 0.0005, 51.6, 120.0, 80.0, 200.0},
          {26600.0, 0.74, 63.4, 250.0, 270.0, 5.0},          {24396.0, 0.7306, 27.0, 10.0, 178.0, 90.0},
          {(kRE + 200.0) / 0.1, 0.9, 40.0, 300.0, 45.0, 1.0}, {42164.0, 0.0002, 0.05, 75.0, 10.0, 300.0}};
}

// E - sin E in long double from its alternating series (small E) or
// directly: the oracle's residual keeps its precision where the double
// formula would cancel.
long double eMinusSin(long double E) {
  if (E > 0.5L) return E - sinl(E);
  long double term = E * E * E / 6.0L, sum = 0.0L;
  for (int k = 1; std::fabs(static_cast<double>(term)) > 1e-40; ++k) {
    sum += term;
    term *= -E * E / ((2.0L * k + 2.0L) * (2.0L * k + 3.0L));
  }
  return sum;
}

TEST(SkyKepler, MachinePrecisionOverEveryEccentricity) {
  const double es[] = {0.0, 1e-12, 1e-6, 1e-3, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999, 0.9999, 1 - 1e-6, 1 - 1e-9};
  kt::Rng rng = kt::makeRng(3311);
  int most = 0;
  double worst = 0;
  for (double e : es) {
    for (int k = 0; k <= 3000; ++k) {
      // M from 1e-300 up to pi, log-spaced, then random in [0, pi].
      const double M = k < 2000 ? std::min(kPi, std::pow(10.0, -300.0 + 300.5 * k / 1999.0)) : kt::uniform(rng, 0.0, kPi);
      const auto s = keepout::sky::solveKepler(M, e);
      most = std::max(most, s.iterations);
      // The error of E from the long-double residual over f'(E).
      const long double E = s.E;
      const long double res = (1.0L - e) * E + e * eMinusSin(E) - M;
      const long double df = (1.0L - e) + 2.0L * e * sinl(E / 2) * sinl(E / 2);
      const double err = static_cast<double>(std::fabs(res / df)) / std::max(s.E, 1e-300);
      worst = std::max(worst, err);
      ASSERT_LE(err, 8 * std::numeric_limits<double>::epsilon()) << "e = " << e << ", M = " << M;
      ASSERT_NEAR(s.sin_E, std::sin(s.E), 0.0);
    }
  }
  kt::report("Kepler: largest relative error of E (long-double residual)", worst);
  kt::report("Kepler: most Newton steps", most);
  EXPECT_LE(most, 8);  // tolerances.hpp's statement
  EXPECT_LT(most, keepout::tol::kKeplerMaxIterations);
}

TEST(SkyKepler, OddAndPeriodicInM) {
  kt::Rng rng = kt::makeRng(3312);
  for (int k = 0; k < 500; ++k) {
    const double e = kt::uniform(rng, 0.0, 0.95), M = kt::uniform(rng, -kPi, kPi);
    const auto a = keepout::sky::solveKepler(M, e), b = keepout::sky::solveKepler(-M, e);
    EXPECT_EQ(a.E, -b.E);
    const auto c = keepout::sky::solveKepler(M + 2 * kPi * 7, e);  // seven turns later: the same point
    EXPECT_NEAR(c.sin_E, a.sin_E, 1e-13);
    EXPECT_NEAR(c.cos_E, a.cos_E, 1e-13);
  }
}

TEST(SkyOrbit, KeplerReturnsToItsStartAfterOnePeriod) {
  double worst = 0;
  for (const auto& el : someOrbits()) {
    const Orbit o = orbitOf(OrbitModel::Kepler, el);
    const double T = 2 * kPi * std::sqrt(el.a_km * el.a_km * el.a_km / kMu);  // Kepler's third law
    EXPECT_NEAR(o.period_s(), T, 1e-12 * T);
    const OrbitState s0 = o.at(0.0);
    for (int turns : {1, 10}) {
      const OrbitState s1 = o.at(turns * T);
      const double dr = (s1.r_N_km - s0.r_N_km).norm() / s0.r_N_km.norm();
      const double dv = (s1.v_N_km_s - s0.v_N_km_s).norm() / s0.v_N_km_s.norm();
      EXPECT_LT(dr, 1e-9) << "a = " << el.a_km << " e = " << el.e << " turns " << turns;
      EXPECT_LT(dv, 1e-9) << "a = " << el.a_km << " e = " << el.e << " turns " << turns;
      if (turns == 1) worst = std::max(worst, dr);
    }
  }
  kt::report("Kepler: largest |r(T) - r(0)|/|r(0)| after one period", worst);
}

TEST(SkyOrbit, KeplerConservesEnergyAndAngularMomentum) {
  double worst = 0;
  for (const auto& el : someOrbits()) {
    const Orbit o = orbitOf(OrbitModel::Kepler, el);
    const OrbitState s0 = o.at(0.0);
    const double E0 = 0.5 * s0.v_N_km_s.squaredNorm() - kMu / s0.r_N_km.norm();
    const Vec3 h0 = s0.r_N_km.cross(s0.v_N_km_s);
    EXPECT_NEAR(E0, -kMu / (2 * el.a_km), 1e-13 * std::fabs(E0));  // vis-viva
    kt::Rng rng = kt::makeRng(3313);
    for (int k = 0; k < 400; ++k) {
      const OrbitState s = o.at(kt::uniform(rng, -30 * 86400.0, 30 * 86400.0));
      const double E = 0.5 * s.v_N_km_s.squaredNorm() - kMu / s.r_N_km.norm();
      worst = std::max(worst, std::fabs(E / E0 - 1));
      EXPECT_LT(std::fabs(E / E0 - 1), 1e-12);
      EXPECT_LT((s.r_N_km.cross(s.v_N_km_s) - h0).norm(), 1e-12 * h0.norm());
      // The acceleration is gravity's.
      const double r = s.r_N_km.norm();
      EXPECT_LT((s.a_N_km_s2 + kMu / (r * r * r) * s.r_N_km).norm(), 1e-13 * kMu / (r * r));
    }
  }
  kt::report("Kepler: largest |E(t)/E(0) - 1| over +-30 days", worst);
}

TEST(SkyOrbit, SunSynchronousInclinationAt500km) {
  const auto i = Orbit::sunSynchronousInclination_rad(500.0);
  ASSERT_TRUE(i.ok());
  EXPECT_NEAR(*i * 180 / kPi, 97.40, 0.01);  // the 97.4 deg
  EXPECT_FALSE(Orbit::sunSynchronousInclination_rad(8000.0).ok());
  EXPECT_FALSE(Orbit::sunSynchronousInclination_rad(-1.0).ok());
}

// The right ascension of the ascending node from the orbit's own positions:
// the node is where r_z crosses zero upwards (bisected), at the longitude
// of r there.
double nodeAfter(const Orbit& o, double t_from, double& t_node) {
  const double step = o.period_s() / 16;
  double a = t_from;
  while (!(o.at(a).r_N_km.z() < 0 && o.at(a + step).r_N_km.z() >= 0)) a += step;
  double b = a + step;
  for (int k = 0; k < 60; ++k) {
    const double m = 0.5 * (a + b);
    (o.at(m).r_N_km.z() < 0 ? a : b) = m;
  }
  t_node = b;
  const Vec3 r = o.at(b).r_N_km;
  return std::atan2(r.y(), r.x());
}

TEST(SkyOrbit, J2NodeDriftOfTheSunSynchronousOrbit) {
  const Orbit o = *Orbit::circular(OrbitModel::J2, 500.0, 97.4, 30.0, 0.0);
  const double target = 360.0 / 365.2421897;  // deg/day: the Sun's mean motion, 0.98565
  double t0 = 0, t1 = 0;
  const double node0 = nodeAfter(o, 0.0, t0);
  const double node1 = nodeAfter(o, 10 * 86400.0, t1);
  double drift = std::remainder(node1 - node0, 2 * kPi) * 180 / kPi / ((t1 - t0) / 86400.0);
  kt::report("J2: node drift of the 500 km, 97.4 deg orbit [deg/day]", drift);
  EXPECT_NEAR(drift, target, 1e-3 * target);
  EXPECT_NEAR(o.raanRate_rad_s() * 86400 * 180 / kPi, target, 1e-3 * target);
  // The drift is prograde (east) for a retrograde orbit and stops at 90 deg.
  EXPECT_LT(Orbit::circular(OrbitModel::J2, 500.0, 51.6, 0, 0)->raanRate_rad_s(), 0.0);
  EXPECT_NEAR(Orbit::circular(OrbitModel::J2, 500.0, 90.0, 0, 0)->raanRate_rad_s(), 0.0, 1e-20);
}

TEST(SkyOrbit, J2RatesAreTheSecularFormulasAndKeplerHasNone) {
  const OrbitElements el{26600.0, 0.74, 63.4349, 250.0, 270.0, 5.0};  // Molniya at the critical inclination
  const Orbit k = orbitOf(OrbitModel::Kepler, el), j = orbitOf(OrbitModel::J2, el);
  EXPECT_EQ(k.raanRate_rad_s(), 0.0);
  EXPECT_EQ(k.argpRate_rad_s(), 0.0);
  EXPECT_EQ(k.meanAnomalyRate_rad_s(), k.keplerMeanMotion_rad_s());
  // There the perigee stands still (5 cos^2 i = 1 at 63.4349 deg).
  EXPECT_LT(std::fabs(j.argpRate_rad_s()), 1e-3 * std::fabs(j.raanRate_rad_s()));
  // The node regresses by the textbook figure for Molniya, about -0.15 deg/day.
  EXPECT_NEAR(j.raanRate_rad_s() * 86400 * 180 / kPi, -0.15, 0.01);
}

TEST(SkyOrbit, VelocityAndAccelerationAreFiniteDifferences) {
  const double h = 1e-2;  // [s]: truncation h^2/6 |r'''| ~ 1e-10 km/s, rounding ~4e-11 km/s
  kt::Rng rng = kt::makeRng(3314);
  for (OrbitModel m : {OrbitModel::Kepler, OrbitModel::J2}) {
    for (const auto& el : someOrbits()) {
      const Orbit o = orbitOf(m, el);
      for (int k = 0; k < 40; ++k) {
        const double t = kt::uniform(rng, -2 * 86400.0, 2 * 86400.0);
        const OrbitState s = o.at(t), a = o.at(t + h), b = o.at(t - h);
        const Vec3 v_fd = (a.r_N_km - b.r_N_km) / (2 * h);
        const Vec3 a_fd = (a.v_N_km_s - b.v_N_km_s) / (2 * h);
        EXPECT_LT((v_fd - s.v_N_km_s).norm(), 1e-8 * s.v_N_km_s.norm()) << "e = " << el.e << " t = " << t;
        EXPECT_LT((a_fd - s.a_N_km_s2).norm(), 1e-7 * s.a_N_km_s2.norm()) << "e = " << el.e << " t = " << t;
      }
    }
  }
}

TEST(SkyOrbit, FromStateReturnsTheStateUnderKepler) {
  kt::Rng rng = kt::makeRng(3315);
  for (const auto& el : someOrbits()) {
    const Orbit o = orbitOf(OrbitModel::Kepler, el);
    const double t0 = kt::uniform(rng, 0.0, 1e5);
    const OrbitState s = o.at(t0);
    const auto p = Orbit::fromState(OrbitModel::Kepler, s.r_N_km, s.v_N_km_s);
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_NEAR(p->semiMajorAxis_km(), el.a_km, 1e-10 * el.a_km);
    EXPECT_NEAR(p->eccentricity(), el.e, 1e-10);
    for (double t : {0.0, 1234.5, 86400.0}) {
      const OrbitState x = o.at(t0 + t), y = p->at(t);
      EXPECT_LT((x.r_N_km - y.r_N_km).norm(), 1e-10 * x.r_N_km.norm()) << "e = " << el.e << " t = " << t;
      EXPECT_LT((x.v_N_km_s - y.v_N_km_s).norm(), 1e-10 * x.v_N_km_s.norm()) << "e = " << el.e;
    }
  }
  // A circular state from e = 0 exactly.
  const double v = std::sqrt(kMu / 7000.0);
  const auto c = Orbit::fromState(OrbitModel::Kepler, Vec3(7000, 0, 0), Vec3(0, v, 0));
  ASSERT_TRUE(c.ok());
  EXPECT_LT(c->eccentricity(), 1e-15);
  EXPECT_NEAR(c->at(c->period_s() / 4).r_N_km.y(), 7000.0, 1e-8);
}

TEST(SkyOrbit, FromStateReturnsTheStateUnderJ2) {
  for (const auto& el : someOrbits()) {
    const OrbitState s = orbitOf(OrbitModel::J2, el).at(777.0);
    const auto p = Orbit::fromState(OrbitModel::J2, s.r_N_km, s.v_N_km_s);
    ASSERT_TRUE(p.ok()) << p.error().message;
    const OrbitState x = p->at(0.0);
    EXPECT_LT((x.r_N_km - s.r_N_km).norm(), 1e-13 * s.r_N_km.norm()) << "e = " << el.e;
    EXPECT_LT((x.v_N_km_s - s.v_N_km_s).norm(), 1e-13 * s.v_N_km_s.norm()) << "e = " << el.e;
  }
}

void expectRefused(const keepout::Result<Orbit>& o, const char* rule) {
  ASSERT_FALSE(o.ok()) << "accepted; expected: " << rule;
  EXPECT_NE(std::string(o.error().message).find(rule), std::string::npos) << o.error().message;
}

TEST(SkyOrbit, RefusesBadElements) {
  const OrbitModel m = OrbitModel::J2;
  expectRefused(Orbit::fromElements(m, {8000, 1.0, 10, 0, 0, 0}), "[0, 1)");
  expectRefused(Orbit::fromElements(m, {8000, 1.5, 10, 0, 0, 0}), "[0, 1)");
  expectRefused(Orbit::fromElements(m, {8000, -0.1, 10, 0, 0, 0}), "[0, 1)");
  expectRefused(Orbit::fromElements(m, {7000, 0.1, 10, 0, 0, 0}), "perigee");  // 6300 km
  expectRefused(Orbit::fromElements(m, {kRE, 0.0, 10, 0, 0, 0}), "perigee");    // on the surface
  expectRefused(Orbit::fromElements(m, {-8000, 0.1, 10, 0, 0, 0}), "positive");
  expectRefused(Orbit::fromElements(m, {2e6, 0.0, 10, 0, 0, 0}), "Hill sphere");
  expectRefused(Orbit::fromElements(m, {8000, 0.0, 180.5, 0, 0, 0}), "[0, 180]");
  expectRefused(Orbit::fromElements(m, {8000, 0.0, -1, 0, 0, 0}), "[0, 180]");
  expectRefused(Orbit::fromElements(m, {8000, 0.0, 10, std::nan(""), 0, 0}), "finite");
  expectRefused(Orbit::fromElements(m, {std::numeric_limits<double>::infinity(), 0.0, 10, 0, 0, 0}), "finite");
  expectRefused(Orbit::circular(m, 0.0, 10, 0, 0), "altitude_km");
  expectRefused(Orbit::circular(m, 0.9e-3, 10, 0, 0), "altitude_km");
  expectRefused(Orbit::fromElements(m, {kRE + 0.9e-3, 0.0, 10, 0, 0, 0}), "1 m");
  expectRefused(Orbit::circular(m, -5.0, 10, 0, 0), "altitude_km");
  expectRefused(Orbit::circular(m, std::nan(""), 10, 0, 0), "altitude_km");
  EXPECT_TRUE(Orbit::circular(m, 1e-3, 10, 0, 0).ok());  // a metre above the surface
}

TEST(SkyOrbit, RefusesBadStates) {
  const OrbitModel m = OrbitModel::Kepler;
  const Vec3 r(7000, 0, 0);
  expectRefused(Orbit::fromState(m, Vec3(std::nan(""), 0, 0), Vec3(0, 7.5, 0)), "finite");
  expectRefused(Orbit::fromState(m, Vec3::Zero(), Vec3(0, 7.5, 0)), "not parallel");
  expectRefused(Orbit::fromState(m, r, Vec3(2, 0, 0)), "not parallel");
  expectRefused(Orbit::fromState(m, r, Vec3(0, 11.0, 0)), "e >= 1");   // escape speed is 10.67 km/s
  expectRefused(Orbit::fromState(m, r, Vec3(0, 10.7, 0)), "e >= 1");
  expectRefused(Orbit::fromState(m, r, Vec3(0, 6.0, 0)), "perigee");   // falls to 3200 km
  expectRefused(Orbit::fromState(m, r, Vec3(0, 10.66, 0)), "Hill sphere");
}

}  // namespace sky_orbit_test
