// The regularised sliding terms f_p(e), e|e|^(q-1) and their derivative
// matrices M_p, M_q (sliding.hpp).
//
// Oracles: the piecewise definition of f_p written here; central differences
// in R^3 (5-point) on both sides of |e| = epsilon, with stencils that never
// straddle the seam; the closed forms at e = 0.

#include <gtest/gtest.h>

#include <cmath>

#include "keepout/control/sliding.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

SlidingGains gains(double p, double q, double eps) {
  SlidingGains k;
  k.beta1 = 0.05;
  k.beta2 = 0.05;
  k.p = p;
  k.q = q;
  k.epsilon = eps;
  return k;
}

/// f_p by its definition (paper, eq. regularized_p_term).
Vec3 fpDef(const Vec3& e, const SlidingGains& k) {
  const double r = e.norm();
  if (r < k.epsilon) return std::pow(k.epsilon, k.p - 1.0) * (2.0 - k.p - (1.0 - k.p) * r / k.epsilon) * e;
  return std::pow(r, k.p - 1.0) * e;
}
Vec3 qDef(const Vec3& e, const SlidingGains& k) {
  const double r = e.norm();
  return r > 0.0 ? Vec3(std::pow(r, k.q - 1.0) * e) : Vec3::Zero();
}

const SlidingGains kGainSets[] = {gains(0.6, 1.4, 0.01), gains(0.3, 2.5, 0.1), gains(0.9, 1.1, 0.05)};

}  // namespace

TEST(SlidingTerms, MatchTheDefinition) {
  kt::Rng rng = kt::makeRng(201);
  double worst = 0.0, worst_rate = 0.0;
  for (const SlidingGains& k : kGainSets)
    for (int n = 0; n < 5000; ++n) {
      const double r = std::pow(10.0, kt::uniform(rng, -8.0, 0.5));
      const Vec3 e = r * kt::randomUnit(rng);
      const SlidingTerms t = slidingTerms(e, k);
      worst = std::max({worst, kt::relErr(t.f_p, fpDef(e, k)), kt::relErr(t.q_term, qDef(e, k))});
      EXPECT_NEAR(t.r, r, 1e-15 * r);
      EXPECT_NEAR(t.r_pow_q, std::pow(r, k.q), 1e-13 * std::pow(r, k.q));
      EXPECT_NEAR(t.r_pow_qm1, std::pow(r, k.q - 1.0), 1e-13 * std::pow(r, k.q - 1.0));
      // the sliding variable
      const Vec3 ew = kt::randomInBall(rng, 1.0);
      const Vec3 S = slidingVariable(ew, t, k);
      EXPECT_LE((S - (ew + k.beta1 * fpDef(e, k) + k.beta2 * qDef(e, k))).norm(), 1e-14);
      // the law's rate (rateAlong) is the two matrices applied to de_r/dt
      const Vec3 v = kt::randomInBall(rng, 1.0);
      worst_rate = std::max(worst_rate, kt::relErr(t.rateAlong(v, k), Vec3(k.beta1 * (t.M_p() * v) + k.beta2 * (t.M_q() * v))));
    }
  kt::report("f_p, e|e|^(q-1) vs definition (relative)", worst);
  kt::report("rateAlong vs beta1 M_p v + beta2 M_q v (relative)", worst_rate);
  EXPECT_LE(worst, 1e-13);
  EXPECT_LE(worst_rate, 1e-13);
}

TEST(SlidingTerms, FpIsContinuousAndC1AtEpsilon) {
  kt::Rng rng = kt::makeRng(202);
  double worst_val = 0.0, worst_der = 0.0, worst_slope = 0.0;
  for (const SlidingGains& k : kGainSets)
    for (int n = 0; n < 200; ++n) {
      const Vec3 u = kt::randomUnit(rng);
      const Vec3 lo = k.epsilon * (1.0 - 1e-13) * u, hi = k.epsilon * (1.0 + 1e-13) * u;
      const Vec3 at = k.epsilon * u;
      const SlidingTerms a = slidingTerms(lo, k), b = slidingTerms(hi, k), c = slidingTerms(at, k);
      worst_val = std::max({worst_val, kt::relErr(a.f_p, b.f_p), kt::relErr(c.f_p, b.f_p)});
      worst_der = std::max({worst_der, kt::relErr(a.M_p(), b.M_p()), kt::relErr(c.M_p(), b.M_p())});
      // one-sided slopes along the radius agree (C^1): inner and outer FD of |f_p|
      const double h = 1e-6 * k.epsilon;
      const double in = (fpDef(at, k).norm() - fpDef((k.epsilon - h) * u, k).norm()) / h;
      const double out = (fpDef((k.epsilon + h) * u, k).norm() - fpDef(at, k).norm()) / h;
      worst_slope = std::max(worst_slope, std::abs(in - out) / std::abs(out));
    }
  kt::report("f_p jump across |e| = eps (relative)", worst_val);
  kt::report("M_p jump across |e| = eps (relative)", worst_der);
  kt::report("radial slope jump of |f_p| across eps (one-sided FD)", worst_slope);
  EXPECT_LE(worst_val, 1e-12);
  EXPECT_LE(worst_der, 1e-11);
  EXPECT_LE(worst_slope, 1e-5);  // O(h) one-sided differences
}

