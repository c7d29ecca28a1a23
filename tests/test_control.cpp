// The fixed-time sliding-mode law (ftsmc.hpp) and the paper's bounds (bounds.hpp).
//
// Oracles:
//  * rho from its definition, and rho_dot against a central difference of rho
//    along R exp(t e_w^) (rho depends on the state only through e_r and Psi,
//    and with R_d constant R_e(t) = R_e exp(t e_w^) is the exact flow);
//  * the closed-loop identity with tau_d = 0 and continuous-time control,
//        I dS/dt = -beta4 S|S|^(q1-1) - beta3 S|S|^(p1-1) - gamma sgn(S),
//    with dS/dt a central difference of the controller's own S along the
//    trajectory (R exp(t w^), w + t dw/dt) and dw/dt from Euler's equations;
//  * sat/sgn written here; lambda's defining inequality |S(0)| <= rho(0);
//  * the bounds' closed forms, evaluated here.

#include <numbers>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

#include "keepout/control/bounds.hpp"
#include "keepout/control/ftsmc.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

FtsmcConfig makeConfig(const Mat3& I, bool constrained) {
  FtsmcConfig c;  // the ERRATA gain set: alpha 20, beta1 = beta2 = 0.05, beta3 = beta4 = 2, ...
  c.inertia_B = I;
  c.constrained = constrained;
  return c;
}

AttitudeReference fixedRef(const Mat3& R_d) {
  AttitudeReference r;
  r.R_ND = R_d;
  return r;
}

/// rho from its definition (paper, eq. rho_nonsingular).
double rhoByDefinition(const FtsmcConfig& c, double r, double psi) {
  const SlidingGains& k = c.sliding;
  const double r2e = r * r + k.epsilon * k.epsilon;
  return k.beta1 * std::pow(r2e, 0.5 * k.p) + k.beta2 * std::pow(r, k.q) + c.lambda * (c.psi_max - psi) / std::sqrt(r2e);
}

double sgn(double s) { return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0); }

/// Right-hand side of the reaching law: -beta4 S|S|^(q1-1) - beta3 S|S|^(p1-1) - gamma sgn(S).
Vec3 reachingLaw(const FtsmcConfig& c, const Vec3& S, double gamma) {
  const double n = S.norm();
  return -c.beta4 * std::pow(n, c.q1 - 1.0) * S - c.beta3 * std::pow(n, c.p1 - 1.0) * S -
         gamma * Vec3(sgn(S.x()), sgn(S.y()), sgn(S.z()));
}

/// A random attitude error: admissible for `cones` (desired frame), either
/// anywhere (kind 0) or near the identity with ||e_r|| < epsilon (kind 1).
Mat3 randomError(kt::Rng& rng, const ConeSet& cones, int kind) {
  if (kind == 0) return kt::randomAdmissible(rng, cones, 1e-3, 1e-2);
  for (;;) {
    const double phi = std::pow(10.0, kt::uniform(rng, -4.0, -2.0));  // |e_r| ~ phi/2 < 0.01
    const Mat3 R = kt::expq(phi * kt::randomUnit(rng));
    if (kt::minMarginOf(cones, R) > 1e-3) return R;
  }
}

/// Step of a central difference in time along a trajectory of angular speed
/// `speed`, at margin m and |e_r| = r: the stencil must stay small against the
/// barrier's length scale m and against r (|e_r|^q and f_p are not smooth at
/// e_r = 0, so their higher derivatives grow like r^(q-k)).
double fdStep(double m, double r, double speed) { return std::min({1e-3, 1e-2 * m, 1e-2 * r}) / speed; }

