// Rigid-body dynamics and the RK4 integrator on SO(3) x R^3.
//
// Oracles: conservation of inertial angular momentum and kinetic energy
// (torque-free); the closed-form torque-free motion of an axisymmetric body
// (itself checked against the ODE by central differences); orthogonality of
// R; the convergence order of RK4 against a fine-step reference; the
// disturbance formulas evaluated here.

#include <numbers>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "keepout/dynamics/disturbance.hpp"
#include "keepout/limits.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/simulation/rk4.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

RigidState integrate(const RigidBody& body, RigidState x, const Disturbance& dist, double t_end, double dt,
                     const Vec3& tau = Vec3::Zero()) {
  const long n = std::lround(t_end / dt);
  for (long k = 0; k < n; ++k) x = rk4Step(body, x, tau, dist, k * dt, dt);
  return x;
}

/// Torque-free axisymmetric body, I = diag(It, It, I3), derived by hand:
/// Euler's equations give dw/dt = lambda e3 x w with lambda = (I3 - It)/It w3,
/// so w(t) = exp(t lambda e3^) w0 (w3 constant, the transverse part turning at
/// rate lambda in the body frame). With H_B0 = I w0 and R(t) = R0 exp(t a^) exp(-t lambda e3^),
/// R^T dR/dt = exp(t lambda e3^) a - lambda e3, which equals w(t) iff
/// a = w0 + lambda e3 = H_B0 / It. Equivalently R(t) = exp(t (H_N/It)^) R0 exp(-t lambda e3^):
/// a rotation about the fixed momentum at rate |H|/It.
struct Axisymmetric {
  double It, I3;
  Mat3 R0;
  Vec3 w0;
  double lambda() const { return (I3 - It) / It * w0.z(); }
  Vec3 omega(double t) const {
    const double c = std::cos(lambda() * t), s = std::sin(lambda() * t);
    return Vec3(c * w0.x() - s * w0.y(), s * w0.x() + c * w0.y(), w0.z());
  }
  Mat3 R(double t) const {
    const Vec3 a(w0.x(), w0.y(), I3 / It * w0.z());  // H_B0 / It
    return R0 * kt::expq(t * a) * kt::expq(-t * lambda() * Vec3::UnitZ());
  }
};

}  // namespace

TEST(DynamicsRigidBody, EulerEquationsAndInputChecks) {
  kt::Rng rng = kt::makeRng(401);
  const Mat3 I = kt::fullInertia();
  const RigidBody body = RigidBody::fromInertia(I);
  EXPECT_LE((body.inertiaInverse() * I - Mat3::Identity()).norm(), 1e-15);
  for (int k = 0; k < 100; ++k) {
    const Vec3 w = kt::randomInBall(rng, 2.0), tau = kt::randomInBall(rng, 5.0);
    const Vec3 a = body.angularAcceleration(w, tau);
    // I dw/dt + w x I w = tau
    EXPECT_LE((I * a + w.cross(I * w) - tau).norm(), 1e-13);
    const Mat3 R = kt::randomRotation(rng);
    EXPECT_LE((body.momentumInertial(R, w) - R * I * w).norm(), 1e-13);
    EXPECT_NEAR(body.energy(w), 0.5 * w.dot(I * w), 1e-14);
  }
  EXPECT_THROW(RigidBody::fromInertia(Vec3(1.0, -1.0, 2.0).asDiagonal()), std::invalid_argument);
  Mat3 asym = kt::fullInertia();
  asym(0, 1) += 0.5;
  EXPECT_THROW(RigidBody::fromInertia(asym), std::invalid_argument);
}