TEST(SlidingTerms, DerivativeMatricesMatchFiniteDifferences) {
  kt::Rng rng = kt::makeRng(203);
  double worst_p = 0.0, worst_q = 0.0;
  for (const SlidingGains& k : kGainSets) {
    const double eps = k.epsilon;
    for (double r : {0.5 * eps, 0.999 * eps, 1.001 * eps, 2.0 * eps, 0.3, 1.0, 1e-3 * eps})
      for (int n = 0; n < 100; ++n) {
        const Vec3 e = r * kt::randomUnit(rng);
        const SlidingTerms t = slidingTerms(e, k);
        // stencil radius 2h stays on one side of the seam |e| = eps and away from 0
        const double h = 1e-3 * std::min(r, std::abs(r - eps));
        auto fp = [&](const Vec3& x) { return slidingTerms(x, k).f_p; };
        auto fq = [&](const Vec3& x) { return slidingTerms(x, k).q_term; };
        worst_p = std::max(worst_p, kt::relErr(t.M_p(), kt::fdJacobianR3_4(fp, e, h)));
        worst_q = std::max(worst_q, kt::relErr(t.M_q(), kt::fdJacobianR3_4(fq, e, h)));
        // and against FD of the definition written here (independent of slidingTerms)
        auto fpd = [&](const Vec3& x) { return fpDef(x, k); };
        worst_p = std::max(worst_p, kt::relErr(t.M_p(), kt::fdJacobianR3_4(fpd, e, h)));
      }
  }
  kt::report("M_p vs FD of f_p, both sides of eps (relative)", worst_p);
  kt::report("M_q vs FD of e|e|^(q-1) (relative)", worst_q);
  EXPECT_LE(worst_p, 1e-8);
  EXPECT_LE(worst_q, 1e-8);
}

TEST(SlidingTerms, ClosedFormsAtZero) {
  for (const SlidingGains& k : kGainSets) {
    const SlidingTerms t = slidingTerms(Vec3::Zero(), k);
    const double mp0 = (2.0 - k.p) * std::pow(k.epsilon, k.p - 1.0);
    EXPECT_LE((t.M_p() - mp0 * Mat3::Identity()).norm(), 1e-15 * mp0);
    EXPECT_EQ(t.M_q(), Mat3::Zero());
    EXPECT_EQ(t.f_p, Vec3::Zero());
    EXPECT_EQ(t.q_term, Vec3::Zero());
    EXPECT_EQ(t.r, 0.0);
    // FD at e = 0 (|e| is not smooth there, so the 2-point FD converges like O(h))
    const double h = 1e-10;
    for (int j = 0; j < 3; ++j) {
      const Vec3 d = h * Vec3::Unit(j);
      const Vec3 cp = (slidingTerms(d, k).f_p - slidingTerms(-d, k).f_p) / (2.0 * h);
      const Vec3 cq = (slidingTerms(d, k).q_term - slidingTerms(-d, k).q_term) / (2.0 * h);
      EXPECT_LE((cp - mp0 * Vec3::Unit(j)).norm(), 1e-7 * mp0);
      EXPECT_LE(cq.norm(), 1.01 * std::pow(h, k.q - 1.0));  // -> 0 = M_q(0)
    }
    // and the matrices are continuous into e = 0
    const SlidingTerms tiny = slidingTerms(Vec3(1e-200, -2e-200, 1e-200), k);
    EXPECT_TRUE(tiny.M_p().allFinite() && tiny.M_q().allFinite());
    EXPECT_LE((tiny.M_p() - mp0 * Mat3::Identity()).norm(), 1e-12 * mp0);
    EXPECT_LE(tiny.M_q().norm(), 1e-50);
  }
}
