// The control layer's refusals as values (keepout::Result, Status): what
// used to throw in core and control now says why and leaves its object as
// it was. Built, with the layer, without exceptions or RTTI
// (tests/CMakeLists.txt): compiling this file is half the test.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "test_support.hpp"

using namespace keepout;

#if defined(__cpp_exceptions) || defined(__GXX_RTTI)
#error "the control layer's tests build with -fno-exceptions -fno-rtti"
#endif

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Two sets hold the same cones and sensors, bit for bit.
bool sameSet(const ConeSet& a, const ConeSet& b) {
  if (a.size() != b.size() || a.sensorCount() != b.sensorCount()) return false;
  for (int k = 0; k < a.sensorCount(); ++k)
    if (a.boresight(k) != b.boresight(k)) return false;
  for (int i = 0; i < a.size(); ++i)
    if (a[i].axis != b[i].axis || a[i].cos_half != b[i].cos_half || a[i].g != b[i].g || a[i].sensor != b[i].sensor)
      return false;
  return true;
}

}  // namespace

TEST(ControlLayer, ACouldNotBeConeIsRefusedWithItsReason) {
  for (const Vec3& axis : {Vec3(Vec3::Zero()), Vec3(kNaN, 0, 0), Vec3(kInf, 1, 0), Vec3(1e300, 1e300, 0)}) {
    const Result<Cone> c = Cone::fromAxisAngle(axis, 0.3);
    ASSERT_FALSE(c);
    EXPECT_EQ(c.error().code, ErrorCode::InvalidArgument);
    EXPECT_STREQ(c.error().message, "cone axis must be finite and non-zero");
    EXPECT_FALSE(Cone::keepIn(axis, 0.3));
  }
  for (double half : {0.0, -0.1, std::numbers::pi, 4.0, kNaN, kInf}) {
    const Result<Cone> c = Cone::keepIn(Vec3::UnitY(), half);
    ASSERT_FALSE(c) << half;
    EXPECT_STREQ(c.error().message, "cone half-angle must be in (0, pi) rad");
  }
  // Inside the domain, the cone itself: its axis normalised, the half-angle's cosine.
  const Cone c = kt::ok(Cone::fromAxisAngle(Vec3(0, 3, 4), 0.3));
  EXPECT_NEAR((c.axis - Vec3(0, 0.6, 0.8)).norm(), 0.0, 1e-16);
  EXPECT_EQ(c.cos_half, std::cos(0.3));
}

TEST(ControlLayer, AFullSetRefusesTheNextConeAndStaysAsItWas) {
  kt::Rng rng = kt::makeRng(3201);
  ConeSet set;
  for (int i = 0; i < kMaxCones; ++i) kt::add(set, kt::cone(kt::randomUnit(rng), 0.1));
  const ConeSet before = set;
  const Status s = set.add(kt::cone(Vec3::UnitZ(), 0.2));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::CapacityExceeded);
  EXPECT_STREQ(s.error().message, "at most 16 keep-out cones are supported");
  EXPECT_TRUE(sameSet(set, before));
}