/// The identity check at one state; returns the relative residual.
struct IdentityCheck {
  double residual = 0.0;
  bool valid = false;
};
IdentityCheck closedLoopResidual(const FtsmcConfig& c, const ConeSet& cones_N, const AttitudeState& x,
                                 const AttitudeReference& ref0) {
  FtsmcController ctrl(c, cones_N);
  const RigidBody body = RigidBody::fromInertia(c.inertia_B);
  const ControlOutput out = ctrl.update(x, ref0, 0.0);
  IdentityCheck res;
  if (out.diag.status != DomainStatus::Ok) return res;
  const Vec3 S0 = out.diag.S;
  if (S0.cwiseAbs().minCoeff() < 1e-6) return res;  // sgn(S) unambiguous at the centre
  EXPECT_EQ(out.diag.gamma, c.tau_bar_d + std::max(0.0, -out.diag.rho_dot));
  const Vec3 wdot = body.angularAcceleration(x.omega_BN_B, out.tau_B);  // tau_d = 0
  // the trajectory through the state, to first order (enough for d/dt at t = 0):
  // R(t) = R exp(t w^), w(t) = w + t dw/dt, R_d(t) = R_d exp(t w_d^), w_d(t) = w_d + t dw_d/dt
  auto S = [&](double t) {
    AttitudeState xt;
    xt.R_NB = x.R_NB * kt::expq(t * x.omega_BN_B);
    xt.omega_BN_B = x.omega_BN_B + t * wdot;
    AttitudeReference rt = ref0;
    rt.R_ND = ref0.R_ND * kt::expq(t * ref0.omega_DN_D);
    rt.omega_DN_D = ref0.omega_DN_D + t * ref0.omega_dot_DN_D;
    const ControlOutput o = ctrl.update(xt, rt, t);
    EXPECT_EQ(o.diag.status, DomainStatus::Ok);
    return o.diag.S;
  };
  const double speed = x.omega_BN_B.norm() + wdot.norm() + ref0.omega_DN_D.norm() + 1e-3;
  const double m = c.constrained && !cones_N.empty() ? kt::minMarginOf(cones_N, x.R_NB) : 1.0;
  const double h = fdStep(m, out.diag.e_r.norm(), speed);
  const Vec3 dS = kt::centralDiff4(S, h);
  const Vec3 lhs = c.inertia_B * dS;
  const Vec3 rhs = reachingLaw(c, S0, out.diag.gamma);
  res.residual = (lhs - rhs).norm() / rhs.norm();
  res.valid = true;
  return res;
}

}  // namespace

// ---------------------------------------------------------------------------
// rho and rho_dot
// ---------------------------------------------------------------------------

TEST(ControlRho, MatchesDefinitionAndItsDerivativeAlongTheFlow) {
  kt::Rng rng = kt::makeRng(301);
  double worst_rho = 0.0, worst_dot = 0.0, worst_erdot = 0.0;
  int small_er = 0;
  for (const kt::Example& ex : {kt::example1(), kt::example2()})
    for (bool constrained : {true, false})
      for (double lambda : {1e-3, 0.5}) {
        FtsmcConfig c = makeConfig(kt::fullInertia(), constrained);
        c.lambda = lambda;
        FtsmcController ctrl(c, ex.cones_N);
        const AttitudeReference ref = fixedRef(ex.R_d);  // constant R_d: e_w = omega
        for (int k = 0; k < 150; ++k) {
          const Mat3 Re = randomError(rng, ex.cones_D, k % 3 == 0 ? 1 : 0);
          AttitudeState x;
          x.R_NB = ex.R_d * Re;
          x.omega_BN_B = kt::uniform(rng, 0.01, 1.0) * kt::randomUnit(rng);
          const ControlOutput out = ctrl.update(x, ref, 0.0);
          ASSERT_EQ(out.diag.status, DomainStatus::Ok);
          const double r = out.diag.e_r.norm();
          if (r < c.sliding.epsilon) ++small_er;
          worst_rho = std::max(worst_rho, std::abs(out.diag.rho - rhoByDefinition(c, r, out.diag.psi)) / out.diag.rho);
          // rho and e_r along R(t) = R exp(t e_w^), e_w held fixed
          auto at = [&](double t) {
            AttitudeState xt = x;
            xt.R_NB = x.R_NB * kt::expq(t * x.omega_BN_B);
            return ctrl.update(xt, ref, t).diag;
          };
          const double m = constrained ? kt::minMarginOf(ex.cones_D, Re) : 1.0;
          const double h = fdStep(m, r, x.omega_BN_B.norm());
          const double fd = kt::centralDiff4Scalar([&](double t) { return at(t).rho; }, h);
          // scale: |rho_dot| or the size of rho's change rate, whichever is larger
          const double scale = std::max(std::abs(out.diag.rho_dot), 1e-3 * out.diag.rho * x.omega_BN_B.norm());
          worst_dot = std::max(worst_dot, std::abs(fd - out.diag.rho_dot) / scale);
          const Vec3 erdot = kt::centralDiff4([&](double t) { return at(t).e_r; }, h);
          worst_erdot = std::max(worst_erdot, kt::relErr(out.diag.e_r_dot, erdot));
        }
      }
  kt::report("rho vs definition (relative)", worst_rho);
  kt::report("rho_dot vs FD of rho along R exp(t e_w^) (relative)", worst_dot);
  kt::report("diag.e_r_dot vs FD of e_r (relative)", worst_erdot);
  EXPECT_GE(small_er, 100);  // the ||e_r|| < epsilon branch was exercised
  EXPECT_LE(worst_rho, 1e-13);
  EXPECT_LE(worst_dot, 1e-7);
  EXPECT_LE(worst_erdot, 1e-7);
}

