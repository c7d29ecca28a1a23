// Scenario loader: values, defaults, every rejection class, overrides,
// warnings and the automatic lambda. Scenarios are TOML strings.

#include <numbers>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "keepout/control/ftsmc.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/io/loader.hpp"

namespace keepout {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;  // [rad/deg]
const std::string kFile = "example1.toml";

// The paper's Example 1 with every key written out.
const std::string kExample1 = R"(name = "Paper Example 1: one keep-out cone"
[spacecraft]
inertia = [[250.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]
boresight = [1.0, 0.0, 0.0]
[[keep_out]]
axis = [0.9276, 0.3736, 0.0]
half_angle_deg = 12.0
[initial]
attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }
omega = [0.01, 0.01, 0.01]
[desired]
attitude = { rotvec = [0.0, 0.0, 0.0] }
omega = [0.0, 0.0, 0.0]
[disturbance]
model = "paper"
bound = 0.9
[controller]
law = "ftsmc"
alpha = 20.0
beta1 = 0.05
beta2 = 0.05
beta3 = 2.0
beta4 = 2.0
p = 0.6
q = 1.4
p1 = 0.6
q1 = 1.4
epsilon = 0.01
lambda = "auto"
psi_max = 10.0
boundary_layer = 0.0
[simulation]
duration = 20.0
control_period = 0.01
substeps = 1
output_every = 1
settle_tol_deg = 0.5
[actuator]
max_torque = [10, 10, 10]
[constraints]
strict_assumption3 = false
)";

const std::string kMinimal = R"([spacecraft]
inertia = [[250, 0, 0], [0, 400, 0], [0, 0, 300]]
boresight = [1, 0, 0]
[initial]
attitude = { rotvec = [0, 0, 1] }
)";

/// text with the whole line `from` replaced by `to` (which may span lines).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::string padded = "\n" + text;
  const std::size_t at = padded.find("\n" + from + "\n");
  if (at == std::string::npos) {
    ADD_FAILURE() << "line not found: " << from;
    return text;
  }
  return (padded.substr(0, at + 1) + to + padded.substr(at + 1 + from.size())).substr(1);
}