// A principal-axes inertia takes RigidBody's diagonal paths, checked against
// the full products I^-1 (tau - w x (I w + h)):
// Euler's form (no stored momentum) to the rounding of either, that is a few
// ulp of |I^-1 tau| + |w|^2 max I / min I, and exactly zero for the symmetric
// axis of an axisymmetric body; the form with h to the bit.
TEST(DynamicsRigidBody, ThePrincipalAxesPathsAgreeWithTheFullProducts) {
  kt::Rng rng = kt::makeRng(403);
  const RigidBody body = RigidBody::fromInertia(Vec3(250.0, 400.0, 300.0).asDiagonal());
  const Mat3& I = body.inertia();
  const Mat3& I_inv = body.inertiaInverse();
  EXPECT_TRUE(I_inv.isDiagonal(0.0));
  double worst = 0.0;  // in units of the scale's ulp
  for (int k = 0; k < 1000; ++k) {
    const Vec3 w = kt::randomInBall(rng, 2.0), tau = kt::randomInBall(rng, 5.0), h = kt::randomInBall(rng, 50.0);
    const Vec3 full = I_inv * (tau - w.cross(I * w));
    const double scale = (I_inv * tau).cwiseAbs().maxCoeff() + w.squaredNorm() * 400.0 / 250.0;
    worst = std::max(worst, (body.angularAcceleration(w, tau) - full).cwiseAbs().maxCoeff() / (scale * 0x1p-52));
    ASSERT_EQ(body.angularAcceleration(w, tau, h), Vec3(I_inv * (tau - w.cross(Vec3(I * w + h))))) << k;
  }
  kt::report("principal axes: Euler's form against the full products [ulp of the scale]", worst);
  EXPECT_LE(worst, 4.0);
  const RigidBody axisym = RigidBody::fromInertia(Vec3(300.0, 300.0, 120.0).asDiagonal());
  for (int k = 0; k < 100; ++k) {
    const Vec3 w = kt::randomInBall(rng, 2.0);
    ASSERT_EQ(axisym.angularAcceleration(w, Vec3::Zero()).z(), 0.0) << "torque-free spin about the symmetry axis";
  }
}

TEST(DynamicsConservation, TorqueFreeMomentumAndEnergy) {
  kt::Rng rng = kt::makeRng(402);
  const RigidBody body = RigidBody::fromInertia(kt::fullInertia());
  double worst_H = 0.0, worst_E = 0.0;
  for (int run = 0; run < 3; ++run) {
    RigidState x;
    x.R_NB = kt::randomRotation(rng);
    x.omega_BN_B = 0.5 * kt::randomUnit(rng);
    const Vec3 H0 = body.momentumInertial(x.R_NB, x.omega_BN_B);
    const double E0 = body.energy(x.omega_BN_B);
    const double dt = 1e-3;
    for (int k = 0; k < 10000; ++k) {  // 10 s
      x = rk4Step(body, x, Vec3::Zero(), Disturbance::none(), k * dt, dt);
      worst_H = std::max(worst_H, (body.momentumInertial(x.R_NB, x.omega_BN_B) - H0).norm() / H0.norm());
      worst_E = std::max(worst_E, std::abs(body.energy(x.omega_BN_B) - E0) / E0);
    }
  }
  kt::report("torque-free |H_N(t) - H_N(0)| / |H_N(0)| over 10 s", worst_H);
  kt::report("torque-free |E(t) - E(0)| / E(0) over 10 s", worst_E);
  EXPECT_LE(worst_H, 1e-10);
  EXPECT_LE(worst_E, 1e-10);
}

TEST(DynamicsAxisymmetric, ClosedFormTorqueFreePrecession) {
  kt::Rng rng = kt::makeRng(403);
  double worst_R = 0.0, worst_w = 0.0, worst_ode = 0.0;
  for (int run = 0; run < 3; ++run) {
    Axisymmetric cf;
    cf.It = 10.0;
    cf.I3 = run == 1 ? 6.0 : 16.0;  // prolate and oblate
    cf.R0 = kt::randomRotation(rng);
    cf.w0 = Vec3(0.3, -0.25, 0.35);
    if (run == 2) cf.w0 = 0.5 * kt::randomUnit(rng);
    const RigidBody body = RigidBody::fromInertia(Vec3(cf.It, cf.It, cf.I3).asDiagonal());

    // first, the closed form solves the ODE: R^T dR/dt = w^ and I dw/dt = -w x I w
    const Mat3 I = body.inertia();
    for (double t : {0.0, 1.7, 5.3, 9.9}) {
      const double h = 1e-4;
      const Mat3 dR = (cf.R(t + h) - cf.R(t - h)) / (2.0 * h);
      const Vec3 dw = (cf.omega(t + h) - cf.omega(t - h)) / (2.0 * h);
      worst_ode = std::max(worst_ode, (cf.R(t).transpose() * dR - hat(cf.omega(t))).norm());
      worst_ode = std::max(worst_ode, (I * dw + cf.omega(t).cross(I * cf.omega(t))).norm());
    }

    RigidState x;
    x.R_NB = cf.R0;
    x.omega_BN_B = cf.w0;
    const double dt = 1e-3;
    for (int k = 1; k <= 10000; ++k) {
      x = rk4Step(body, x, Vec3::Zero(), Disturbance::none(), (k - 1) * dt, dt);
      if (k % 100 == 0) {
        const double t = k * dt;
        worst_R = std::max(worst_R, (x.R_NB - cf.R(t)).norm());
        worst_w = std::max(worst_w, (x.omega_BN_B - cf.omega(t)).norm());
        EXPECT_NEAR(x.omega_BN_B.z(), cf.w0.z(), 1e-13);
      }
    }
  }
  kt::report("closed form satisfies the ODE (FD residual)", worst_ode);
  kt::report("axisymmetric: |R - R_closed| over 10 s, dt = 1e-3", worst_R);
  kt::report("axisymmetric: |w - w_closed| over 10 s, dt = 1e-3", worst_w);
  EXPECT_LE(worst_ode, 1e-8);
  EXPECT_LE(worst_R, 1e-8);
  EXPECT_LE(worst_w, 1e-8);
}