// ---------------------------------------------------------------------------
// The closed-loop identity I dS/dt = reaching law (tau_d = 0, continuous time)
// ---------------------------------------------------------------------------
//
// Why the reference cases differ: the law uses de_r/dt = J e_w, which is the
// derivative of e_r only when the forbidden axes y_i = R_d^T y'_i are fixed,
// i.e. when R_d is constant. With omega_d != 0 the y_i move, e_r picks up the
// extra rate of its barrier term, and the identity fails for the constrained
// law (ERRATA E7). The unconstrained potential has no y_i: e_r depends on R_e
// alone and de_r/dt = J e_w holds for any moving reference. So:
//   ftsmc               : omega_d = 0 (constant R_d)          -> identity holds
//   ftsmc-unconstrained : omega_d != 0, also omega_dot_d != 0 -> identity holds
//   ftsmc, omega_d != 0 : the identity is violated (checked, as the E7 witness)

TEST(ControlClosedLoop, ReachingLawIdentityConstrainedFixedReference) {
  kt::Rng rng = kt::makeRng(302);
  double worst = 0.0;
  int n = 0;
  for (const kt::Example& ex : {kt::example1(), kt::example2()}) {
    const FtsmcConfig c = makeConfig(kt::fullInertia(), true);
    for (int k = 0; k < 300; ++k) {
      AttitudeState x;
      x.R_NB = ex.R_d * randomError(rng, ex.cones_D, k % 3 == 0 ? 1 : 0);
      x.omega_BN_B = kt::uniform(rng, 0.0, 1.0) * kt::randomUnit(rng);
      const IdentityCheck r = closedLoopResidual(c, ex.cones_N, x, fixedRef(ex.R_d));
      if (!r.valid) continue;
      worst = std::max(worst, r.residual);
      ++n;
    }
  }
  kt::report("ftsmc, fixed R_d: |I dS/dt - reaching law| / |law|", worst);
  EXPECT_GE(n, 500);
  EXPECT_LE(worst, 1e-6);
}

TEST(ControlClosedLoop, ReachingLawIdentityUnconstrainedMovingReference) {
  kt::Rng rng = kt::makeRng(303);
  double worst = 0.0;
  int n = 0;
  const kt::Example ex = kt::example2();
  const FtsmcConfig c = makeConfig(kt::fullInertia(), false);
  for (int k = 0; k < 600; ++k) {
    AttitudeReference ref;
    ref.R_ND = kt::randomRotation(rng);
    ref.omega_DN_D = kt::uniform(rng, 0.05, 0.5) * kt::randomUnit(rng);
    ref.omega_dot_DN_D = k % 2 ? Vec3(kt::uniform(rng, 0.0, 0.1) * kt::randomUnit(rng)) : Vec3::Zero();
    AttitudeState x;
    x.R_NB = ref.R_ND * randomError(rng, ConeSet(), k % 3 == 0 ? 1 : 0);
    x.omega_BN_B = kt::uniform(rng, 0.0, 1.0) * kt::randomUnit(rng);
    const IdentityCheck r = closedLoopResidual(c, ex.cones_N, x, ref);
    if (!r.valid) continue;
    worst = std::max(worst, r.residual);
    ++n;
  }
  kt::report("ftsmc-unconstrained, moving R_d: residual", worst);
  EXPECT_GE(n, 500);
  EXPECT_LE(worst, 1e-6);
}