// A moving sky sets each cone where it is (setMotion): the stored cone is
// the one the factories build at that axis and half-angle, bit for bit in
// its cosine and normaliser, for a keep-out cone and a keep-in zone (whose
// keep-out mirror negates the half-angle's rates and keeps w).
TEST(ControlLayer, SetMotionPlacesAConeAsTheFactoriesWouldAndRefusesOutsideItsDomain) {
  kt::Rng rng = kt::makeRng(3207);
  ConeSet set;
  kt::add(set, kt::cone(Vec3::UnitX(), 0.3));
  kt::add(set, kt::keepInZone(Vec3::UnitY(), 1.2));
  EXPECT_FALSE(set.moving());
  for (int trial = 0; trial < 50; ++trial) {
    ConeMotion m;
    m.axis = 3.0 * kt::randomUnit(rng);
    m.axis_rate = 1e-3 * kt::randomUnit(rng).cross(m.axis);
    m.axis_rate_dot = 1e-6 * kt::randomUnit(rng);
    m.half_angle = 0.05 + 3.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    m.half_angle_rate = 1e-4;
    m.half_angle_accel = -2e-7;
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(set.setMotion(i, m));
      const Cone want = i == 0 ? kt::cone(m.axis, m.half_angle) : kt::keepInZone(m.axis, m.half_angle);
      const Cone& c = set[i];
      EXPECT_EQ(c.axis, want.axis);
      EXPECT_EQ(c.half_angle, want.half_angle);
      EXPECT_EQ(c.cos_half, want.cos_half);
      EXPECT_EQ(c.log_norm, want.log_norm);
      EXPECT_EQ(c.zoneHalfAngle(), m.half_angle);
      EXPECT_EQ(c.kind, want.kind);
      EXPECT_EQ(c.axis_rate, m.axis_rate);
      EXPECT_EQ(c.axis_rate_dot, m.axis_rate_dot);
      EXPECT_EQ(c.half_angle_rate, i == 0 ? 1e-4 : -1e-4);
      EXPECT_EQ(c.half_angle_accel, i == 0 ? -2e-7 : 2e-7);
    }
    EXPECT_TRUE(set.moving());
  }
  // The float set carries the motion; a rotated set rotates w and its rate.
  const ConeSetT<float> f = set.cast<float>();
  EXPECT_EQ(f[1].half_angle_rate, static_cast<float>(set[1].half_angle_rate));
  const Mat3 R = so3::exp(Vec3(0.3, -0.2, 0.9));
  const ConeSet d = set.inFrame(R);
  EXPECT_NEAR((d[0].axis_rate_dot - R.transpose() * set[0].axis_rate_dot).norm(), 0.0, 1e-22);
  // A cone set back at rest is no longer moving.
  ConeMotion rest;
  rest.half_angle = 0.4;
  ASSERT_TRUE(set.setMotion(0, rest));
  ASSERT_TRUE(set.setMotion(1, rest));
  EXPECT_FALSE(set.moving());
  // Outside the domain: refused by name, the set as it was.
  const ConeSet before = set;
  ConeMotion bad = rest;
  bad.half_angle = std::numbers::pi;
  EXPECT_STREQ(set.setMotion(0, bad).error().message, "cone half-angle must be in (0, pi) rad");
  bad = rest;
  bad.axis = Vec3(kNaN, 0, 0);
  EXPECT_STREQ(set.setMotion(0, bad).error().message, "cone axis must be finite and non-zero");
  bad = rest;
  bad.half_angle_rate = kInf;
  EXPECT_STREQ(set.setMotion(1, bad).error().message, "a cone's rates must be finite");
  EXPECT_STREQ(set.setMotion(2, rest).error().message, "a cone index must be one of the set's");
  EXPECT_TRUE(sameSet(set, before));
}

TEST(ControlLayer, SensorsAreRefusedOutsideTheirDomainAndTheSetStaysAsItWas) {
  ConeSet set;
  kt::add(set, kt::cone(Vec3::UnitY(), 0.2));
  for (int k = 1; k < kMaxSensors; ++k) EXPECT_EQ(kt::ok(set.addSensor(Vec3(0, 0, k))), k);
  const ConeSet before = set;
  const Result<int> ninth = set.addSensor(Vec3::UnitX());
  ASSERT_FALSE(ninth);
  EXPECT_EQ(ninth.error().code, ErrorCode::CapacityExceeded);
  EXPECT_STREQ(ninth.error().message, "at most 8 sensors are supported");
  for (const Vec3& g : {Vec3(Vec3::Zero()), Vec3(kNaN, 1, 0), Vec3(0, kInf, 0)}) {
    const Status s = set.setSensor(0, g);
    ASSERT_FALSE(s);
    EXPECT_STREQ(s.error().message, "boresight must be finite and non-zero");
    EXPECT_FALSE(ConeSet::withBoresight(g));
  }
  EXPECT_STREQ(set.setSensor(kMaxSensors, Vec3::UnitX()).error().message, "a sensor index must be one of the set's");
  EXPECT_STREQ(set.setSensor(-1, Vec3::UnitX()).error().message, "a sensor index must be one of the set's");
  EXPECT_STREQ(set.add(kt::cone(Vec3::UnitY(), 0.2), kMaxSensors).error().message,
               "a cone's sensor must be one of the set's");
  EXPECT_FALSE(set.add(kt::cone(Vec3::UnitY(), 0.2), -1));
  EXPECT_TRUE(sameSet(set, before)) << "a refusal changes nothing";
  // withBoresight normalises, as the set's sensor 0.
  EXPECT_EQ(kt::conesOn(Vec3(0, 0, -2)).boresight(0), Vec3(0, 0, -1));
}

