// The control path in float (docs/precision.md). Oracles: the double law at
// the same inputs, the constraint itself (the cone margin of a whole run),
// and the domain guards of tol::Precision<float> at states placed on either
// side of them.

#include <numbers>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "keepout/control/ftsmc.hpp"
#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"
#include "test_scenarios.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

using kt::scenarioPath;

// The acceptance of the float build: away from a sgn switch (every
// component of S at least kSwitchGuard from 0, where one rounding can flip
// the sign and move the torque by 2 gamma), the float torque is within
// kFloatTorque of the double one, relative to its norm. kSwitchGuard is
// ten times the float rounding of S (|S| ~ 0.1 rad/s here, u = 6e-8).
constexpr double kSwitchGuard = 1e-6;  // [rad/s]
constexpr double kFloatTorque = 1e-4;  // [-]

struct Variant {
  const char* name;
  bool constrained, tracking;
};

}  // namespace

TEST(Precision, FloatTorqueIsWithin1e4OfDoubleAwayFromSwitches) {
  double worst = 0.0;
  int compared = 0, skipped = 0;
  for (const kt::Example& ex : {kt::example1(), kt::example2()})
    for (const Variant v : {Variant{"ftsmc", true, false}, Variant{"ftsmc-unconstrained", false, false},
                            Variant{"ftsmc-tracking", true, true}}) {
      FtsmcConfig c;
      c.inertia_B = ex.inertia;
      c.constrained = v.constrained;
      c.tracking = v.tracking;
      c.lambda = 0.02;
      FtsmcLaw<double> law_d(c, ex.cones_N);
      FtsmcLaw<float> law_f(c.cast<float>(), ex.cones_N.cast<float>());
      kt::Rng rng = kt::makeRng(1401);
      for (int n = 0; n < 2000; ++n) {
        AttitudeState x;
        AttitudeReference ref;
        do {
          x.R_NB = kt::randomRotation(rng);
        } while (ex.cones_N.minAngularMargin(x.R_NB) < 0.02);  // 1.1 deg from every cone
        do {
          ref.R_ND = kt::randomRotation(rng);
        } while (kt::onePlusTrace(ref.R_ND.transpose() * x.R_NB) < 0.05);
        x.omega_BN_B = kt::randomInBall(rng, 0.05);
        if (v.tracking) {
          ref.omega_DN_D = kt::randomInBall(rng, 0.02);
          ref.omega_dot_DN_D = kt::randomInBall(rng, 0.002);
        }
        const ControlOutput d = law_d.update(x, ref, 1.0);
        if (d.diag.status != DomainStatus::Ok) {
          ++skipped;  // Psi >= psi_max at a far start: outside both laws' domain
          continue;
        }
        if (d.diag.S.cwiseAbs().minCoeff() < kSwitchGuard) {
          ++skipped;
          continue;
        }
        const ControlOutputT<float> f = law_f.update(x.cast<float>(), ref.cast<float>(), 1.0f);
        ASSERT_EQ(f.diag.status, DomainStatus::Ok) << v.name << " at sample " << n;
        const double rel = (f.tau_B.cast<double>() - d.tau_B).norm() / d.tau_B.norm();
        worst = std::max(worst, rel);
        EXPECT_LE(rel, kFloatTorque) << v.name << " at sample " << n << ": double " << d.tau_B.transpose()
                                     << ", float " << f.tau_B.transpose();
        ++compared;
      }
    }
  EXPECT_GT(compared, 10000) << "skipped " << skipped;
  kt::report("largest relative difference, float against double torque (-)", worst);
  kt::report("states compared (count)", compared);
}