TEST(ControlClosedLoop, ConstrainedLawWithMovingReferenceViolatesTheIdentityE7) {
  kt::Rng rng = kt::makeRng(304);
  double worst = 0.0;
  const kt::Example ex = kt::example2();
  const FtsmcConfig c = makeConfig(kt::fullInertia(), true);
  for (int k = 0; k < 100; ++k) {
    AttitudeReference ref = fixedRef(ex.R_d);
    ref.omega_DN_D = 0.3 * kt::randomUnit(rng);
    AttitudeState x;
    x.R_NB = ex.R_d * kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-1);
    x.omega_BN_B = kt::uniform(rng, 0.0, 1.0) * kt::randomUnit(rng);
    const IdentityCheck r = closedLoopResidual(c, ex.cones_N, x, ref);
    if (r.valid) worst = std::max(worst, r.residual);
  }
  kt::report("E7 witness: ftsmc, moving R_d: worst residual", worst);
  EXPECT_GT(worst, 1e-2);  // four orders above the FD noise of the valid cases
}

// ---------------------------------------------------------------------------
// No NaN, no Inf; inadmissible inputs are reported, with zero torque
// ---------------------------------------------------------------------------

TEST(ControlRobustness, FiniteTorqueOnAdmissibleStates) {
  kt::Rng rng = kt::makeRng(305);
  const kt::Example ex = kt::example2();
  FtsmcController ctrl(makeConfig(ex.inertia, true), ex.cones_N);
  FtsmcController free_ctrl(makeConfig(ex.inertia, false), ex.cones_N);
  const AttitudeReference ref = fixedRef(ex.R_d);
  long bad = 0, count = 0;
  auto check = [&](const AttitudeState& x, const AttitudeReference& r, FtsmcController& c) {
    const ControlOutput o = c.update(x, r, 0.0);
    ++count;
    if (o.diag.status != DomainStatus::Ok || !o.tau_B.allFinite() || !o.diag.S.allFinite() ||
        !std::isfinite(o.diag.gamma)) {
      if (++bad < 5) ADD_FAILURE() << "state " << count << ": status " << toString(o.diag.status);
    }
  };
  // generic admissible states
  for (int k = 0; k < 100000; ++k) {
    AttitudeState x;
    x.R_NB = ex.R_d * kt::randomAdmissible(rng, ex.cones_D, 0.0, 0.0);
    x.omega_BN_B = kt::randomInBall(rng, 1.0);
    check(x, ref, k % 2 ? ctrl : free_ctrl);
  }
  // within 1e-9 of a cone: m_i in [1e-10, 1e-8]
  int near = 0;
  for (int k = 0; k < 3000; ++k) {
    const int i = k % 3;
    const double m = std::pow(10.0, kt::uniform(rng, -10.0, -8.0));
    const Mat3 Re = kt::placeAtMargin(kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2), ex.cones_D, i, m);
    AttitudeState x;
    x.R_NB = ex.R_d * Re;
    if (kt::minMarginOf(ex.cones_N, x.R_NB) < 0.5e-10) continue;  // another cone in the way
    x.omega_BN_B = kt::randomInBall(rng, 1.0);
    check(x, ref, ctrl);
    ++near;
  }
  EXPECT_GE(near, 2500);
  // ||e_r|| < epsilon
  for (int k = 0; k < 3000; ++k) {
    AttitudeState x;
    x.R_NB = ex.R_d * randomError(rng, ex.cones_D, 1);
    x.omega_BN_B = kt::randomInBall(rng, 1.0);
    check(x, ref, ctrl);
  }
  // e_r exactly 0 (R_NB = R_ND = I) and S exactly 0 (omega = omega_d)
  const kt::Example e1 = kt::example1();
  FtsmcController ctrl1(makeConfig(e1.inertia, true), e1.cones_N);
  for (int k = 0; k < 100; ++k) {
    AttitudeState x;
    x.omega_BN_B = k == 0 ? Vec3::Zero() : kt::randomInBall(rng, 1.0);
    const ControlOutput o = ctrl1.update(x, fixedRef(Mat3::Identity()), 0.0);
    ASSERT_EQ(o.diag.status, DomainStatus::Ok);
    EXPECT_EQ(o.diag.e_r, Vec3::Zero());
    EXPECT_TRUE(o.tau_B.allFinite());
    if (k == 0) {
      EXPECT_EQ(o.diag.S, Vec3::Zero());
      EXPECT_EQ(o.tau_B, Vec3::Zero());  // at rest at the target, no sgn term: zero torque
    }
    AttitudeState xd;
    xd.R_NB = ex.R_d;  // e_r ~ 1e-16
    xd.omega_BN_B = x.omega_BN_B;
    check(xd, ref, ctrl);
  }
  EXPECT_EQ(bad, 0) << "of " << count << " states";
  kt::report("states evaluated without NaN/Inf (count)", static_cast<double>(count));
}