TEST(ControlLayer, TheFactoryBuildsEveryLawAndRefusesAnUnknownOne) {
  const kt::Example ex = kt::example2();
  for (LawKind law : kAllLaws)
    for (ScalarKind scalar : {ScalarKind::Double, ScalarKind::Float}) {
      ControllerSpec spec;
      spec.law = law;
      spec.scalar = scalar;
      const Result<std::unique_ptr<AttitudeController>> c = makeController(spec, ex.cones_N);
      ASSERT_TRUE(c) << toString(law);
      EXPECT_STREQ((*c)->name(), toString(law));
    }
  ControllerSpec bad;
  bad.law = static_cast<LawKind>(99);  // a cast from a bad integer
  const Result<std::unique_ptr<AttitudeController>> c = makeController(bad, ex.cones_N);
  ASSERT_FALSE(c);
  EXPECT_STREQ(c.error().message, "makeController: unknown LawKind (not one of kAllLaws)");
}

// resolveAutoLambda refuses a start outside the domain with the loader's
// message and leaves the spec as it was; inside, lambda follows the
// smallest value (autoLambda), and that value is the one at which
// |S(0)| = rho(0): the constraint itself is the oracle.
TEST(ControlLayer, AutoLambdaRefusesAStartOutsideTheDomainAndLeavesTheSpec) {
  const kt::Example ex = kt::example1();
  kt::Rng rng = kt::makeRng(3202);
  ControllerSpec spec;
  spec.ftsmc.inertia_B = ex.inertia;
  const AttitudeReference ref{ex.R_d, Vec3::Zero(), Vec3::Zero()};

  AttitudeState inside;
  inside.R_NB = kt::placeAtMargin(kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2), ex.cones_D, 0, -0.01);
  ControllerSpec s = spec;
  Status st = resolveAutoLambda(s, ex.cones_N, inside, ref);
  ASSERT_FALSE(st);
  EXPECT_STREQ(st.error().message, "initial state outside the admissible set: inside_cone");
  EXPECT_EQ(s.ftsmc.lambda, spec.ftsmc.lambda);
  EXPECT_EQ(s.lambda_smallest, spec.lambda_smallest);

  s.ftsmc.psi_max = 1e-12;
  const AttitudeState far{kt::randomAdmissible(rng, ex.cones_D, 1e-2, 1e-2, 0.5), Vec3::Zero()};
  st = resolveAutoLambda(s, ex.cones_N, far, ref);
  ASSERT_FALSE(st);
  EXPECT_STREQ(st.error().message, "Psi(R_e(0)) >= psi_max: raise controller.psi_max");

  // Turning at 0.5 rad/s: |S(0)| exceeds the barrier-free rho, so lambda_smallest > 0.
  const AttitudeState x{far.R_NB, 0.5 * kt::randomUnit(rng)};
  s = spec;
  kt::ok(resolveAutoLambda(s, ex.cones_N, x, ref), "resolveAutoLambda");
  EXPECT_EQ(s.ftsmc.lambda, autoLambda(s.lambda_smallest));
  ASSERT_GT(s.lambda_smallest, 0.0);
  FtsmcConfig c = s.ftsmc;
  c.lambda = s.lambda_smallest;
  FtsmcLaw<double> law(c, ex.cones_N);
  const ControlOutput o = law.update(x, ref, 0.0);
  EXPECT_NEAR(o.diag.S.norm(), o.diag.rho, 1e-12 * o.diag.rho) << "at lambda_smallest the start sits on |S| = rho";
}