bool hasWarning(const Scenario& s, const std::string& part) {
  for (const std::string& w : s.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

std::string errorOf(const std::string& text, const std::vector<Override>& overrides = {}) {
  try {
    parseScenario(text, kFile, overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

Scenario loadOk(const std::string& text, const std::vector<Override>& overrides = {}) {
  try {
    return parseScenario(text, kFile, overrides);
  } catch (const ScenarioError& e) {
    ADD_FAILURE() << e.what();
    return {};
  }
}

// ---- valid files --------------------------------------------------------------

TEST(ScenarioParse, FullExample) {
  const Scenario s = loadOk(kExample1);
  EXPECT_EQ(s.name, "Paper Example 1: one keep-out cone");
  EXPECT_EQ(s.source, kFile);
  EXPECT_EQ(s.inertia_B, Vec3(250.0, 400.0, 300.0).asDiagonal().toDenseMatrix());
  EXPECT_EQ(s.controller.ftsmc.inertia_B, s.inertia_B);
  EXPECT_EQ(s.cones.boresight(), Vec3::UnitX());
  ASSERT_EQ(s.cones.size(), 1);
  const Vec3 axis(0.9276, 0.3736, 0.0);
  EXPECT_NEAR(s.cones[0].axis.norm(), 1.0, 1e-15);
  EXPECT_TRUE(s.cones[0].axis.isApprox(axis / axis.norm(), 1e-15));
  EXPECT_DOUBLE_EQ(s.cones[0].half_angle, 12.0 * kDeg);
  EXPECT_TRUE(s.initial.R_NB.isApprox(so3::exp(Vec3(0.0, 0.0, std::numbers::pi / 3.0)), 1e-15));
  EXPECT_EQ(s.initial.omega_BN_B, Vec3::Constant(0.01));
  EXPECT_TRUE(s.R_ND0.isApprox(Mat3::Identity(), 1e-15));
  EXPECT_EQ(s.omega_DN_D, Vec3::Zero());
  EXPECT_EQ(s.disturbance.kind, DisturbanceKind::Paper);
  EXPECT_EQ(s.disturbance_bound, 0.9);
  EXPECT_EQ(s.controller.ftsmc.tau_bar_d, 0.9);
  EXPECT_EQ(s.controller.law, LawKind::Ftsmc);
  EXPECT_TRUE(s.controller.ftsmc.constrained);
  EXPECT_EQ(s.controller.ftsmc.alpha, 20.0);
  EXPECT_EQ(s.controller.ftsmc.sliding.beta1, 0.05);
  EXPECT_EQ(s.controller.ftsmc.beta4, 2.0);
  EXPECT_EQ(s.controller.ftsmc.q1, 1.4);
  EXPECT_EQ(s.controller.ftsmc.psi_max, 10.0);
  EXPECT_TRUE(s.controller.lambda_auto);
  EXPECT_EQ(s.sim.duration, 20.0);
  EXPECT_EQ(s.sim.steps(), 2000);
  EXPECT_TRUE(s.actuator.enabled);
  EXPECT_EQ(s.actuator.max_torque, Vec3::Constant(10.0));
  EXPECT_TRUE(s.assumption3_holds);
  EXPECT_FALSE(s.strict_assumption3);
  // The paper's axis has norm 1.0000118: normalised with a warning.
  EXPECT_TRUE(hasWarning(s, "keep_out.0.axis"));
}

TEST(ScenarioParse, AttitudeFormsAgree) {
  const Mat3 R = so3::exp(Vec3(0.0, 0.0, std::numbers::pi / 3.0));
  const std::string rotvec = "attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }";
  const std::string quat = "attitude = { quaternion = [0.8660254037844387, 0, 0, 0.5] }";
  const std::string matrix =
      "attitude = { matrix = [[0.5, -0.8660254037844386, 0], [0.8660254037844386, 0.5, 0], [0, 0, 1]] }";
  EXPECT_TRUE(loadOk(replaced(kExample1, rotvec, quat)).initial.R_NB.isApprox(R, 1e-14));
  EXPECT_TRUE(loadOk(replaced(kExample1, rotvec, matrix)).initial.R_NB.isApprox(R, 1e-14));
}

TEST(ScenarioParse, QuaternionIsNormalisedWithWarning) {
  const Scenario s = loadOk(replaced(kExample1, "attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }",
                                     "attitude = { quaternion = [1.7320508075688772, 0, 0, 1.0] }"));
  EXPECT_TRUE(s.initial.R_NB.isApprox(so3::exp(Vec3(0.0, 0.0, std::numbers::pi / 3.0)), 1e-14));
  EXPECT_TRUE(hasWarning(s, "initial.attitude.quaternion"));
}

TEST(ScenarioParse, Defaults) {
  const Scenario s = loadOk(kMinimal);
  const FtsmcConfig d;  // the ERRATA gain set
  EXPECT_EQ(s.name, "example1");
  EXPECT_TRUE(s.cones.empty());
  EXPECT_EQ(s.initial.omega_BN_B, Vec3::Zero());
  EXPECT_EQ(s.R_ND0, Mat3::Identity());
  EXPECT_EQ(s.omega_DN_D, Vec3::Zero());
  EXPECT_EQ(s.disturbance.kind, DisturbanceKind::None);
  EXPECT_EQ(s.disturbance_bound, 0.0);
  EXPECT_EQ(s.controller.law, LawKind::Ftsmc);
  EXPECT_EQ(s.controller.ftsmc.alpha, 20.0);
  EXPECT_EQ(s.controller.ftsmc.sliding.beta1, 0.05);
  EXPECT_EQ(s.controller.ftsmc.sliding.beta2, 0.05);
  EXPECT_EQ(s.controller.ftsmc.beta3, 2.0);
  EXPECT_EQ(s.controller.ftsmc.beta4, 2.0);
  EXPECT_EQ(s.controller.ftsmc.sliding.p, 0.6);
  EXPECT_EQ(s.controller.ftsmc.sliding.q, 1.4);
  EXPECT_EQ(s.controller.ftsmc.p1, 0.6);
  EXPECT_EQ(s.controller.ftsmc.q1, 1.4);
  EXPECT_EQ(s.controller.ftsmc.sliding.epsilon, 0.01);
  EXPECT_EQ(s.controller.ftsmc.psi_max, 10.0);
  EXPECT_EQ(s.controller.ftsmc.boundary_layer, 0.0);
  EXPECT_EQ(s.controller.ftsmc.alpha, d.alpha);
  EXPECT_TRUE(s.controller.lambda_auto);
  EXPECT_EQ(s.sim.duration, 200.0);
  EXPECT_EQ(s.sim.control_period, 0.01);
  EXPECT_EQ(s.sim.substeps, 1);
  EXPECT_EQ(s.sim.output_every, 1);
  EXPECT_EQ(s.sim.settle_tol_deg, 0.5);
  EXPECT_EQ(s.sim.steps(), 20000);
  EXPECT_FALSE(s.actuator.enabled);
  EXPECT_FALSE(s.strict_assumption3);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(ScenarioParse, BoundDefaultsToAmplitudeBound) {
  const Scenario s = loadOk(kMinimal + "[disturbance]\nmodel = \"paper\"\n");
  EXPECT_DOUBLE_EQ(s.disturbance_bound, 0.5 * std::sqrt(3.0));
  EXPECT_EQ(s.controller.ftsmc.tau_bar_d, s.disturbance_bound);
  EXPECT_TRUE(s.warnings.empty());
  const Scenario c = loadOk(kMinimal + "[disturbance]\nmodel = \"sinusoid\"\namplitude = [0.3, 0, 0.4]\n"
                                       "frequency = [1, 2, 3]\n");
  EXPECT_DOUBLE_EQ(c.disturbance_bound, 0.5);
  EXPECT_EQ(c.disturbance.phase, Vec3::Zero());
}

TEST(ScenarioParse, ReferenceAtRotatesAtConstantRate) {
  const Scenario s = loadOk(kMinimal + "[desired]\nattitude = { rotvec = [0, 0.2, 0] }\nomega = [0.01, 0, 0.02]\n");
  const AttitudeReference r = s.referenceAt(3.0);
  EXPECT_TRUE(r.R_ND.isApprox(so3::exp(Vec3(0, 0.2, 0)) * so3::exp(3.0 * Vec3(0.01, 0, 0.02)), 1e-15));
  EXPECT_EQ(r.omega_DN_D, Vec3(0.01, 0, 0.02));
  EXPECT_EQ(r.omega_dot_DN_D, Vec3::Zero());
}

TEST(ScenarioParse, LawNames) {
  EXPECT_STREQ(toString(LawKind::Ftsmc), "ftsmc");
  EXPECT_STREQ(toString(LawKind::FtsmcUnconstrained), "ftsmc-unconstrained");
}

TEST(ScenarioParse, ThinRodAndFlatPlateInertiaAccepted) {
  const std::string plate = "inertia = [[100, 0, 0], [0, 200, 0], [0, 0, 300]]";
  EXPECT_EQ(loadOk(replaced(kMinimal, "inertia = [[250, 0, 0], [0, 400, 0], [0, 0, 300]]", plate)).inertia_B(2, 2),
            300.0);
}

TEST(ScenarioParse, UnconstrainedLawChecksPsiMaxAgainstPsiX) {
  const Scenario s = loadOk(kExample1);
  const Mat3 R_DB = s.R_ND0.transpose() * s.initial.R_NB;
  const PotentialEval pot = evaluatePotential(R_DB, s.cones.inFrame(s.R_ND0), 20.0, true, false);
  ASSERT_GT(pot.psi, pot.psi_x);
  const std::string between = fmt::format("psi_max = {:.17g}", 0.5 * (pot.psi + pot.psi_x));
  const std::string text = replaced(kExample1, "psi_max = 10.0", between);
  EXPECT_NE(errorOf(text).find("controller.psi_max"), std::string::npos);
  EXPECT_EQ(errorOf(replaced(text, "law = \"ftsmc\"", "law = \"ftsmc-unconstrained\"")), "");
}

// ---- rejections -----------------------------------------------------------------

// The members are read through GetParam() in ScenarioRejects, which cppcheck
// does not follow.
struct BadCase {
  const char* label;
  // cppcheck-suppress unusedStructMember
  std::string text;
  // cppcheck-suppress unusedStructMember
  const char* key;  // must appear in the message
};

std::string withLine(const std::string& from, const std::string& to) { return replaced(kExample1, from, to); }

std::string seventeenCones() {
  std::string t = kExample1;
  for (int i = 0; i < 16; ++i) t += "[[keep_out]]\naxis = [0, 0, 1]\nhalf_angle_deg = 1.0\n";
  return t;
}

// A circular orbit's gravity gradient with one of its three keys left out.
std::string gravityGradientWithout(const std::string& key) {
  std::string t = kExample1 + "\n[disturbance.gravity_gradient]\n";
  for (const char* line : {"mean_motion = 0.0011", "nadir = [0, 0, -1]", "orbit_normal = [0, 1, 0]"})
    if (std::string(line).rfind(key, 0) != 0) t += std::string(line) + "\n";
  return t;
}

const std::string kRotvec = "attitude = { rotvec = [0.0, 0.0, 1.0471975511965976] }";
const std::string kInertia = "inertia = [[250.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]";

std::vector<BadCase> badCases() {
  return {
      {"syntax", withLine("alpha = 20.0", "alpha = "), "line 19"},
      {"unknown_key", withLine("alpha = 20.0", "alpah = 20.0"), "did you mean 'controller.alpha'"},
      {"unknown_table", withLine("[controller]", "[controler]"), "did you mean 'controller'"},
      {"unknown_in_attitude", withLine(kRotvec, "attitude = { rotvecc = [0, 0, 1] }"), "initial.attitude.rotvecc"},
      {"unknown_in_keep_out", withLine("half_angle_deg = 12.0", "half_angle = 12.0"), "keep_out.0.half_angle"},
      {"misplaced_key", withLine("alpha = 20.0", "alpha = 20.0\nduration = 5"), "did you mean 'simulation.duration'"},
      {"string_for_number", withLine("alpha = 20.0", "alpha = \"high\""), "controller.alpha"},
      {"short_array", withLine("boresight = [1.0, 0.0, 0.0]", "boresight = [1.0, 0.0]"), "spacecraft.boresight"},
      {"inertia_2x2", withLine(kInertia, "inertia = [[250, 0], [0, 400]]"), "spacecraft.inertia"},
      {"inertia_asymmetric", withLine(kInertia, "inertia = [[250, 1, 0], [0, 400, 0], [0, 0, 300]]"),
       "spacecraft.inertia"},
      {"inertia_indefinite", withLine(kInertia, "inertia = [[250, 0, 0], [0, -400, 0], [0, 0, 300]]"),
       "spacecraft.inertia"},
      {"inertia_triangle", withLine(kInertia, "inertia = [[100, 0, 0], [0, 100, 0], [0, 0, 300]]"),
       "spacecraft.inertia"},
      {"inertia_missing", withLine(kInertia, ""), "spacecraft.inertia"},
      {"boresight_zero", withLine("boresight = [1.0, 0.0, 0.0]", "boresight = [0, 0, 0]"), "spacecraft.boresight"},
      {"axis_nan", withLine("axis = [0.9276, 0.3736, 0.0]", "axis = [nan, 0, 0]"), "keep_out.0.axis"},
      {"axis_zero", withLine("axis = [0.9276, 0.3736, 0.0]", "axis = [0, 0, 0]"), "keep_out.0.axis"},
      {"half_angle_zero", withLine("half_angle_deg = 12.0", "half_angle_deg = 0"), "keep_out.0.half_angle_deg"},
      {"half_angle_180", withLine("half_angle_deg = 12.0", "half_angle_deg = 180"), "keep_out.0.half_angle_deg"},
      {"too_many_cones", seventeenCones(), "keep_out"},
      {"initial_in_cone", withLine(kRotvec, "attitude = { rotvec = [0, 0, 0.38] }"), "initial.attitude"},
      {"desired_in_cone", withLine("attitude = { rotvec = [0.0, 0.0, 0.0] }", "attitude = { rotvec = [0, 0, 0.38] }"),
       "desired.attitude"},
      {"antipodal", withLine(kRotvec, "attitude = { rotvec = [0, 0, 3.141592653589793] }"), "initial.attitude"},
      {"matrix_not_rotation", withLine(kRotvec, "attitude = { matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1.1]] }"),
       "initial.attitude.matrix"},
      {"matrix_reflection", withLine(kRotvec, "attitude = { matrix = [[1, 0, 0], [0, 1, 0], [0, 0, -1]] }"),
       "initial.attitude.matrix"},
      {"two_attitude_forms", withLine(kRotvec, "attitude = { rotvec = [0, 0, 1], quaternion = [1, 0, 0, 0] }"),
       "initial.attitude"},
      {"no_attitude_form", withLine(kRotvec, "attitude = {}"), "initial.attitude"},
      {"attitude_missing", withLine(kRotvec, ""), "initial.attitude"},
      {"quaternion_zero", withLine(kRotvec, "attitude = { quaternion = [0, 0, 0, 0] }"), "initial.attitude.quaternion"},
      {"p_one", withLine("p = 0.6", "p = 1.0"), "controller.p"},
      {"p_zero", withLine("p = 0.6", "p = 0"), "controller.p"},
      {"p1_high", withLine("p1 = 0.6", "p1 = 1.2"), "controller.p1"},
      {"q_one", withLine("q = 1.4", "q = 1"), "controller.q"},
      {"q1_low", withLine("q1 = 1.4", "q1 = 0.5"), "controller.q1"},
      {"alpha_zero", withLine("alpha = 20.0", "alpha = 0"), "controller.alpha"},
      {"alpha_inf", withLine("alpha = 20.0", "alpha = inf"), "controller.alpha"},
      {"beta1_negative", withLine("beta1 = 0.05", "beta1 = -1"), "controller.beta1"},
      {"beta2_zero", withLine("beta2 = 0.05", "beta2 = 0"), "controller.beta2"},
      {"beta3_zero", withLine("beta3 = 2.0", "beta3 = 0"), "controller.beta3"},
      {"beta4_negative", withLine("beta4 = 2.0", "beta4 = -2"), "controller.beta4"},
      {"epsilon_zero", withLine("epsilon = 0.01", "epsilon = 0"), "controller.epsilon"},
      {"psi_max_zero", withLine("psi_max = 10.0", "psi_max = 0"), "controller.psi_max"},
      {"psi_max_below_start", withLine("psi_max = 10.0", "psi_max = 0.2"), "controller.psi_max"},
      {"lambda_word", withLine("lambda = \"auto\"", "lambda = \"big\""), "controller.lambda"},
      {"lambda_negative", withLine("lambda = \"auto\"", "lambda = -1"), "controller.lambda"},
      {"lambda_zero", withLine("lambda = \"auto\"", "lambda = 0"), "controller.lambda"},
      {"boundary_layer_negative", withLine("boundary_layer = 0.0", "boundary_layer = -0.1"),
       "controller.boundary_layer"},
      {"law_unknown", withLine("law = \"ftsmc\"", "law = \"pid\""), "ftsmc, ftsmc-unconstrained"},
      {"control_period_zero", withLine("control_period = 0.01", "control_period = 0"), "simulation.control_period"},
      {"duration_negative", withLine("duration = 20.0", "duration = -1"), "simulation.duration"},
      {"duration_not_multiple", withLine("duration = 20.0", "duration = 20.005"), "simulation.duration"},
      {"substeps_zero", withLine("substeps = 1", "substeps = 0"), "simulation.substeps"},
      {"substeps_float", withLine("substeps = 1", "substeps = 1.5"), "simulation.substeps"},
      {"substeps_huge", withLine("substeps = 1", "substeps = 3000000000"), "simulation.substeps"},
      {"output_every_zero", withLine("output_every = 1", "output_every = 0"), "simulation.output_every"},
      {"settle_tol_zero", withLine("settle_tol_deg = 0.5", "settle_tol_deg = 0"), "simulation.settle_tol_deg"},
      {"bound_negative", withLine("bound = 0.9", "bound = -0.1"), "disturbance.bound"},
      {"model_unknown", withLine("model = \"paper\"", "model = \"wind\""), "none, paper, constant, sinusoid"},
      {"model_key_unused", withLine("model = \"paper\"", "model = \"paper\"\nvector = [1, 0, 0]"),
       "disturbance.vector"},
      {"constant_without_vector", withLine("model = \"paper\"", "model = \"constant\""), "disturbance.vector"},
      // Their schema default is "computed" from an [orbit]; without one they are required (a fuzzer finding).
      {"gravity_gradient_without_mean_motion", gravityGradientWithout("mean_motion"),
       "disturbance.gravity_gradient.mean_motion"},
      {"gravity_gradient_without_nadir", gravityGradientWithout("nadir"), "disturbance.gravity_gradient.nadir"},
      {"gravity_gradient_without_orbit_normal", gravityGradientWithout("orbit_normal"),
       "disturbance.gravity_gradient.orbit_normal"},
      {"max_torque_zero", withLine("max_torque = [10, 10, 10]", "max_torque = [10, 0, 10]"), "actuator.max_torque"},
      {"name_not_string", withLine("name = \"Paper Example 1: one keep-out cone\"", "name = 5"), "name"},
      {"keep_out_not_tables", "keep_out = 5\n" + kMinimal, "keep_out"},
      {"strict_overlap",
       withLine("strict_assumption3 = false", "strict_assumption3 = true\n[[keep_out]]\naxis = [0.9, 0.43, 0]\n"
                                              "half_angle_deg = 5"),
       "constraints.strict_assumption3"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.label; }

class ScenarioRejects : public testing::TestWithParam<BadCase> {};

TEST_P(ScenarioRejects, OneLineNamingFileAndKey) {
  const std::string msg = errorOf(GetParam().text);
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_EQ(msg.rfind(kFile + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(GetParam().key), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(Scenario, ScenarioRejects, testing::ValuesIn(badCases()),
                         [](const testing::TestParamInfo<BadCase>& i) { return std::string(i.param.label); });

TEST(ScenarioParse, ConesHaveNames) {
  const Scenario s = loadOk(withLine("half_angle_deg = 12.0", "half_angle_deg = 12.0\nname = \"sun\""));
  ASSERT_EQ(s.cone_names.size(), 1u);
  EXPECT_EQ(s.cone_names[0], "sun");
  EXPECT_EQ(loadOk(kExample1).cone_names, std::vector<std::string>{"keep_out_1"}) << "the default name";
  const std::string bad = errorOf(withLine("half_angle_deg = 12.0", "half_angle_deg = 12.0\nname = \"the sun\""));
  EXPECT_EQ(bad, "example1.toml: keep_out.0.name = \"the sun\": must be 1 to 32 letters, digits, '_' or '-' (it "
                 "becomes part of column names)");
}

TEST(ScenarioErrors, AnIntegralFloatForAnIntegerKeySaysItIsAFloat) {
  EXPECT_EQ(errorOf(withLine("substeps = 1", "substeps = 2.0")),
            "example1.toml: simulation.substeps = 2: must be an integer: the file has the float 2.0; write 2");
  EXPECT_EQ(errorOf(withLine("substeps = 1", "substeps = 2.5")), "example1.toml: simulation.substeps = 2.5: must be an integer");
}

TEST(ScenarioErrors, MessageFormat) {
  EXPECT_EQ(errorOf(withLine("p = 0.6", "p = 1.5")), "example1.toml: controller.p = 1.5: must be in (0, 1)");
  EXPECT_EQ(errorOf(withLine("alpha = 20.0", "alpah = 20.0")),
            "example1.toml: unknown key 'controller.alpah'; did you mean 'controller.alpha'?");
  const std::string cone = errorOf(withLine(kRotvec, "attitude = { rotvec = [0, 0, 0.38] }"));
  EXPECT_NE(cone.find("keep_out 1"), std::string::npos) << cone;
  EXPECT_NE(cone.find("deg"), std::string::npos) << cone;
}

TEST(ScenarioErrors, MissingFile) {
  try {
    loadScenario("/nonexistent/dir/none.toml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/dir/none.toml: cannot open file");
  }
}

// ---- overrides ------------------------------------------------------------------

TEST(ScenarioOverride, Parse) {
  const Override o = parseOverride("controller.alpha=5");
  EXPECT_EQ(o.path, "controller.alpha");
  EXPECT_EQ(o.value, "5");
  EXPECT_EQ(parseOverride("name=a=b").value, "a=b");
  EXPECT_THROW(parseOverride("controller.alpha"), ScenarioError);
  EXPECT_THROW(parseOverride("=5"), ScenarioError);
}

TEST(ScenarioOverride, ScalarArrayStringAndIndexed) {
  const Scenario s = loadOk(replaced(kExample1, "lambda = \"auto\"", "lambda = 0.5"),
                            {parseOverride("controller.alpha=5"), parseOverride("initial.omega=[0.1, 0.2, 0.3]"),
                             parseOverride("controller.lambda=auto"),
                             parseOverride("controller.law=ftsmc-unconstrained"),
                             parseOverride("keep_out.0.half_angle_deg=10")});
  EXPECT_EQ(s.controller.ftsmc.alpha, 5.0);
  EXPECT_EQ(s.initial.omega_BN_B, Vec3(0.1, 0.2, 0.3));
  EXPECT_TRUE(s.controller.lambda_auto);
  EXPECT_EQ(s.controller.law, LawKind::FtsmcUnconstrained);
  EXPECT_FALSE(s.controller.ftsmc.constrained);
  EXPECT_DOUBLE_EQ(s.cones[0].half_angle, 10.0 * kDeg);
}

TEST(ScenarioOverride, AddsOmittedKeys) {
  const Scenario s = loadOk(kMinimal, {parseOverride("simulation.substeps=4"),
                                       parseOverride("actuator.max_torque=[1, 2, 3]"),
                                       parseOverride("desired.attitude={quaternion = [1, 0, 0, 0]}")});
  EXPECT_EQ(s.sim.substeps, 4);
  EXPECT_TRUE(s.actuator.enabled);
  EXPECT_EQ(s.actuator.max_torque, Vec3(1, 2, 3));
}

TEST(ScenarioOverride, UnknownKey) {
  EXPECT_EQ(errorOf(kExample1, {parseOverride("controller.alpah=5")}),
            "--set controller.alpah=5: unknown key 'controller.alpah'; did you mean 'controller.alpha'?");
  EXPECT_EQ(errorOf(kExample1, {parseOverride("keep_out.3.axis=[1, 0, 0]")}).rfind("--set keep_out.3.axis", 0), 0u);
  EXPECT_EQ(errorOf(kExample1, {parseOverride("initial.attitude={rotvecc = [0, 0, 1]}")})
                .rfind("--set initial.attitude=", 0),
            0u);
}

TEST(ScenarioOverride, ValuesAreValidatedAndNameTheFile) {
  EXPECT_EQ(errorOf(kExample1, {parseOverride("controller.p=2")}), "example1.toml: controller.p = 2: must be in (0, 1)");
}

// ---- warnings -------------------------------------------------------------------

const std::string kExample2 = R"([spacecraft]
inertia = [[250, 0, 0], [0, 400, 0], [0, 0, 300]]
boresight = [1, 0, 0]
[[keep_out]]
axis = [-0.7576, -0.5527, 0.3473]
half_angle_deg = 20
[[keep_out]]
axis = [-0.4134, -0.5731, 0.7076]
half_angle_deg = 20
[[keep_out]]
axis = [-0.2603, -0.6040, -0.7533]
half_angle_deg = 20
[initial]
attitude = { rotvec = [0, -1.295529, -2.788116] }
[desired]
attitude = { rotvec = [0, -0.20775, -0.4471] }
)";

TEST(ScenarioWarnings, OverlappingCones) {
  const Scenario s = loadOk(kExample2);
  EXPECT_FALSE(s.assumption3_holds);
  EXPECT_TRUE(hasWarning(s, "keep_out 1 and 2 overlap: axes 28.9 deg apart < 20 + 20 = 40 deg")) << s.warnings[0];
  EXPECT_FALSE(hasWarning(s, "keep_out 1 and 3"));
  EXPECT_NE(errorOf(kExample2 + "[constraints]\nstrict_assumption3 = true\n").find("keep_out 1 and 2 overlap"),
            std::string::npos);
}

TEST(ScenarioWarnings, LowDisturbanceBound) {
  const Scenario s = loadOk(replaced(kExample1, "bound = 0.9", "bound = 0.5"));
  ASSERT_TRUE(hasWarning(s, "disturbance.bound = 0.5 N m is below the peak disturbance"));
  EXPECT_TRUE(hasWarning(s, "gamma may not dominate"));
  EXPECT_FALSE(hasWarning(loadOk(kExample1), "below the peak disturbance"));
}

TEST(ScenarioWarnings, NonUnitDirections) {
  const Scenario s = loadOk(replaced(kMinimal, "boresight = [1, 0, 0]", "boresight = [2, 0, 0]"));
  EXPECT_EQ(s.cones.boresight(), Vec3::UnitX());
  EXPECT_TRUE(hasWarning(s, "spacecraft.boresight = [2, 0, 0] has norm 2"));
}

// ---- lambda ---------------------------------------------------------------------

bool startsInsideRho(const Scenario& s) {
  FtsmcController ctrl(s.controller.ftsmc, s.cones);
  const ControlDiagnostics d = ctrl.update(s.initial, s.referenceAt(0.0), 0.0).diag;
  EXPECT_EQ(d.status, DomainStatus::Ok);
  return d.S.norm() <= d.rho;
}

TEST(ScenarioLambda, AutoSatisfiesRhoBarrier) {
  for (const char* omega : {"omega = [0.01, 0.01, 0.01]", "omega = [0.3, -0.2, 0.4]"}) {
    const Scenario s = loadOk(replaced(kExample1, "omega = [0.01, 0.01, 0.01]", omega));
    EXPECT_GE(s.controller.ftsmc.lambda, s.controller.lambda_smallest);
    EXPECT_GT(s.controller.ftsmc.lambda, 0.0);
    EXPECT_TRUE(startsInsideRho(s)) << omega;
  }
}

TEST(ScenarioLambda, NumericBelowSmallestWarns) {
  const std::string fast = replaced(kExample1, "omega = [0.01, 0.01, 0.01]", "omega = [0.3, -0.2, 0.4]");
  const double smallest = loadOk(fast).controller.lambda_smallest;
  ASSERT_GT(smallest, 0.0);
  const Scenario low = loadOk(fast, {parseOverride(fmt::format("controller.lambda={:.17g}", 0.5 * smallest))});
  EXPECT_FALSE(low.controller.lambda_auto);
  EXPECT_EQ(low.controller.ftsmc.lambda, 0.5 * smallest);
  EXPECT_EQ(low.controller.lambda_smallest, smallest);
  EXPECT_TRUE(hasWarning(low, "the rho barrier starts violated"));
  EXPECT_FALSE(startsInsideRho(low));
  const Scenario high = loadOk(fast, {parseOverride(fmt::format("controller.lambda={:.17g}", 2.0 * smallest))});
  EXPECT_FALSE(hasWarning(high, "rho barrier"));
}

}  // namespace
}  // namespace keepout