TEST(ControlRobustness, InadmissibleInputsGiveStatusAndZeroTorque) {
  kt::Rng rng = kt::makeRng(306);
  const kt::Example ex = kt::example2();
  const AttitudeReference ref = fixedRef(ex.R_d);
  auto expectRejected = [](const ControlOutput& o, DomainStatus want) {
    EXPECT_EQ(o.diag.status, want) << toString(o.diag.status);
    EXPECT_EQ(o.tau_B, Vec3::Zero());
    EXPECT_TRUE(o.tau_B.allFinite());
  };
  FtsmcController ctrl(makeConfig(ex.inertia, true), ex.cones_N);
  for (int k = 0; k < 200; ++k) {
    const Vec3 w = kt::randomInBall(rng, 1.0);
    // inside a cone
    AttitudeState in;
    in.R_NB = ex.R_d * kt::placeAtMargin(kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2), ex.cones_D, k % 3,
                                         -kt::uniform(rng, 0.0, 0.05));
    in.omega_BN_B = w;
    if (kt::onePlusTrace(ex.R_d.transpose() * in.R_NB) > 1e-3)
      expectRejected(ctrl.update(in, ref, 0.0), DomainStatus::InsideCone);
    // the antipode of the desired attitude (constrained and not)
    const Vec3 u = kt::randomUnit(rng);
    AttitudeState anti;
    anti.R_NB = ex.R_d * (2.0 * u * u.transpose() - Mat3::Identity());
    anti.omega_BN_B = w;
    expectRejected(ctrl.update(anti, ref, 0.0), DomainStatus::Antipodal);
    FtsmcController free_ctrl(makeConfig(ex.inertia, false), ex.cones_N);
    expectRejected(free_ctrl.update(anti, ref, 0.0), DomainStatus::Antipodal);
    // non-finite inputs
    AttitudeState nan = in;
    nan.R_NB = ex.R_d;
    nan.omega_BN_B = Vec3(w.x(), NAN, w.z());
    expectRejected(ctrl.update(nan, ref, 0.0), DomainStatus::NonFinite);
    nan.omega_BN_B = Vec3(INFINITY, 0.0, 0.0);
    expectRejected(ctrl.update(nan, ref, 0.0), DomainStatus::NonFinite);
    AttitudeState rnan;
    rnan.R_NB(1, 2) = NAN;
    expectRejected(ctrl.update(rnan, ref, 0.0), DomainStatus::NonFinite);
    AttitudeReference badref = ref;
    badref.omega_dot_DN_D = Vec3(0.0, NAN, 0.0);
    expectRejected(ctrl.update(AttitudeState{ex.R_d, w}, badref, 0.0), DomainStatus::NonFinite);
  }
  // Psi >= Psi_max: Psi_max set to exactly Psi at the state, then below it
  const Mat3 Re = kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2, 1.0);
  const double psi = evaluatePotential(Re, ex.cones_D, 20.0, true, false).psi;
  for (double pmax : {psi, 0.5 * psi}) {
    FtsmcConfig c = makeConfig(ex.inertia, true);
    c.psi_max = pmax;
    FtsmcController capped(c, ex.cones_N);
    expectRejected(capped.update(AttitudeState{ex.R_d * Re, Vec3(0.1, 0.0, 0.0)}, ref, 0.0),
                   DomainStatus::PsiMaxReached);
  }
}