// A finite start whose lambda overflows is NonFinite, not an infinite lambda
// (the C interface's fuzz harness found it: a huge rate, and h at the edge
// of the subnormals), and the output is left as it was.
TEST(ControlLayer, TheSmallestLambdaNeverOverflowsToInfinity) {
  const kt::Example ex = kt::example1();
  FtsmcConfig c;
  c.inertia_B = ex.inertia;
  FtsmcLaw<double> law(c, ex.cones_N);
  const AttitudeReference ref{ex.R_d, Vec3::Zero(), Vec3::Zero()};
  const AttitudeState fast{ex.R_d, Vec3(1e200, -1e200, 1e200)};
  double lambda = -7.0;
  EXPECT_EQ(law.smallestLambda(fast, ref, lambda), DomainStatus::NonFinite);
  EXPECT_EQ(lambda, -7.0);
  FtsmcLaw<float> single(c.cast<float>(), ex.cones_N.cast<float>());
  float lambda_f = -7.0f;
  EXPECT_EQ(single.smallestLambda(AttitudeStateT<float>{ex.R_d.cast<float>(), Vec3T<float>(1e30f, 0, 1e30f)},
                                  ref.cast<float>(), lambda_f),
            DomainStatus::NonFinite);
  EXPECT_EQ(lambda_f, -7.0f);
  // An ordinary start: Ok and finite.
  EXPECT_EQ(law.smallestLambda({ex.R_d, Vec3(0.1, 0, 0)}, ref, lambda), DomainStatus::Ok);
  EXPECT_TRUE(std::isfinite(lambda) && lambda >= 0.0);
}

TEST(ControlLayer, TheFilterRefusesEachConditionOfItsDomainByName) {
  const kt::Example ex = kt::example2();
  SafetyConfig cfg;
  cfg.enabled = true;
  BrakingEnvelope env;
  env.max_torque_B = Vec3::Ones();
  env.disturbance_bound = 0.1;
  ASSERT_TRUE(SafetyFilter::make(cfg, ex.cones_N, ex.inertia, env, 0.01));
  const auto refusal = [&](SafetyConfig c, BrakingEnvelope e, double period, const Mat3& J) {
    const Result<SafetyFilter> f = SafetyFilter::make(c, ex.cones_N, J, e, period);
    return f ? "" : f.error().message;
  };
  BrakingEnvelope e = env;
  e.max_torque_B.z() = kInf;
  EXPECT_STREQ(refusal(cfg, e, 0.01, ex.inertia),
               "the safety filter needs a finite torque box with every component > 0: set [actuator] max_torque");
  e = env;
  e.disturbance_bound = 1.0;
  EXPECT_STREQ(refusal(cfg, e, 0.01, ex.inertia),
               "the safety filter needs min_k max_torque_k > disturbance.bound (the braking left after the worst "
               "disturbance): raise [actuator] max_torque or lower [disturbance] bound");
  EXPECT_STREQ(refusal(cfg, env, 0.0, ex.inertia), "the safety filter needs control_period > 0");
  SafetyConfig c = cfg;
  c.alpha = 101.0;
  EXPECT_STREQ(refusal(c, env, 0.01, ex.inertia), "safety.alpha must be in (0, 1/control_period]");
  c = cfg;
  c.buffer_rad = -1e-3;
  EXPECT_STREQ(refusal(c, env, 0.01, ex.inertia), "safety.buffer_deg must be >= 0");
  EXPECT_STREQ(refusal(cfg, env, 0.01, Mat3(Vec3(1, -1, 1).asDiagonal())),
               "the safety filter needs a symmetric positive-definite inertia");
  ConeSet turning = ex.cones_N;
  Cone moving = turning[0];
  moving.axis_rate = Vec3(0, 0, 1e-3);
  kt::add(turning, moving);
  const Result<SafetyFilter> f = SafetyFilter::make(cfg, turning, ex.inertia, env, 0.01);
  ASSERT_FALSE(f);
  EXPECT_STREQ(f.error().message,
               "the safety filter's braking barrier holds for fixed cone axes only: every axis_rate must be zero");
}