// The guards of tol::Precision<float> report the states that float cannot
// resolve, where double still can: a status and zero torque, never a NaN.
TEST(Precision, FloatGuardsReportWhatFloatCannotResolve) {
  const kt::Example ex = kt::example1();
  FtsmcConfig c;
  c.inertia_B = ex.inertia;
  c.psi_max = 1e6;  // the barrier near a cone is large; keep h > 0 to reach the guard
  FtsmcLaw<double> law_d(c, ex.cones_N);
  FtsmcLaw<float> law_f(c.cast<float>(), ex.cones_N.cast<float>());
  kt::Rng rng = kt::makeRng(1402);
  const AttitudeReference ref;
  for (int n = 0; n < 50; ++n) {
    // At m = 1e-7 from the cone: inside float's guard (1e-6), outside double's (1e-14).
    const Mat3 R0 = kt::randomAdmissible(rng, ex.cones_N, 0.05);
    AttitudeState x;
    x.R_NB = kt::placeAtMargin(R0, ex.cones_N, 0, 1e-7);
    ASSERT_NEAR(kt::marginOf(ex.cones_N, 0, x.R_NB), 1e-7, 1e-12);
    const ControlOutput d = law_d.update(x, ref, 0.0);
    const ControlOutputT<float> f = law_f.update(x.cast<float>(), ref.cast<float>(), 0.0f);
    EXPECT_EQ(d.diag.status, DomainStatus::Ok);
    EXPECT_EQ(f.diag.status, DomainStatus::InsideCone);
    EXPECT_EQ(f.tau_B, Vec3T<float>::Zero());
    // At m = 1e-4 the float law runs, with a finite torque.
    x.R_NB = kt::placeAtMargin(R0, ex.cones_N, 0, 1e-4);
    const ControlOutputT<float> g = law_f.update(x.cast<float>(), ref.cast<float>(), 0.0f);
    EXPECT_EQ(g.diag.status, DomainStatus::Ok);
    EXPECT_TRUE(g.tau_B.allFinite());
  }
  // Near the antipode: at 1 + tr R_e = 4 sin^2(delta/2) = 1e-10 float reports
  // it, double does not (its guard is 1e-24).
  FtsmcConfig u = c;
  u.constrained = false;
  FtsmcLaw<double> free_d(u, ConeSet());
  FtsmcLaw<float> free_f(u.cast<float>(), ConeSetT<float>());
  for (int n = 0; n < 50; ++n) {
    AttitudeState x;
    x.R_NB = kt::nearPi(kt::randomUnit(rng), 1e-5);
    const ControlOutputT<float> f = free_f.update(x.cast<float>(), ref.cast<float>(), 0.0f);
    EXPECT_EQ(free_d.update(x, ref, 0.0).diag.status, DomainStatus::Ok);
    EXPECT_EQ(f.diag.status, DomainStatus::Antipodal);
    EXPECT_EQ(f.tau_B, Vec3T<float>::Zero());
  }
}

// Across the epsilon of f_p, and at e_r = 0, the float law matches the double
// one (the switch of slidingTerms at |e_r| = epsilon is C^1).
TEST(Precision, FloatMatchesDoubleAcrossTheEpsilonOfFp) {
  const kt::Example ex = kt::example1();
  FtsmcConfig c;
  c.inertia_B = ex.inertia;
  FtsmcLaw<double> law_d(c, ex.cones_N);
  FtsmcLaw<float> law_f(c.cast<float>(), ex.cones_N.cast<float>());
  const AttitudeReference ref;
  int compared = 0;
  for (double angle : {0.0, 0.5 * c.sliding.epsilon, 0.999 * c.sliding.epsilon, 1.001 * c.sliding.epsilon,
                       2.0 * c.sliding.epsilon}) {
    // |e_r| ~ sin(angle/2) near the identity with the cone far away: rotate about z.
    AttitudeState x;
    x.R_NB = kt::expq(Vec3(0.0, 0.0, 2.0 * std::asin(angle)));
    x.omega_BN_B = Vec3(0.013, -0.021, 0.017);
    const ControlOutput d = law_d.update(x, ref, 0.0);
    ASSERT_EQ(d.diag.status, DomainStatus::Ok);
    if (d.diag.S.cwiseAbs().minCoeff() < kSwitchGuard) continue;
    const ControlOutputT<float> f = law_f.update(x.cast<float>(), ref.cast<float>(), 0.0f);
    EXPECT_LE((f.tau_B.cast<double>() - d.tau_B).norm(), kFloatTorque * d.tau_B.norm()) << "|e_r| = " << angle;
    ++compared;
  }
  EXPECT_EQ(compared, 5);
}

