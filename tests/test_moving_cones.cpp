// The laws on cones that a moving sky puts where they are at each instant
// (AttitudeController::setCones, ConeSetT::setMotion): ftsmc-tracking's
// exact time derivatives with accelerating axes and resizing half-angles
// (docs/theory.md, T30-T35) against central differences in time, the
// refusals of setCones, and its extrapolation between calls.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "keepout/control/ftsmc.hpp"
#include "keepout/control/law.hpp"
#include "test_support.hpp"

namespace moving_cones_test {

using namespace keepout;

// A cone on a curved path with a quadratic half-angle: the axis
// y(t) = exp(phi1(t) k1^) exp(phi2(t) k2^) y0, phi_j = a_j t + b_j t^2 / 2,
// so that w = phi1' k1 + phi2' E1 k2 (E1 = exp(phi1 k1^)) changes in size
// and direction (dw/dt = phi1'' k1 + phi2'' E1 k2 + phi1' phi2' k1 x E1 k2),
// and theta(t) = th0 + th1 t + th2 t^2 / 2. The zone as the user states it
// (a keep-in zone's own axis and half-angle).
struct Path {
  Vec3 k1 = Vec3::UnitZ(), k2 = Vec3::UnitX(), y0 = Vec3::UnitX();
  double a1 = 0.0, b1 = 0.0, a2 = 0.0, b2 = 0.0;  // [rad/s], [rad/s^2]
  double th0 = 0.0, th1 = 0.0, th2 = 0.0;          // [rad], [rad/s], [rad/s^2]

  ConeMotion at(double t) const {
    const double p1 = a1 * t + 0.5 * b1 * t * t, p2 = a2 * t + 0.5 * b2 * t * t;
    const double d1 = a1 + b1 * t, d2 = a2 + b2 * t;
    const Mat3 E1 = kt::expq(p1 * k1);
    const Vec3 k2_t = E1 * k2;
    ConeMotion m;
    m.axis = E1 * kt::expq(p2 * k2) * y0;
    m.axis_rate = d1 * k1 + d2 * k2_t;
    m.axis_rate_dot = b1 * k1 + b2 * k2_t + d1 * d2 * k1.cross(k2_t);
    m.half_angle = th0 + th1 * t + 0.5 * th2 * t * t;
    m.half_angle_rate = th1 + th2 * t;
    m.half_angle_accel = th2;
    return m;
  }
};

// A star tracker (+y) away from a Sun and the Earth, an antenna (-z)
// within 70 deg of the Earth: both kinds, two sensors.
struct Sky {
  ConeSet base;
  std::array<Path, 3> paths;