// ---------------------------------------------------------------------------
// Boundary layer: phi > 0 replaces sgn(S) by sat(S/phi)
// ---------------------------------------------------------------------------

TEST(ControlBoundaryLayer, SaturationReplacesSignExactly) {
  kt::Rng rng = kt::makeRng(307);
  const kt::Example ex = kt::example1();
  const FtsmcConfig c0 = makeConfig(kt::fullInertia(), true);
  FtsmcController sign_ctrl(c0, ex.cones_N);
  double worst = 0.0;
  int partial = 0;
  for (double phi : {1e-300, 0.02, 0.3, 3.0, 1e3}) {
    FtsmcConfig c = c0;
    c.boundary_layer = phi;
    FtsmcController sat_ctrl(c, ex.cones_N);
    for (int k = 0; k < 300; ++k) {
      AttitudeState x;
      x.R_NB = ex.R_d * kt::randomAdmissible(rng, ex.cones_D, 1e-3, 1e-2);
      x.omega_BN_B = kt::randomInBall(rng, 0.5);
      const ControlOutput a = sign_ctrl.update(x, fixedRef(ex.R_d), 0.0);
      const ControlOutput b = sat_ctrl.update(x, fixedRef(ex.R_d), 0.0);
      ASSERT_EQ(a.diag.status, DomainStatus::Ok);
      ASSERT_EQ(b.diag.status, DomainStatus::Ok);
      EXPECT_EQ(a.diag.S, b.diag.S);
      EXPECT_EQ(a.diag.gamma, b.diag.gamma);
      Vec3 sgn_v, sat_v;
      for (int j = 0; j < 3; ++j) {
        const double s = a.diag.S(j);
        sgn_v(j) = sgn(s);
        sat_v(j) = std::abs(s) >= phi ? sgn(s) : s / phi;
        if (std::abs(s) < phi && std::abs(s) > 1e-3 * phi) ++partial;
      }
      // tau_sat - tau_sgn = gamma (sgn(S) - sat(S/phi)), everything else identical
      const Vec3 want = a.diag.gamma * (sgn_v - sat_v);
      worst = std::max(worst, (b.tau_B - a.tau_B - want).norm() / std::max(1.0, a.tau_B.norm()));
    }
  }
  kt::report("tau(phi) - tau(0) vs gamma (sgn - sat) (relative)", worst);
  EXPECT_GE(partial, 100);  // the linear part of sat was exercised
  EXPECT_LE(worst, 1e-12);
}

// ---------------------------------------------------------------------------
// lambda: the smallest value with |S(0)| <= rho(0), and autoLambda
// ---------------------------------------------------------------------------