// The flight question: the whole Example 1 run with the law in float (the
// plant in double) keeps the cone, and its closest approach is that of the
// double run to 0.01 deg.
TEST(Precision, FloatExample1KeepsTheConeAsTheDoubleRunDoes) {
  const Scenario d = loadScenario(scenarioPath("example1.toml"));
  const Scenario f = loadScenario(scenarioPath("example1.toml"), {{"controller.scalar", "\"float\""}});
  ASSERT_EQ(f.controller.scalar, ScalarKind::Float);
  SimulationOptions opt;
  opt.keep_trajectory = false;
  const RunSummary rd = simulate(d, opt).summary;
  const RunSummary rf = simulate(f, opt).summary;
  ASSERT_EQ(rf.status, DomainStatus::Ok);
  ASSERT_TRUE(rd.min_margin_deg && rf.min_margin_deg);
  EXPECT_FALSE(rf.violated);
  EXPECT_GT(*rf.min_margin_deg, 0.0);
  EXPECT_NEAR(*rf.min_margin_deg, *rd.min_margin_deg, 0.01);
  ASSERT_TRUE(rf.settle_time_s) << "the float run settles";
  kt::report("Example 1 min margin, double (deg)", *rd.min_margin_deg);
  kt::report("Example 1 min margin, float (deg)", *rf.min_margin_deg);
  kt::report("Example 1 settling time, double (s)", rd.settle_time_s.value_or(NAN));
  kt::report("Example 1 settling time, float (s)", *rf.settle_time_s);
}

// The baselines in float: their torques at random admissible states (no sgn:
// no state is excluded), and their whole runs.
TEST(Precision, FloatBaselinesMatchTheirDoubleLaws) {
  const kt::Example ex = kt::example2();
  KulumaniLeeConfig k = defaultKulumaniLeeConfig(ex.inertia);
  const GeometricPdConfig g = defaultGeometricPdConfig(ex.inertia);
  KulumaniLeeLaw<double> kl_d(k, ex.cones_N);
  KulumaniLeeLaw<float> kl_f(k.cast<float>(), ex.cones_N.cast<float>());
  const GeometricPdLaw<double> pd_d(g);
  const GeometricPdLaw<float> pd_f(g.cast<float>());
  kt::Rng rng = kt::makeRng(1404);
  double worst_kl = 0.0, worst_pd = 0.0, worst_rate = 0.0;
  for (int n = 0; n < 5000; ++n) {
    AttitudeState x;
    AttitudeReference ref;
    do {
      x.R_NB = kt::randomRotation(rng);
    } while (ex.cones_N.minAngularMargin(x.R_NB) < 0.02);
    ref.R_ND = kt::randomRotation(rng);
    x.omega_BN_B = kt::randomInBall(rng, 0.05);
    ref.omega_DN_D = kt::randomInBall(rng, 0.02);
    const Vec3 z = kt::randomInBall(rng, 0.5);
    kl_d.setInternalState(z);
    kl_f.setInternalState(z.cast<float>());
    const ControlOutput d = kl_d.update(x, ref, 1.0);
    const ControlOutputT<float> f = kl_f.update(x.cast<float>(), ref.cast<float>(), 1.0f);
    ASSERT_EQ(d.diag.status, DomainStatus::Ok);
    ASSERT_EQ(f.diag.status, DomainStatus::Ok);
    worst_kl = std::max(worst_kl, (f.tau_B.cast<double>() - d.tau_B).norm() / d.tau_B.norm());
    const Vec3 rd = kl_d.internalStateRate(x, ref, 1.0);
    const Vec3T<float> rf = kl_f.internalStateRate(x.cast<float>(), ref.cast<float>(), 1.0f);
    worst_rate = std::max(worst_rate, (rf.cast<double>() - rd).norm() / rd.norm());
    const ControlOutput pd = pd_d.update(x, ref, 1.0);
    const ControlOutputT<float> pf = pd_f.update(x.cast<float>(), ref.cast<float>(), 1.0f);
    worst_pd = std::max(worst_pd, (pf.tau_B.cast<double>() - pd.tau_B).norm() / pd.tau_B.norm());
  }
  EXPECT_LE(worst_kl, kFloatTorque);
  EXPECT_LE(worst_rate, kFloatTorque);
  EXPECT_LE(worst_pd, kFloatTorque);
  kt::report("kulumani-lee: largest relative torque difference, float against double (-)", worst_kl);
  kt::report("kulumani-lee: largest relative estimate-rate difference (-)", worst_rate);
  kt::report("geometric-pd: largest relative torque difference (-)", worst_pd);

  // The runs, law in float (kulumani-lee's estimate integrated by the
  // simulator in double, handed to the law in float).
  for (const auto& [file, law] : {std::pair{"kulumani_lee_multi_adaptive.toml", "\"kulumani-lee\""},
                                  std::pair{"example1.toml", "\"geometric-pd\""}}) {
    SimulationOptions opt;
    opt.keep_trajectory = false;
    const RunSummary rd = simulate(loadScenario(scenarioPath(file), {{"controller.law", law}}), opt).summary;
    const RunSummary rf =
        simulate(loadScenario(scenarioPath(file), {{"controller.law", law}, {"controller.scalar", "\"float\""}}), opt)
            .summary;
    ASSERT_TRUE(rd.min_margin_deg && rf.min_margin_deg) << file;
    EXPECT_EQ(rf.violated, rd.violated) << file;
    EXPECT_NEAR(*rf.min_margin_deg, *rd.min_margin_deg, 0.01) << file;
    kt::report((std::string(file) + ", " + law + ": min margin, double (deg)").c_str(), *rd.min_margin_deg);
    kt::report((std::string(file) + ", " + law + ": min margin, float (deg)").c_str(), *rf.min_margin_deg);
  }
}