TEST(DynamicsRk4, StaysOrthogonalOverAMillionSteps) {
  const RigidBody body = RigidBody::fromInertia(kt::fullInertia());
  RigidState x;
  x.R_NB = kt::expq(Vec3(0.4, -1.2, 2.0));
  x.omega_BN_B = Vec3(1.0, -0.5, 0.8);  // tumbling
  const Disturbance dist = Disturbance::paper();
  const Vec3 tau(0.05, -0.02, 0.03);
  const auto t0 = std::chrono::steady_clock::now();
  double worst = 0.0;
  const double dt = 1e-3;
  for (long k = 0; k < 1000000; ++k) {
    x = rk4Step(body, x, tau - 0.01 * x.omega_BN_B, dist, k * dt, dt);
    if (k % 1000 == 999) worst = std::max(worst, so3::orthogonalityError(x.R_NB));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  kt::report("||R^T R - I|| over 1e6 RK4 steps", worst);
  kt::report("runtime of 1e6 RK4 steps [s]", secs);
  EXPECT_GT(x.omega_BN_B.norm(), 0.1);  // still tumbling
  EXPECT_LE(worst, 1e-12);
  EXPECT_NEAR(x.R_NB.determinant(), 1.0, 1e-12);
}

TEST(DynamicsRk4, FourthOrderConvergence) {
  const RigidBody body = RigidBody::fromInertia(kt::fullInertia());
  // a smooth time-varying torque, applied as the "disturbance" (stage-time sampled)
  const Disturbance torque = Disturbance::sinusoid(Vec3(2.0, -1.5, 1.0), Vec3(1.3, 0.7, 2.1), Vec3(0.2, 1.0, -0.5));
  RigidState x0;
  x0.R_NB = kt::expq(Vec3(0.3, 0.2, -0.9));
  x0.omega_BN_B = Vec3(0.8, -0.5, 0.6);
  const double T = 4.0, dt0 = 0.1;
  const RigidState ref = integrate(body, x0, torque, T, dt0 / 64.0);  // (dt0/4)/16
  double eR[3], ew[3];
  for (int i = 0; i < 3; ++i) {
    const RigidState x = integrate(body, x0, torque, T, dt0 / std::ldexp(1.0, i));
    eR[i] = (x.R_NB - ref.R_NB).norm();
    ew[i] = (x.omega_BN_B - ref.omega_BN_B).norm();
  }
  for (int i = 0; i < 2; ++i) {
    const double rR = eR[i] / eR[i + 1], rw = ew[i] / ew[i + 1];
    kt::report(("RK4 attitude error ratio, dt/2 step " + std::to_string(i)).c_str(), rR);
    kt::report(("RK4 rate error ratio, dt/2 step " + std::to_string(i)).c_str(), rw);
    EXPECT_GT(rR, 14.0);
    EXPECT_LT(rR, 18.0);
    EXPECT_GT(rw, 14.0);
    EXPECT_LT(rw, 18.0);
  }
  EXPECT_GT(eR[2], 1e-12);  // the errors are truncation, not rounding
}

TEST(DynamicsDisturbance, PaperModelAndBounds) {
  const Disturbance d = Disturbance::paper();
  // 0.5 [sin(pi t/5), cos(pi t/10), sin(pi t/20)]
  auto expect = [&](double t, const Vec3& want) { EXPECT_LE((d.at(t) - want).norm(), 1e-15) << "t = " << t; };
  expect(0.0, Vec3(0.0, 0.5, 0.0));
  expect(2.5, Vec3(0.5, 0.5 * std::sqrt(0.5), 0.5 * 0.38268343236508977));
  expect(5.0, Vec3(0.0, 0.0, 0.5 * std::sqrt(0.5)));
  expect(10.0, Vec3(0.0, -0.5, 0.5));
  expect(25.0 / 3.0, Vec3(0.5 * std::sin(std::numbers::pi * 5.0 / 3.0), 0.5 * std::cos(std::numbers::pi * 5.0 / 6.0),
                          0.5 * std::sin(std::numbers::pi * 5.0 / 12.0)));
  EXPECT_NEAR(d.amplitudeBound(), 0.5 * std::sqrt(3.0), 1e-15);
  const double sb = d.sampledBound(100.0, 0.01);
  EXPECT_LE(sb, d.amplitudeBound());
  EXPECT_GT(sb, 0.7);  // the components nearly peak together within 100 s
  // the other kinds
  const Disturbance s = Disturbance::sinusoid(Vec3(0.3, 0.4, 0.0), Vec3(1.0, 2.0, 3.0), Vec3(0.0, 0.5, 0.0));
  EXPECT_NEAR(s.at(0.7).y(), 0.4 * std::sin(2.0 * 0.7 + 0.5), 1e-16);
  EXPECT_LE(s.sampledBound(50.0, 0.01), s.amplitudeBound());
  EXPECT_NEAR(s.amplitudeBound(), 0.5, 1e-15);
  const Disturbance c = Disturbance::constant(Vec3(0.1, -0.2, 0.2));
  EXPECT_EQ(c.at(3.0), Vec3(0.1, -0.2, 0.2));
  EXPECT_NEAR(c.sampledBound(10.0, 0.1), c.amplitudeBound(), 1e-16);
  EXPECT_EQ(Disturbance::none().at(1.0), Vec3::Zero());
  EXPECT_EQ(Disturbance::none().sampledBound(10.0, 0.1), 0.0);
  // Past limits::kMaxBoundSamples samples, the analytic bound: no cast of
  // 1e23 to long, no 1e12-sample loop, and never below the sampled peak.
  EXPECT_EQ(d.sampledBound(1e20, 1e-3), d.amplitudeBound());
  EXPECT_EQ(s.sampledBound(1e9, 1e-3), s.amplitudeBound());
  EXPECT_LT(d.sampledBound(1000.0, 1e-3), d.amplitudeBound());  // 1e6 samples: still sampled
  // The loader's step resolves the signal: its peak is the 20x finer
  // sampling's to 5e-6 relative, at 1000 samples per shortest period.
  const Disturbance fast = Disturbance::sinusoid(Vec3(0.3, 0.0, 0.2), Vec3(1.0, 50.0, 7.0), Vec3(0.1, 0.0, 2.0));
  EXPECT_DOUBLE_EQ(d.peakResolutionStep(), 10.0 / 1000.0);
  EXPECT_DOUBLE_EQ(fast.peakResolutionStep(), 2.0 * std::numbers::pi / 7000.0);  // the zero-amplitude 50 rad/s axis is ignored
  for (const Disturbance* m : {&d, &fast}) {
    const double h = m->peakResolutionStep();
    // 100 s: the fine sampling stays under limits::kMaxBoundSamples (2.2e6)
    const double coarse = m->sampledBound(100.0, h), fine = m->sampledBound(100.0, h / 20.0);
    ASSERT_LT(100.0 / (h / 20.0), limits::kMaxBoundSamples);
    EXPECT_LE(coarse, fine * (1.0 + 1e-15));
    EXPECT_GE(coarse, fine * (1.0 - 5e-6));
  }
  EXPECT_TRUE(std::isinf(c.peakResolutionStep()) && std::isinf(Disturbance::none().peakResolutionStep()));
  EXPECT_EQ(c.sampledBound(200.0, c.peakResolutionStep()), c.amplitudeBound());
}

// The simulation's stage sampler (one sincos per sinusoid per step) against
// the direct evaluation at t, t + h/2 and t + h, written out here with the
// models' own formulas. The direct arguments (pi t / 5, w t + phi) are
// rounded to an ulp of their size, so the two agree to a few ulp of the
// largest argument, times the amplitude.
TEST(DynamicsDisturbance, StageSamplerMatchesTheDirectEvaluation) {
  kt::Rng rng = kt::makeRng(41);
  const Vec3 amp(0.3, 0.05, 0.2), w(1.0, 50.0, 0.07), phi(0.1, -2.0, 3.0);
  const Disturbance models[] = {Disturbance::paper(), Disturbance::sinusoid(amp, w, phi),
                                Disturbance::constant(Vec3(0.1, -0.2, 0.3)), Disturbance::none()};
  const auto direct = [&](const Disturbance& d, double t) -> Vec3 {
    switch (d.kind) {
      case DisturbanceKind::Paper:
        return 0.5 * Vec3(std::sin(std::numbers::pi * t / 5.0), std::cos(std::numbers::pi * t / 10.0), std::sin(std::numbers::pi * t / 20.0));
      case DisturbanceKind::Sinusoid:
        return Vec3(amp.x() * std::sin(w.x() * t + phi.x()), amp.y() * std::sin(w.y() * t + phi.y()),
                    amp.z() * std::sin(w.z() * t + phi.z()));
      case DisturbanceKind::Constant: return d.vector;
      case DisturbanceKind::None: return Vec3::Zero();
    }
    return Vec3::Constant(NAN);
  };
  double worst = 0.0;
  for (const Disturbance& d : models)
    for (double h : {1e-4, 1e-3, 0.01, 0.1}) {
      const DisturbanceSampler sampler(d, h);
      for (int k = 0; k < 2000; ++k) {
        const double t = k < 1000 ? kt::uniform(rng, 0.0, 400.0) : std::pow(10.0, kt::uniform(rng, -3.0, 5.0));
        const StageTorques got = sampler.at(t);
        const double scale = 1.0 + std::max(std::numbers::pi / 5.0, 50.0) * (t + h) + 3.0;  // the largest argument [rad]
        const double err = std::max({(got.start - direct(d, t)).norm(), (got.mid - direct(d, t + 0.5 * h)).norm(),
                                     (got.end - direct(d, t + h)).norm()}) / scale;
        worst = std::max(worst, err);
        // the integrator's reference path is the direct one, bit for bit
        const StageTorques ref = d.stages(t, h);
        ASSERT_EQ(ref.mid, d.at(t + 0.5 * h));
      }
    }
  kt::report("DisturbanceSampler vs direct, per radian of argument", worst);
  EXPECT_LE(worst, 1e-15);
}

// DisturbanceSampler::next along a run's steps t_n = n h: every anchor step
// is at(t_n) bit for bit, and between anchors the turned angles stay within
// the bound of tol::kDisturbanceAnchorSteps (about 2 ulp per turn, times 4
// for the paper's sin 4x), plus the rounding that at(t_n)'s own argument
// w t_n + phi carries (a few ulp of the largest argument).
TEST(DynamicsDisturbance, TheRunStreamStaysWithinItsAnchorBound) {
  const Vec3 amp(0.3, 0.05, 0.2), w(1.0, 50.0, 0.07), phi(0.1, -2.0, 3.0);
  const double eps = std::numeric_limits<double>::epsilon();
  double worst = 0.0;  // the error over its bound
  for (const Disturbance& d : {Disturbance::paper(), Disturbance::sinusoid(amp, w, phi)})
    for (double h : {1e-3, 0.01, 0.1}) {
      const DisturbanceSampler ref(d, h);
      DisturbanceSampler stream(d, h);
      const double w_max = d.kind == DisturbanceKind::Paper ? std::numbers::pi / 5.0 : 50.0;  // the fastest angle [rad/s]
      for (long n = 0; n < 50000; ++n) {
        const double t = static_cast<double>(n) * h;
        const StageTorques a = ref.at(t), b = stream.next(t);
        if (n % tol::kDisturbanceAnchorSteps == 0) {
          ASSERT_EQ(a.start, b.start) << n;
          ASSERT_EQ(a.mid, b.mid) << n;
          ASSERT_EQ(a.end, b.end) << n;
        }
        const double bound = 0.5 * 4.0 * eps * (2.0 * tol::kDisturbanceAnchorSteps + 4.0 * (w_max * (t + h) + 3.0));
        const double err = std::max({(a.start - b.start).norm(), (a.mid - b.mid).norm(), (a.end - b.end).norm()});
        worst = std::max(worst, err / bound);
      }
    }
  kt::report("DisturbanceSampler::next vs at, over its bound", worst);
  EXPECT_LE(worst, 1.0);
}