TEST(ControlLambda, AutoLambdaGivesSInsideRhoAtTheStart) {
  kt::Rng rng = kt::makeRng(308);
  int positive = 0, zero = 0;
  for (const kt::Example& ex : {kt::example1(), kt::example2()}) {
    const AttitudeReference ref = fixedRef(ex.R_d);
    const FtsmcConfig base = makeConfig(ex.inertia, true);
    for (int k = 0; k < 300; ++k) {
      AttitudeState x;
      x.R_NB = ex.R_d * kt::randomAdmissible(rng, ex.cones_D, 1e-3, 1e-2);
      if (k % 5 == 0) {
        // on the sliding surface: S = 0, so every lambda >= 0 works
        const SlidingTerms t = slidingTerms(evaluatePotential(ex.R_d.transpose() * x.R_NB, ex.cones_D, 20.0, true, false).e_r,
                                            base.sliding);
        x.omega_BN_B = -base.sliding.beta1 * t.f_p - base.sliding.beta2 * t.q_term;
      } else {
        x.omega_BN_B = kt::uniform(rng, 0.0, 1.0) * kt::randomUnit(rng);
      }
      FtsmcController probe(base, ex.cones_N);
      const double l0 = kt::ok(probe.smallestLambda(x, ref));
      ASSERT_GE(l0, 0.0);
      auto run = [&](double lambda) {
        FtsmcConfig c = base;
        c.lambda = lambda;
        FtsmcController ctrl(c, ex.cones_N);
        const ControlOutput o = ctrl.update(x, ref, 0.0);
        EXPECT_EQ(o.diag.status, DomainStatus::Ok);
        return o.diag;
      };
      const ControlDiagnostics da = run(autoLambda(l0));
      EXPECT_LE(da.S.norm(), da.rho) << "k = " << k;
      if (l0 > 0.0) {
        ++positive;
        const ControlDiagnostics d0 = run(l0);  // the boundary: |S| = rho
        EXPECT_NEAR(d0.S.norm(), d0.rho, 1e-12 * d0.rho);
        const ControlDiagnostics d1 = run(0.99 * l0);  // any smaller lambda fails
        EXPECT_GT(d1.S.norm(), d1.rho);
        EXPECT_DOUBLE_EQ(autoLambda(l0), std::max(kLambdaSafety * l0, kLambdaFloor));
      } else {
        ++zero;
        EXPECT_EQ(autoLambda(l0), kLambdaFloor);
      }
    }
    // outside the domain it refuses rather than guessing
    FtsmcController probe(base, ex.cones_N);
    AttitudeState bad;
    bad.R_NB = ex.R_d * kt::placeAtMargin(kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2), ex.cones_D, 0, -0.01);
    const Result<double> inside = probe.smallestLambda(bad, ref);
    ASSERT_FALSE(inside);
    EXPECT_STREQ(inside.error().message, "initial state outside the admissible set: inside_cone");
    FtsmcConfig tiny = base;
    tiny.psi_max = 1e-12;
    FtsmcController capped(tiny, ex.cones_N);
    AttitudeState far;
    far.R_NB = ex.R_d * kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2, 0.5);
    const Result<double> beyond = capped.smallestLambda(far, ref);
    ASSERT_FALSE(beyond);
    EXPECT_STREQ(beyond.error().message, "Psi(R_e(0)) >= psi_max: raise controller.psi_max");
  }
  EXPECT_GE(positive, 100);
  EXPECT_GE(zero, 50);
}

// ---------------------------------------------------------------------------
// The paper's bounds
// ---------------------------------------------------------------------------

TEST(ControlBounds, AlphaStarsMatchHandComputedValues) {
  // one 12-degree cone, delta = 0.05:
  //   alpha1* = 2 sqrt(6)/(3 * 0.05) + ln(0.05 / (1 + cos 12deg)) = 28.981970111938...
  //   alpha2* = 4 ((1 + cos 12deg) 0.05 + 2 sin^2 12deg) / 0.05^2 = 296.579075830543...
  const kt::Example e1 = kt::example1();
  EXPECT_NEAR(alpha1Star(e1.cones_N, 0.05), 28.981970111938445, 1e-11);
  EXPECT_NEAR(alpha2Star(e1.cones_N, 0.05), 296.57907583054293, 1e-10);
  // three 20-degree cones: three times the single-cone terms
  const kt::Example e2 = kt::example2();
  for (double delta : {1e-3, 0.02, 0.3}) {
    const double c = std::cos(kt::deg(20.0)), s = std::sin(kt::deg(20.0));
    const double a1 = 2.0 * std::sqrt(6.0) / (3.0 * delta) + std::log(delta / (1.0 + c));
    const double a2 = 4.0 * ((1.0 + c) * delta + 2.0 * s * s) / (delta * delta);
    EXPECT_NEAR(alpha1Star(e2.cones_N, delta), 3.0 * a1, 1e-12 * std::abs(3.0 * a1));
    EXPECT_NEAR(alpha2Star(e2.cones_N, delta), 3.0 * a2, 1e-12 * 3.0 * a2);
  }
}