// The safety filter in float against the filter in double, at random states
// near and far from Example 2's cones, with nominal torques inside and outside
// the box. Where the two take the same decisions (flags and critical cone:
// a decision flips only where a row or a bound is within rounding of its
// threshold), the torques agree to kFloatTorque of the box's size and the
// barrier to 1e-5 rad.
TEST(Precision, FloatFilterMatchesTheDoubleFilter) {
  const kt::Example ex = kt::example2();
  SafetyConfig cfg;
  cfg.enabled = true;
  cfg.alpha = 1.0;
  BrakingEnvelope env;
  env.max_torque_B = Vec3(1.0, 1.0, 1.0);
  env.disturbance_bound = 0.1;
  const SafetyFilter fd = checked(SafetyFilter::make(cfg, ex.cones_N, ex.inertia, env, 0.01));
  const SafetyFilterT<float> ff = checked(SafetyFilterT<float>::make(cfg, ex.cones_N, ex.inertia, env, 0.01));
  kt::Rng rng = kt::makeRng(1403);
  int same = 0, differ = 0, active = 0;
  double worst_tau = 0.0, worst_h = 0.0;
  for (int n = 0; n < 20000; ++n) {
    AttitudeState x;
    do {
      x.R_NB = kt::randomRotation(rng);
    } while (ex.cones_N.minAngularMargin(x.R_NB) < 0.005);
    x.omega_BN_B = kt::randomInBall(rng, 0.05);
    const Vec3 tau = 3.0 * kt::randomInBall(rng, 1.0);
    const SafetyStep d = fd.apply(x, tau);
    const SafetyStepT<float> f = ff.apply(x.cast<float>(), tau.cast<float>());
    if (d.active != f.active || d.infeasible != f.infeasible || d.clipped != f.clipped || d.cone != f.cone) {
      ++differ;
      continue;
    }
    ++same;
    active += d.active;
    worst_tau = std::max(worst_tau, (f.tau_B.cast<double>() - d.tau_B).norm() / env.max_torque_B.norm());
    worst_h = std::max(worst_h, std::abs(static_cast<double>(f.h_min) - d.h_min));
  }
  EXPECT_LE(differ, 20000 / 1000) << "decisions that differ between float and double";
  EXPECT_GT(active, 1000) << "the sample exercises the barrier row";
  EXPECT_LE(worst_tau, kFloatTorque);
  EXPECT_LE(worst_h, 1e-5);
  kt::report("filter: samples whose decisions differ (count)", differ);
  kt::report("filter: samples where the row was active (count)", active);
  kt::report("filter: largest torque difference / |U| (-)", worst_tau);
  kt::report("filter: largest h_min difference (rad)", worst_h);
}