  ConeSet at(double t) const {
    ConeSet s = base;
    for (int i = 0; i < s.size(); ++i) kt::ok(s.setMotion(i, paths[static_cast<std::size_t>(i)].at(t)), "setMotion");
    return s;
  }
};

Sky randomSky(kt::Rng& rng) {
  Sky sky;
  sky.base = kt::conesOn(Vec3(0, 1, 0));
  EXPECT_EQ(kt::ok(sky.base.addSensor(Vec3(0, 0, -1))), 1);
  const Vec3 sun = Vec3(-0.95, 0.25, 0.17).normalized(), earth(0, 0, -1);
  kt::add(sky.base, kt::cone(sun, kt::deg(25)), 0);
  kt::add(sky.base, kt::cone(earth, kt::deg(35)), 0);
  kt::add(sky.base, kt::keepInZone(earth, kt::deg(70)), 1);
  const std::array<Vec3, 3> axes{sun, earth, earth};
  const std::array<double, 3> halves{kt::deg(25), kt::deg(35), kt::deg(70)};
  for (std::size_t i = 0; i < 3; ++i) {
    Path& p = sky.paths[i];
    p.k1 = kt::randomUnit(rng);
    p.k2 = kt::randomUnit(rng);
    p.y0 = axes[i];
    p.a1 = kt::uniform(rng, -0.3, 0.3);
    p.b1 = kt::uniform(rng, -0.2, 0.2);
    p.a2 = kt::uniform(rng, -0.2, 0.2);
    p.b2 = kt::uniform(rng, -0.2, 0.2);
    p.th0 = halves[i];
    p.th1 = kt::uniform(rng, -0.1, 0.1);
    p.th2 = kt::uniform(rng, -0.1, 0.1);
  }
  return sky;
}

constexpr double kAlpha = 20.0;  // barrier weight of the potential-level checks [-]
constexpr double kT0 = 0.7;      // the instant of the checks: not 0, so that t and t - t0 differ [s]

// One draw: the sky, the body turning at w0 (body frame) from R0, the
// desired frame turning at wd (desired frame) from Rd0.
struct Draw {
  Sky sky;
  Mat3 R0, Rd0;
  Vec3 w0, wd;
  AttitudeState x(double tau) const { return {R0 * kt::expq(tau * w0), w0}; }
  AttitudeReference ref(double tau) const { return {Rd0 * kt::expq(tau * wd), wd, Vec3::Zero()}; }
};

// A draw whose start is at least min_margin from every constraint at kT0 (and
// 2h either side, where the differences look).
Draw randomDraw(kt::Rng& rng) {
  Draw d;
  d.sky = randomSky(rng);
  const ConeSet now = d.sky.at(kT0);
  d.Rd0 = kt::expq(kt::randomInBall(rng, 0.3));
  for (;;) {
    d.R0 = kt::randomRotation(rng);
    double worst = INFINITY;  // each cone on its own sensor (kt::minMarginOf takes sensor 0's)
    for (int i = 0; i < now.size(); ++i) worst = std::min(worst, now.margin(i, d.R0));
    if (worst > 2e-2 && 1.0 + (d.Rd0.transpose() * d.R0).trace() > 0.1) break;
  }
  d.w0 = kt::uniform(rng, 0.0, 0.3) * kt::randomUnit(rng);
  d.wd = kt::uniform(rng, 0.0, 0.3) * kt::randomUnit(rng);
  return d;
}

struct AtTime {
  Mat3 R_DB;
  PotentialEval p;
  Vec3 nu, e_w, er_dot;
  double psi_dot = 0.0;
  TrackingShift shift;
};

// The potential and the tracking law's rates at kT0 + tau, each from its
// own instant's cones and state (what ftsmc-tracking forms in update).
AtTime evaluateAt(const Draw& d, double tau) {
  AtTime a;
  const AttitudeState x = d.x(tau);
  const AttitudeReference r = d.ref(tau);
  a.R_DB = r.R_ND.transpose() * x.R_NB;
  a.p = evaluatePotential(a.R_DB, d.sky.at(kT0 + tau).inFrame(r.R_ND), kAlpha, true, true);
  a.nu = a.R_DB.transpose() * d.wd;
  a.e_w = d.w0 - a.nu;
  a.er_dot = a.p.erRate(a.e_w) + a.p.erRateAxes(a.nu) + a.p.erRateOwnAxes();
  a.psi_dot = a.e_w.dot(a.p.e_r) + a.nu.dot(a.p.e_b) + a.p.psiRateOwnAxes();
  a.shift = trackingShift(a.p, a.e_w, a.nu, a.nu.cross(a.e_w), a.er_dot, 0.5);
  return a;
}

// dPsi/dt, de_r/dt, d sigma/dt and d kappa/dt with moving, accelerating
// and resizing cones, against fourth-order central differences in time.
TEST(MovingCones, TrackingRatesMatchCentralDifferencesInTime) {
  kt::Rng rng = kt::makeRng(3301);
  double worst_er = 0.0, worst_psi = 0.0, worst_sigma = 0.0, worst_kappa = 0.0;
  double share_theta = 0.0, share_wdot = 0.0;
  int tried = 0;
  for (int k = 0; k < 200; ++k) {
    const Draw d = randomDraw(rng);
    const AtTime a = evaluateAt(d, 0.0);
    if (a.p.status != DomainStatus::Ok) continue;
    const double h = 1e-4;
    const Vec3 er_fd = kt::centralDiff4([&](double t) { return evaluateAt(d, t).p.e_r; }, h);
    const double psi_fd = kt::centralDiff4Scalar([&](double t) { return evaluateAt(d, t).p.psi; }, h);
    const double sigma_fd = kt::centralDiff4Scalar([&](double t) { return evaluateAt(d, t).shift.sigma; }, h);
    const Vec3 kappa_fd = kt::centralDiff4([&](double t) { return evaluateAt(d, t).shift.kappa; }, h);
    worst_er = std::max(worst_er, (er_fd - a.er_dot).norm() / (1.0 + a.er_dot.norm()));
    worst_psi = std::max(worst_psi, std::abs(psi_fd - a.psi_dot) / (1.0 + std::abs(a.psi_dot)));
    worst_sigma = std::max(worst_sigma, std::abs(sigma_fd - a.shift.sigma_dot) / (1.0 + std::abs(a.shift.sigma_dot)));
    worst_kappa = std::max(worst_kappa, (kappa_fd - a.shift.kappa_dot).norm() / (1.0 + a.shift.kappa_dot.norm()));
    // the new terms are not negligible: the half-angles' share of dPsi/dt,
    // the axes' acceleration's of d sigma/dt
    share_theta = std::max(share_theta, std::abs(a.p.psi_x * a.p.Z) / (1.0 + std::abs(a.psi_dot)));
    share_wdot = std::max(share_wdot, std::abs(a.p.psi_x * a.p.B_rho_dot) / (1.0 + std::abs(a.shift.sigma_dot)));
    ++tried;
  }
  kt::report("moving cones: de_r/dt vs FD in time", worst_er);
  kt::report("moving cones: dPsi/dt vs FD in time", worst_psi);
  kt::report("moving cones: dsigma/dt vs FD in time", worst_sigma);
  kt::report("moving cones: dkappa/dt vs FD in time", worst_kappa);
  kt::report("largest share of the half-angles' term in dPsi/dt", share_theta);
  kt::report("largest share of the axes' acceleration in dsigma/dt", share_wdot);
  EXPECT_GE(tried, 150);
  EXPECT_LE(worst_er, 1e-8);
  EXPECT_LE(worst_psi, 1e-8);
  EXPECT_LE(worst_sigma, 1e-8);
  EXPECT_LE(worst_kappa, 1e-8);
  EXPECT_GT(share_theta, 0.05) << "the test must exercise the half-angles' rates";
  EXPECT_GT(share_wdot, 0.01) << "the test must exercise dw/dt";
}

FtsmcConfig trackingConfig() {
  FtsmcConfig c = withFtsmcVariant(FtsmcConfig{}, LawKind::FtsmcTracking);
  c.alpha = kAlpha;
  c.psi_max = 1e3;  // the checks look at the rates, not at the edge of Psi_max
  return c;
}

// The law at kT0 + tau, given the sky's cones at that instant.
template <typename T>
ControlOutputT<T> lawAt(FtsmcLaw<T> law, const Draw& d, double tau) {
  kt::ok(law.setCones(d.sky.at(kT0 + tau).template cast<T>(), static_cast<T>(kT0 + tau)), "setCones");
  return law.update(d.x(tau).template cast<T>(), d.ref(tau).template cast<T>(), static_cast<T>(kT0 + tau));
}

// Through the law itself: its de_r/dt and rho_dot (which carries dPsi/dt)
// against differences in time of its own e_r and rho, the sky set with
// setCones at each instant; the float law against the double one.
TEST(MovingCones, TheTrackingLawsRatesMatchItsOwnDifferences) {
  kt::Rng rng = kt::makeRng(3302);
  const FtsmcConfig cfg = trackingConfig();
  double worst_er = 0.0, worst_rho = 0.0, worst_float = 0.0;
  int tried = 0;
  for (int k = 0; k < 100; ++k) {
    const Draw d = randomDraw(rng);
    const FtsmcLaw<double> law(cfg, d.sky.base);
    const ControlOutput o = lawAt(law, d, 0.0);
    if (o.diag.status != DomainStatus::Ok) continue;
    const double h = 1e-4;
    const Vec3 er_fd = kt::centralDiff4([&](double t) { return lawAt(law, d, t).diag.e_r; }, h);
    const double rho_fd = kt::centralDiff4Scalar([&](double t) { return lawAt(law, d, t).diag.rho; }, h);
    worst_er = std::max(worst_er, (er_fd - o.diag.e_r_dot).norm() / (1.0 + o.diag.e_r_dot.norm()));
    worst_rho = std::max(worst_rho, std::abs(rho_fd - o.diag.rho_dot) / (1.0 + std::abs(o.diag.rho_dot)));
    const FtsmcLaw<float> law_f(cfg.cast<float>(), d.sky.base.cast<float>());
    const ControlOutput of = lawAt(law_f, d, 0.0).cast<double>();
    ASSERT_EQ(of.diag.status, DomainStatus::Ok);
    worst_float = std::max({worst_float, (of.diag.e_r_dot - o.diag.e_r_dot).norm() / (1.0 + o.diag.e_r_dot.norm()),
                            std::abs(of.diag.rho_dot - o.diag.rho_dot) / (1.0 + std::abs(o.diag.rho_dot))});
    ++tried;
  }
  kt::report("ftsmc-tracking on moving cones: de_r/dt vs FD of its e_r", worst_er);
  kt::report("ftsmc-tracking on moving cones: rho_dot vs FD of its rho", worst_rho);
  kt::report("ftsmc-tracking on moving cones: float rates vs double", worst_float);
  EXPECT_GE(tried, 50);
  EXPECT_LE(worst_er, 1e-8);
  EXPECT_LE(worst_rho, 1e-7);
  EXPECT_LE(worst_float, 1e-3);
}

// The paper's ftsmc reads the cones at the instant: its Psi is the
// potential of the set it was given.
TEST(MovingCones, ThePapersLawUsesTheConesItIsGiven) {
  kt::Rng rng = kt::makeRng(3303);
  const Draw d = randomDraw(rng);
  FtsmcLaw<double> law(withFtsmcVariant(FtsmcConfig{}, LawKind::Ftsmc), d.sky.base);
  const ConeSet now = d.sky.at(kT0);
  kt::ok(law.setCones(now, kT0), "setCones");
  const ControlOutput o = law.update(d.x(0.0), d.ref(0.0), kT0);
  const Mat3 R_ND = d.ref(0.0).R_ND;
  const PotentialEval p = evaluatePotential(R_ND.transpose() * d.R0, now.inFrame(R_ND), law.config().alpha, true, false);
  ASSERT_EQ(p.status, DomainStatus::Ok);
  EXPECT_EQ(o.diag.psi, p.psi);
  FtsmcLaw<double> as_built(withFtsmcVariant(FtsmcConfig{}, LawKind::Ftsmc), d.sky.base);
  EXPECT_NE(o.diag.psi, as_built.update(d.x(0.0), d.ref(0.0), kT0).diag.psi)
      << "the given cones must differ from the built ones for the check to mean something";
}

// Between two calls each axis turns at its rate from the instant it was
// set (T35): an update at t0 + dt sees the set's atTime(dt).
TEST(MovingCones, BetweenCallsTheAxesTurnFromTheirInstant) {
  kt::Rng rng = kt::makeRng(3304);
  const Draw d = randomDraw(rng);
  FtsmcLaw<double> law(trackingConfig(), d.sky.base);
  const ConeSet now = d.sky.at(kT0);
  kt::ok(law.setCones(now, kT0), "setCones");
  const double dt = 0.01;  // the axes turn at most 5e-3 rad: the start stays admissible
  const ControlOutput o = law.update(d.x(0.0), d.ref(0.0), kT0 + dt);
  const Mat3 R_ND = d.ref(0.0).R_ND;
  const PotentialEval p = evaluatePotential(R_ND.transpose() * d.R0, now.atTime(dt).inFrame(R_ND), kAlpha, true, false);
  ASSERT_EQ(p.status, DomainStatus::Ok);
  EXPECT_EQ(o.diag.psi, p.psi);
  EXPECT_EQ(law.conesTime(), kT0);
}

// A set of another shape is refused, and the law is unchanged: the same
// torque, bit for bit, as before the call.
TEST(MovingCones, ASetOfAnotherShapeIsRefusedAndTheLawUnchanged) {
  kt::Rng rng = kt::makeRng(3305);
  const Draw d = randomDraw(rng);
  FtsmcLaw<double> law(trackingConfig(), d.sky.base);
  kt::ok(law.setCones(d.sky.at(kT0), kT0), "setCones");
  const ControlOutput before = law.update(d.x(0.0), d.ref(0.0), kT0);
  ASSERT_EQ(before.diag.status, DomainStatus::Ok);
  const ConeSet good = d.sky.at(kT0 + 0.1);

  ConeSet fewer = kt::conesOn(Vec3(0, 1, 0));
  kt::ok(fewer.addSensor(Vec3(0, 0, -1)));
  kt::add(fewer, good[0], 0);
  kt::add(fewer, good[1], 0);
  ConeSet kind = fewer;  // the third cone a keep-out cone where the law's is a keep-in zone
  kt::add(kind, kt::cone(Vec3(0, 0, -1), kt::deg(70)), 1);
  ConeSet sensor = fewer;  // the third on the tracker
  kt::add(sensor, good[2], 0);
  ConeSet bore = good;
  kt::ok(bore.setSensor(1, Vec3(0, 0.1, -1)));
  struct Case {
    const ConeSet* set;
    double t;
    const char* message;
  };
  const Case cases[] = {
      {&fewer, kT0, "setCones: the set must hold as many cones as the law was built with"},
      {&kind, kT0, "setCones: a cone's kind or sensor differs from the law's"},
      {&sensor, kT0, "setCones: a cone's kind or sensor differs from the law's"},
      {&bore, kT0, "setCones: a sensor's boresight differs from the law's"},
      {&good, NAN, "setCones: the time must be finite"},
  };
  for (const Case& c : cases) {
    const Status s = law.setCones(*c.set, c.t);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, ErrorCode::InvalidArgument);
    EXPECT_STREQ(s.error().message, c.message);
    const ControlOutput after = law.update(d.x(0.0), d.ref(0.0), kT0);
    EXPECT_EQ(after.tau_B, before.tau_B) << c.message;
    EXPECT_EQ(law.conesTime(), kT0);
  }
}

// Every law takes the sky's cones through the interface, in double and in
// float; geometric-pd, which ignores the cones, accepts any set.
TEST(MovingCones, EveryLawTakesTheSkysCones) {
  kt::Rng rng = kt::makeRng(3306);
  const Draw d = randomDraw(rng);
  const ConeSet now = d.sky.at(kT0);
  const ConeSet other = kt::conesOn(Vec3(1, 0, 0));
  for (const ScalarKind scalar : {ScalarKind::Double, ScalarKind::Float}) {
    for (const LawKind kind : kAllLaws) {
      ControllerSpec spec;
      spec.law = kind;
      spec.scalar = scalar;
      std::unique_ptr<AttitudeController> c = kt::ok(makeController(spec, d.sky.base));
      EXPECT_TRUE(c->setCones(now, kT0)) << toString(kind);
      const ControlOutput o = c->update(d.x(0.0), d.ref(0.0), kT0);
      EXPECT_TRUE(o.tau_B.allFinite()) << toString(kind);
      EXPECT_EQ(static_cast<bool>(c->setCones(other, kT0)), kind == LawKind::GeometricPd) << toString(kind);
    }
  }
}

}  // namespace moving_cones_test