TEST(ControlBounds, ReachingAndSlidingTimeBounds) {
  // T_r for Example 1: I = diag(250, 400, 300), beta3 = beta4 = 2, p1 = 0.6, q1 = 1.4
  const kt::Example e1 = kt::example1();
  FtsmcConfig c = makeConfig(e1.inertia, true);
  const Mat3 R0 = kt::expq((std::numbers::pi / 3.0) * Vec3::UnitZ());
  const PaperBounds b = computeBounds(c, e1.cones_N, R0, e1.R_d);
  {
    const double l = 250.0;  // lambda_min(I)
    const double d1 = std::pow(2.0, 0.8) * 2.0 / l, d2 = std::pow(2.0, 1.2) * 2.0 / l;
    const double Tr = 2.0 / (d1 * 0.4) + 2.0 / (d2 * 0.4);
    EXPECT_NEAR(b.T_r, Tr, 1e-12 * Tr);
    EXPECT_NEAR(b.T_r, 631.0, 1.0);  // ERRATA E10: "about 630 s"
    kt::report("T_r, Example 1 [s]", b.T_r);
  }
  // a rotated inertia with the same eigenvalues gives the same T_r (uses lambda_min)
  {
    const Mat3 Q = kt::expq(Vec3(0.3, -0.7, 1.1));
    FtsmcConfig cr = c;
    cr.inertia_B = Q * e1.inertia * Q.transpose();
    EXPECT_NEAR(computeBounds(cr, e1.cones_N, R0, e1.R_d).T_r, b.T_r, 1e-9 * b.T_r);
  }
  // T_s both ways, with m = min(margin at R(0), margin at R_d)
  {
    ASSERT_TRUE(b.has_cones);
    const double m = std::min(kt::marginOf(e1.cones_N, 0, R0), kt::marginOf(e1.cones_N, 0, e1.R_d));
    EXPECT_NEAR(b.delta, m, 1e-15);
    EXPECT_NEAR(b.m_lemma7, m, 1e-15);
    const double p = c.sliding.p, q = c.sliding.q, am = c.alpha * m;
    const double k1 = c.sliding.beta1 * std::pow(2.0 / am, p + 1.0);
    const double k2 = c.sliding.beta2 * std::pow(2.0 / am, q + 1.0);
    const double Ts1 = 2.0 / (k1 * (1.0 - p)) + 2.0 / (k2 * (q - 1.0));
    const double Tsp = std::pow(2.0, (p + 3.0) / 2.0) / (std::pow(am, (p + 1.0) / 2.0) * (1.0 - p)) +
                       std::pow(2.0, (q + 3.0) / 2.0) / (std::pow(am, (q + 1.0) / 2.0) * (q - 1.0));
    EXPECT_NEAR(b.T_s_lemma1, Ts1, 1e-12 * Ts1);
    EXPECT_NEAR(b.T_s_printed, Tsp, 1e-12 * Tsp);
    EXPECT_NEAR(b.alpha1_star, alpha1Star(e1.cones_N, m), 1e-12 * std::abs(b.alpha1_star));
    EXPECT_NEAR(b.alpha2_star, alpha2Star(e1.cones_N, m), 1e-12 * b.alpha2_star);
    kt::report("T_s (Lemma 1), Example 1 [s]", b.T_s_lemma1);
    kt::report("T_s (as printed), Example 1 [s]", b.T_s_printed);
  }
  // Example 2: delta is the smallest margin, m of Lemma 7 the sum over the cones
  {
    const kt::Example e2 = kt::example2();
    const Mat3 R0b = kt::expq(3.1180 * Vec3(0.0, -0.4155, -0.8942));
    const PaperBounds b2 = computeBounds(c, e2.cones_N, R0b, e2.R_d);
    double delta = INFINITY, msum = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double mi = std::min(kt::marginOf(e2.cones_N, i, R0b), kt::marginOf(e2.cones_N, i, e2.R_d));
      delta = std::min(delta, mi);
      msum += mi;
    }
    EXPECT_NEAR(b2.delta, delta, 1e-15);
    EXPECT_NEAR(b2.m_lemma7, msum, 1e-14);
  }
  // no cones: alpha* and T_s undefined (flagged, zero), T_r still defined
  const PaperBounds bn = computeBounds(c, ConeSet(), R0, e1.R_d);
  EXPECT_FALSE(bn.has_cones);
  EXPECT_EQ(bn.alpha1_star, 0.0);
  EXPECT_EQ(bn.T_s_lemma1, 0.0);
  EXPECT_NEAR(bn.T_r, b.T_r, 1e-12 * b.T_r);
}