// Law and filter in float, the plant in double: Example 2 in a 1 N*m box
// keeps its cones, as the double run does.
TEST(Precision, FloatLawAndFilterKeepExample2InABox) {
  const std::vector<Override> box = {{"actuator.max_torque", "[1, 1, 1]"}, {"safety.filter", "\"cbf\""}};
  std::vector<Override> fl = box;
  fl.push_back({"controller.scalar", "\"float\""});
  SimulationOptions opt;
  opt.keep_trajectory = false;
  const RunSummary rd = simulate(loadScenario(scenarioPath("example2.toml"), box), opt).summary;
  const RunSummary rf = simulate(loadScenario(scenarioPath("example2.toml"), fl), opt).summary;
  ASSERT_TRUE(rd.min_margin_deg && rf.min_margin_deg);
  EXPECT_FALSE(rd.violated);
  EXPECT_FALSE(rf.violated);
  EXPECT_GT(rf.filter_active_steps, 0);
  EXPECT_NEAR(*rf.min_margin_deg, *rd.min_margin_deg, 0.01);
  kt::report("Example 2, 1 N m box, filter: min margin, double (deg)", *rd.min_margin_deg);
  kt::report("Example 2, 1 N m box, filter: min margin, float (deg)", *rf.min_margin_deg);
  kt::report("Example 2, 1 N m box, filter: active steps, double (count)", static_cast<double>(rd.filter_active_steps));
  kt::report("Example 2, 1 N m box, filter: active steps, float (count)", static_cast<double>(rf.filter_active_steps));
}

// cast<double>() of a double cone set is that set, bit for bit: the boresight
// is not normalised again (once broke the filter's h_min, which must equal
// brakingBarrier's to the bit, under clang; make sanitize found it).
TEST(Precision, DoubleCastOfAConeSetIsTheSet) {
  kt::Rng rng = kt::makeRng(1405);
  int renormalised_would_move = 0;
  for (int n = 0; n < 500; ++n) {
    ConeSet cones = kt::conesOn(kt::randomUnit(rng) * kt::uniform(rng, 0.5, 2.0));
    kt::add(cones, kt::cone(kt::randomUnit(rng), 0.2));
    const ConeSet c = cones.cast<double>();
    const Vec3& g = cones.boresight();
    ASSERT_EQ(c.boresight(), g);
    ASSERT_EQ(c[0].axis, cones[0].axis);
    ASSERT_EQ(c[0].cos_half, cones[0].cos_half);
    renormalised_would_move += (g / g.norm()) != g;
  }
  EXPECT_GT(renormalised_would_move, 0) << "the sample holds boresights that a second normalisation moves";
}

// The barrier takes one logarithm of the margins' product. Eight cones with
// the boresight 1e-4 rad outside each (m ~ 1.7e-5) make a product of ~1e-38,
// below float's normal range: the product must be folded into the sum of
// logarithms (tol::Precision<float>::kLogProductFloor) and Psi_y stay that
// of the sum of eight logarithms, here in double from the definition.
TEST(Precision, FloatBarrierSumFoldsAProductBelowTheNormalRange) {
  const Vec3 g = Vec3::UnitX();
  ConeSet cones = kt::conesOn(g);
  const double theta = 10.0 * std::numbers::pi / 180.0, delta = 1e-4;
  for (int k = 0; k < 8; ++k) {
    const double az = 2.0 * std::numbers::pi * k / 8.0;
    const Vec3 n(0.0, std::cos(az), std::sin(az));  // the tilt direction, perpendicular to g
    kt::add(cones, kt::cone(std::cos(theta + delta) * g + std::sin(theta + delta) * n, theta));
  }
  double want = 0.0, prod = 1.0;
  for (int i = 0; i < cones.size(); ++i) {
    const double m = cones.margin(i, Mat3::Identity());
    want += (std::log(m) - cones[i].log_norm) / 20.0;
    prod *= m;
  }
  ASSERT_LT(static_cast<float>(prod), tol::Precision<float>::kLogProductFloor);  // the fold is needed
  const PotentialEvalT<float> pf = evaluatePotential<float>(Mat3T<float>::Identity(), cones.cast<float>(), 20.0f, true, true);
  const PotentialEval pd = evaluatePotential(Mat3::Identity(), cones, 20.0, true, true);
  ASSERT_EQ(pf.status, DomainStatus::Ok);
  kt::report("float Psi_y with a folded product, relative to the definition", std::abs(pf.psi_y - want) / std::abs(want));
  EXPECT_LE(std::abs(pf.psi_y - want), 1e-3 * std::abs(want));  // m itself carries float rounding of 1e-7 / 1.7e-5
  EXPECT_LE(std::abs(pd.psi_y - want), 1e-12 * std::abs(want));
  EXPECT_TRUE(std::isfinite(pf.psi) && pf.e_r.allFinite());
}