namespace {

// Two sets hold the same cones and sensors, bit for bit in every field.
bool identicalSet(const ConeSet& a, const ConeSet& b) {
  if (!sameSet(a, b) || a.moving() != b.moving() || a.oneSensor() != b.oneSensor()) return false;
  for (int i = 0; i < a.size(); ++i) {
    const Cone &x = a[i], &y = b[i];
    if (x.half_angle != y.half_angle || x.log_norm != y.log_norm || x.zone_half_angle != y.zone_half_angle ||
        x.kind != y.kind || x.axis_rate != y.axis_rate || x.axis_rate_dot != y.axis_rate_dot ||
        x.half_angle_rate != y.half_angle_rate || x.half_angle_accel != y.half_angle_accel)
      return false;
  }
  return true;
}

}  // namespace

// What a law does with a moving sky each control period, in place: take the
// cones (setConesFrom) and form them at its time in the desired frame
// (setAtTimeInFrame). Each is the whole-set operation it replaces, bit for
// bit: the assignment, and atTime(dt).inFrame(R_ND). A setMotion that keeps
// a cone's half-angle (a Sun or Moon cone's, each step) keeps its cosine and
// normaliser, and they are still the factories'.
TEST(ControlLayer, TheInPlaceConeUpdatesAreTheWholeSetOperationsBitForBit) {
  kt::Rng rng = kt::makeRng(3215);
  ConeSet built;
  ASSERT_TRUE(built.addSensor(Vec3(0.0, 1.0, 1.0)));
  kt::add(built, kt::cone(kt::randomUnit(rng), 0.4));
  kt::add(built, kt::keepInZone(kt::randomUnit(rng), 1.1), 1);
  kt::add(built, kt::cone(kt::randomUnit(rng), 0.2));
  for (int trial = 0; trial < 30; ++trial) {
    ConeSet given = built;
    for (int i = 0; i < given.size(); ++i) {
      ConeMotion m;
      m.axis = kt::randomUnit(rng);
      m.half_angle = given[i].zoneHalfAngle() + (i == 2 ? 0.0 : 0.01 * kt::uniform(rng, -1.0, 1.0));
      if (i != 1 || trial % 2 == 0) {  // cone 1 at rest in every other trial
        m.axis_rate = 1e-3 * kt::randomUnit(rng);
        m.axis_rate_dot = 1e-6 * kt::randomUnit(rng);
        m.half_angle_rate = 1e-4 * kt::uniform(rng, -1.0, 1.0);
      }
      ASSERT_TRUE(given.setMotion(i, m));
      // The same half-angle again, the axis elsewhere: cos_half and log_norm kept, and the factories'.
      m.axis = kt::randomUnit(rng);
      ASSERT_TRUE(given.setMotion(i, m));
      const Cone want = i == 1 ? kt::keepInZone(m.axis, m.half_angle) : kt::cone(m.axis, m.half_angle);
      EXPECT_EQ(given[i].axis, want.axis);
      EXPECT_EQ(given[i].cos_half, want.cos_half);
      EXPECT_EQ(given[i].log_norm, want.log_norm);
      EXPECT_EQ(given[i].half_angle, want.half_angle);
    }
    ConeSet held = built;
    held.setConesFrom(given);
    EXPECT_TRUE(identicalSet(held, given)) << "trial " << trial;
    const double dt = trial % 3 == 0 ? 0.0 : kt::uniform(rng, -20.0, 20.0);
    const Mat3 R_ND = so3::exp(kt::uniform(rng, 0.1, 3.0) * kt::randomUnit(rng));
    ConeSet in_d = built;
    in_d.setAtTimeInFrame(given, dt, R_ND);
    EXPECT_TRUE(identicalSet(in_d, given.atTime(dt).inFrame(R_ND))) << "trial " << trial;
    if (dt != 0.0) {
      EXPECT_FALSE(identicalSet(in_d, given.inFrame(R_ND)));  // the axes did turn over dt
    }
  }
}
