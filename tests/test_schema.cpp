// The scenario schema (io/schema.hpp): the docs are generated from it, its
// defaults and choices are the library's, the loader reads every key of it
// through it, and the settings echo holds what the loader read.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "keepout/io/loader.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/schema.hpp"

namespace keepout {
namespace {

const std::string kDoc = std::string(KEEPOUT_SOURCE_DIR) + "/docs/scenario.md";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const SchemaKey& key(std::string_view path) {
  const SchemaKey* k = findSchemaKey(path);
  if (!k) throw std::logic_error(fmt::format("no schema key {}", path));
  return *k;
}

// ---- the docs ----------------------------------------------------------------

/// The text of the region of `table`, "" when the doc has none.
std::string region(const std::string& doc, const std::string& table) {
  const std::string name = table.empty() ? "root" : table;
  const std::string begin = "<!-- schema:begin " + name + " -->\n", end = "<!-- schema:end " + name + " -->";
  const std::size_t b = doc.find(begin), e = doc.find(end);
  return b == std::string::npos || e == std::string::npos ? "" : doc.substr(b + begin.size(), e - b - begin.size());
}

TEST(SchemaDocs, ScenarioMdIsGeneratedFromTheSchema) {
  const std::string doc = readFile(kDoc);
  ASSERT_FALSE(doc.empty()) << kDoc;
  for (const std::string& table : schemaTables()) {
    const std::string text = region(doc, table);
    ASSERT_FALSE(text.empty()) << "docs/scenario.md has no region <!-- schema:begin " << (table.empty() ? "root" : table)
                               << " --> ... <!-- schema:end ... -->";
    EXPECT_EQ(text, schemaMarkdown(table))
        << "docs/scenario.md is stale: run `make docs-schema` (table '" << table << "')";
  }
  EXPECT_TRUE(withSchemaTables(doc) == doc) << "docs/scenario.md is stale: run `make docs-schema`";
}

TEST(SchemaDocs, RegionsAreReplacedAndMarkersChecked) {
  const std::string doc = "intro\n<!-- schema:begin actuator -->\nold table\n<!-- schema:end actuator -->\nafter\n";
  EXPECT_EQ(withSchemaTables(doc), "intro\n<!-- schema:begin actuator -->\n" + schemaMarkdown("actuator") +
                                       "<!-- schema:end actuator -->\nafter\n");
  EXPECT_THROW(withSchemaTables("<!-- schema:begin nosuch -->\n<!-- schema:end nosuch -->\n"), std::invalid_argument);
  EXPECT_THROW(withSchemaTables("<!-- schema:begin actuator -->\n"), std::invalid_argument);
  EXPECT_THROW(withSchemaTables("<!-- schema:end actuator -->\n"), std::invalid_argument);
}

TEST(SchemaDocs, RowCarriesEveryColumn) {
  const std::string md = schemaMarkdown("simulation");
  EXPECT_NE(md.find("| `substeps` | integer | – | 1 | integer in [1, 2147483647] | RK4 steps per control period |"),
            std::string::npos) << md;
  EXPECT_NE(schemaMarkdown("controller").find("\\|e_r\\|^2"), std::string::npos) << "a '|' in a cell is escaped";
}

// ---- the table against the library -------------------------------------------

double def(std::string_view path) { return key(path).def.number; }

TEST(SchemaTable, DefaultsAreTheLibrarysDefaults) {
  const FtsmcConfig f;
  EXPECT_EQ(def("controller.alpha"), f.alpha);
  EXPECT_EQ(def("controller.beta1"), f.sliding.beta1);
  EXPECT_EQ(def("controller.beta2"), f.sliding.beta2);
  EXPECT_EQ(def("controller.beta3"), f.beta3);
  EXPECT_EQ(def("controller.beta4"), f.beta4);
  EXPECT_EQ(def("controller.p"), f.sliding.p);
  EXPECT_EQ(def("controller.q"), f.sliding.q);
  EXPECT_EQ(def("controller.p1"), f.p1);
  EXPECT_EQ(def("controller.q1"), f.q1);
  EXPECT_EQ(def("controller.epsilon"), f.sliding.epsilon);
  EXPECT_EQ(def("controller.tracking_epsilon"), f.tracking_epsilon);
  EXPECT_EQ(def("controller.psi_max"), f.psi_max);
  EXPECT_EQ(def("controller.boundary_layer"), f.boundary_layer);
  const KulumaniLeeConfig kl = defaultKulumaniLeeConfig(Mat3::Identity());
  EXPECT_EQ(def("controller.kulumani-lee.alpha"), kl.alpha);
  EXPECT_EQ(def("controller.kulumani-lee.adaptive") != 0.0, kl.adaptive);
  const SimulationSettings sim;
  EXPECT_EQ(def("simulation.duration"), sim.duration);
  EXPECT_EQ(def("simulation.control_period"), sim.control_period);
  EXPECT_EQ(def("simulation.substeps"), sim.substeps);
  EXPECT_EQ(def("simulation.output_every"), sim.output_every);
  EXPECT_EQ(def("simulation.settle_tol_deg"), sim.settle_tol_deg);
  const DispersionSpec d;
  EXPECT_EQ(key("montecarlo.initial_attitude").def.text, toString(d.initial_attitude));
  EXPECT_EQ(key("montecarlo.desired_attitude").def.text, toString(d.desired_attitude));
  EXPECT_EQ(def("montecarlo.sigma_deg"), d.sigma_deg);
  EXPECT_EQ(def("montecarlo.min_initial_margin_deg"), d.min_initial_margin_deg);
  EXPECT_EQ(def("montecarlo.tr_margin"), d.tr_margin);
  EXPECT_EQ(def("montecarlo.omega_sigma"), d.omega_sigma);
  EXPECT_EQ(def("montecarlo.inertia_percent"), d.inertia_percent);
  EXPECT_EQ(def("montecarlo.inertia_axis_deg"), d.inertia_axis_deg);
  EXPECT_EQ(def("montecarlo.disturbance_scale"), d.disturbance_scale);
  EXPECT_EQ(def("montecarlo.disturbance_phase_deg"), d.disturbance_phase_deg);
  EXPECT_EQ(def("montecarlo.desired_rate_max"), d.desired_rate_max);
  EXPECT_EQ(key("keep_out").range.hi, kMaxCones);
}

TEST(SchemaTable, ChoicesAreTheLibrarysNames) {
  std::string laws;
  for (LawKind k : kAllLaws) {
    if (!laws.empty()) laws += ' ';
    laws += toString(k);
  }
  EXPECT_EQ(key("controller.law").choices, laws);
  EXPECT_EQ(key("montecarlo.initial_attitude").choices,
            fmt::format("{} {} {}", toString(AttitudeDispersion::Nominal), toString(AttitudeDispersion::Uniform),
                        toString(AttitudeDispersion::Gaussian)));
  Disturbance none, paper = Disturbance::paper(), constant = Disturbance::constant(Vec3::Zero()),
                    sinusoid = Disturbance::sinusoid(Vec3::Zero(), Vec3::Zero(), Vec3::Zero()), gg;
  gg.gravity_gradient = GravityGradient{};
  EXPECT_EQ(key("desired.model").choices,
            fmt::format("{} {} {} {} {}", toString(ReferenceModel::Constant), toString(ReferenceModel::Spin),
                        toString(ReferenceModel::Slew), toString(ReferenceModel::Sequence),
                        toString(ReferenceModel::Table)));
  EXPECT_EQ(key("disturbance.model").choices,
            fmt::format("{} {} {} {} {}", none.name(), paper.name(), constant.name(), sinusoid.name(), gg.name()));
}

// ---- the loader reads every key through the table ------------------------------

const std::string kFull = R"(name = "full"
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
model = "constant"
attitude = { quaternion = [1, 0, 0, 0] }
omega = [0.0, 0.0, 0.0]
[disturbance]
model = "sinusoid"
amplitude = [0.1, 0.1, 0.1]
frequency = [0.1, 0.2, 0.3]
phase = [0, 0, 0]
bound = 0.5
[controller]
law = "ftsmc"
alpha = 20.0
lambda = 0.3
[controller.kulumani-lee]
kp = 2
[controller.geometric-pd]
kW = 50
[simulation]
duration = 20.0
substeps = 2
[actuator]
max_torque = [10, 10, 10]
[constraints]
strict_assumption3 = false
[montecarlo]
sigma_deg = 3
desired_rate_max = 0.001
)";

// kFull with two [[sensor]] tables and a [[keep_in]] zone in place of
// spacecraft.boresight, every key of the three tables given.
std::string fullWithSensors() {
  std::string t = kFull;
  const std::string bore = "boresight = [1.0, 0.0, 0.0]\n";
  t.replace(t.find(bore), bore.size(), "");
  const std::string cone = "[[keep_out]]\n";
  t.replace(t.find(cone), cone.size(),
            "[[sensor]]\nname = \"tracker\"\nboresight = [1, 0, 0]\n[[sensor]]\nname = \"antenna\"\n"
            "boresight = [0, 0, 1]\n[[keep_in]]\nname = \"earth\"\nsensor = \"antenna\"\naxis = [0, 0, 1]\n"
            "half_angle_deg = 30\n[[keep_out]]\nname = \"sun\"\nsensor = \"tracker\"\n");
  return t;
}
const std::string kFullSensors = fullWithSensors();

// Wheel and gravity-gradient tables that give every one of their keys.
const std::string kWheelKeys =
    "spin_inertia = 0.08, max_torque = 0.2, max_speed_rpm = 6000, initial_speed_rpm = 100, viscous = 1e-6, "
    "coulomb = 1e-4, stribeck = 1e-4, stribeck_speed_rpm = 5, min_torque = 1e-4, max_power = 100";
Override pyramidWheels() {
  return parseOverride("actuator={type = \"wheels\", wheels = {layout = \"pyramid4\", cant_deg = 50, failed = [2], " +
                       kWheelKeys + "}}");
}
Override customWheels() {
  return parseOverride("actuator={type = \"wheels\", wheels = {layout = \"custom\", " + kWheelKeys +
                       ", wheel = [{axis = [1, 0, 0], " + kWheelKeys + "}, {axis = [0, 1, 0]}, {axis = [0, 0, 1]}]}}");
}
Override gravityGradient() {
  return parseOverride("disturbance.gravity_gradient={mean_motion = 0.0011, nadir = [0, 0, -1], orbit_normal = [0, 1, 0]}");
}

const std::string kSchemaMinimal = R"([spacecraft]
inertia = [[250, 0, 0], [0, 400, 0], [0, 0, 300]]
boresight = [1, 0, 0]
[initial]
attitude = { rotvec = [0, 0, 1] }
[simulation]
duration = 10
)";

/// The schema patterns of every value recorded in settings (indices as '#').
void collectPatterns(const nlohmann::ordered_json& j, const std::string& pattern, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) collectPatterns(v, pattern.empty() ? k : pattern + "." + k, out);
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (const auto& v : j) collectPatterns(v, pattern + ".#", out);
  } else {
    out.insert(pattern);
  }
}

TEST(SchemaLoader, EveryKeyIsReadThroughTheSchema) {
  std::set<std::string> read;
  const std::vector<Override> slew = {
      parseOverride("desired={model = \"slew\", start_s = 1, duration_s = 5, "
                    "final_attitude = {matrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}"),
      parseOverride("disturbance={model = \"constant\", vector = [0, 0, 0.1]}")};
  const std::vector<Override> sequence = {
      parseOverride("desired={model = \"sequence\", segment = [{model = \"spin\", omega = [0, 0, 0.001], "
                    "duration_s = 2}]}")};
  const std::vector<Override> wheels = {pyramidWheels(), gravityGradient()}, custom = {customWheels()};
  for (const auto& overrides : {std::vector<Override>{}, slew, sequence, wheels, custom}) {
    const Scenario s = parseScenario(kFull, "full.toml", overrides);
    collectPatterns(s.settings, "", read);
  }
  // A slew segment after a hold: the rate is continuous (zero).
  const Scenario seg = parseScenario(
      kFull, "full.toml",
      {parseOverride("desired={model = \"sequence\", segment = [{model = \"hold\", duration_s = 1}, {model = \"slew\", "
                     "final_attitude = {rotvec = [0, 0, 0.1]}, duration_s = 2}]}")});
  collectPatterns(seg.settings, "", read);
  collectPatterns(parseScenario(kFullSensors, "full.toml").settings, "", read);
  // The sensing tables are read with the estimator (docs/sensing.md).
  collectPatterns(parseScenario(kFull, "full.toml",
                                {parseOverride("estimator.type=mekf"),
                                 parseOverride("sensors.star_tracker.sun_exclusion_deg=30"),
                                 parseOverride("sensors.star_tracker.sun_direction=[0, 0, 1]")})
                      .settings,
                  "", read);
  const std::string profile = std::string(KEEPOUT_SOURCE_DIR) + "/scenarios/profiles/scan.csv";
  collectPatterns(
      parseScenario(kFull, "full.toml", {parseOverride("desired={model = \"table\", file = \"" + profile + "\"}")})
          .settings,
      "", read);
  // The sky (docs/sky.md): an epoch, the three forms of [orbit], body constraints.
  std::string sky = kFull;
  const std::string cone = "[[keep_out]]\naxis = [0.9276, 0.3736, 0.0]\n";
  sky.replace(sky.find(cone), cone.size(),
              "[epoch]\nutc = \"2027-04-10T09:00:00Z\"\n[[keep_in]]\nbody = \"earth\"\nhalf_angle_deg = 100.0\n"
              "[[keep_out]]\nbody = \"sun\"\n");
  for (const char* orbit : {"orbit={model = \"j2\", a_km = 6878, e = 0.001, i_deg = 90, raan_deg = 90, argp_deg = 0, "
                            "nu_deg = 0}",
                            "orbit={altitude_km = 500, i_deg = 90, raan_deg = 90}",
                            "orbit={r_km = [0, 6878, 0], v_km_s = [0, 0, 7.61]}"})
    collectPatterns(parseScenario(sky, "full.toml", {parseOverride(orbit)}).settings, "", read);
  // The backup filter on moving cones (docs/safety.md, S10): a turning axis,
  // the filter, a given harbour; the other keys' defaults are read with it.
  // (Against this problem's disturbance bound, 0.5 N m of a 10 N m box, no
  // terminal set of the default gains is both invariant and unsaturated: the
  // loader says so. A tenth of it is fine.)
  collectPatterns(parseScenario(kFull, "full.toml",
                                {parseOverride("keep_out.0.axis_rate=[0, 0, 0.001]"),
                                 parseOverride("disturbance.bound=0.05"),
                                 parseOverride("safety={filter = \"cbf\", harbour = [{direction = [0, 0, 1]}]}")})
                      .settings,
                  "", read);
  for (const std::string& leaf : schemaLeaves()) {
    // An attitude table is read when any one of its forms is.
    const std::string table = leaf.substr(0, leaf.rfind('.'));
    const SchemaKey* parent = findSchemaKey(table);
    if (parent && parent->type == ValueType::Attitude) {
      EXPECT_TRUE(std::any_of(read.begin(), read.end(), [&](const std::string& r) { return r.starts_with(table + "."); }))
          << table << " is never read";
      continue;
    }
    EXPECT_TRUE(read.count(leaf)) << leaf << " is in the schema but the loader never reads it";
  }
  for (const std::string& r : read) EXPECT_TRUE(findSchemaKey(r)) << r << " is read but not in the schema";
}

// ---- the settings echo -----------------------------------------------------------

TEST(SchemaSettings, EchoesFileValuesAndDefaultsInSchemaOrder) {
  const Scenario s = parseScenario(kSchemaMinimal, "min.toml", {parseOverride("montecarlo.sigma_deg=3")});
  const nlohmann::ordered_json mc = settingsJson(s, "montecarlo");
  std::vector<std::string> keys, expected;
  for (const auto& [k, v] : mc.items()) keys.push_back(k);
  for (const SchemaKey& k : schemaKeys())
    if (schemaTableOf(k) == "montecarlo") expected.emplace_back(k.path.substr(k.path.rfind('.') + 1));
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(mc["sigma_deg"], 3.0);
  EXPECT_EQ(mc["initial_attitude"], "uniform");
  EXPECT_EQ(mc["desired_rate_max"], 0.0);
  const nlohmann::ordered_json c = settingsJson(s, "controller");
  EXPECT_EQ(c["law"], "ftsmc");
  EXPECT_EQ(c["alpha"], 20.0);
  EXPECT_EQ(c["lambda"], "auto");
  EXPECT_EQ(c["kulumani-lee"]["kp"], s.controller.kulumani_lee.kp) << "a computed default is echoed as resolved";
  EXPECT_EQ(settingsJson(s, "controller.geometric-pd")["kW"], s.controller.geometric_pd.kW);
  EXPECT_EQ(settingsJson(s, "simulation")["duration"], 10.0);
  EXPECT_EQ(settingsJson(s, "simulation")["substeps"], 1);
  EXPECT_EQ(settingsJson(s, "disturbance"), nlohmann::ordered_json({{"model", "none"}, {"bound", 0.0}}));
  EXPECT_EQ(settingsJson(s, "desired")["attitude"], nlohmann::ordered_json({{"rotvec", {0.0, 0.0, 0.0}}}));
  EXPECT_EQ(settingsJson(s, "actuator"), nlohmann::ordered_json({{"type", "ideal"}})) << "an absent table";
  EXPECT_EQ(settingsJson(s, "keep_out"), nlohmann::ordered_json::array());
  EXPECT_EQ(settingsJson(s, "")["name"], "min");
  const Scenario full = parseScenario(kFull, "full.toml");
  EXPECT_EQ(settingsJson(full, "keep_out")[0]["half_angle_deg"], 12.0);
  EXPECT_EQ(settingsJson(full, "controller")["lambda"], 0.3);
  EXPECT_TRUE(settingsJson(Scenario{}, "montecarlo").empty()) << "a Scenario built in code has no settings";
}

TEST(SchemaSettings, MonteCarloSummaryEchoesEveryDispersionKey) {
  const Scenario s = parseScenario(kFull, "full.toml");
  const nlohmann::ordered_json d = monteCarloSummaryJson(s, 1, {})["dispersion"];
  EXPECT_EQ(d, settingsJson(s, "montecarlo"));
  EXPECT_EQ(d["desired_rate_max"], s.montecarlo.desired_rate_max);
  EXPECT_EQ(d["sigma_deg"], s.montecarlo.sigma_deg);
  EXPECT_EQ(d["omega_sigma"], s.montecarlo.omega_sigma);
  EXPECT_EQ(d["epoch_spread_s"], s.montecarlo.epoch_spread_s);
  EXPECT_EQ(d.size(), 12u);  // every key of [montecarlo] (docs/montecarlo.md's table), epoch_spread_s included
}

// ---- one range check, its message generated from the entry -----------------------

std::string errorOf(const std::vector<Override>& overrides, const std::string& text = kFull) {
  try {
    parseScenario(text, "full.toml", overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(SchemaLoader, EveryRangeIsCheckedWithItsGeneratedMessage) {
  int checked = 0;
  for (const SchemaKey& k : schemaKeys()) {
    if (k.range.any() || !k.used_with.empty() || (k.type != ValueType::Number && k.type != ValueType::Integer &&
                                                  k.type != ValueType::NumberOrAuto))
      continue;
    std::string path(k.path);
    if (path.starts_with("desired.segment")) continue;
    // The tables that are not in kFull come first, with every key given.
    std::vector<Override> base;
    // keep_in.# is only in the variant with sensors.
    const std::string& text = path.starts_with("keep_in.") ? kFullSensors : kFull;
    if (path.starts_with("actuator.wheels.wheel.")) base = {customWheels()};
    else if (path.starts_with("actuator.wheels.")) base = {pyramidWheels()};
    else if (path.starts_with("disturbance.gravity_gradient.")) base = {gravityGradient()};
    else if (path.starts_with("sensors.") || path.starts_with("estimator.")) base = {parseOverride("estimator.type=mekf")};
    else if (path.starts_with("safety.backup_"))  // the backup filter's: a moving cone and the filter
      base = {parseOverride("keep_out.0.axis_rate=[0, 0, 0.001]"), parseOverride("safety.filter=\"cbf\"")};
    else if (path.starts_with("orbit.")) {
      base = {parseOverride("epoch={utc = \"2027-06-01T00:00:00Z\"}")};
      if (path != "orbit.a_km" && path != "orbit.altitude_km") base.push_back(parseOverride("orbit={a_km = 7000.0}"));
    }
    std::replace(path.begin(), path.end(), '#', '0');
    for (const double bad : {k.range.lo_closed ? k.range.lo - 1 : k.range.lo, k.range.hi_closed ? k.range.hi + 1 : k.range.hi}) {
      if (!std::isfinite(bad)) continue;
      const std::string v = fmt::format("{}", bad);
      std::vector<Override> with = base;
      with.push_back(parseOverride(path + "=" + v));
      EXPECT_EQ(errorOf(with, text), fmt::format("full.toml: {} = {}: {}", path, v, mustText(k)));
      ++checked;
    }
  }
  EXPECT_GE(checked, 40);
}

TEST(SchemaLoader, GeneratedTexts) {
  EXPECT_EQ(mustText(key("controller.p")), "must be in (0, 1)");
  EXPECT_EQ(mustText(key("controller.beta1")), "must be > 0 [rad/s]");
  EXPECT_EQ(mustText(key("simulation.substeps")), "must be an integer in [1, 2147483647]");
  EXPECT_EQ(mustText(key("montecarlo.disturbance_scale")), "must be in [0, 1]");
  EXPECT_EQ(mustText(key("controller.lambda")), "must be \"auto\" or a number > 0 [1/s]");
  EXPECT_EQ(mustText(key("actuator.max_torque")), "each component must be > 0 [N m]");
  EXPECT_EQ(mustText(key("controller.law")),
            "must be one of: ftsmc, ftsmc-unconstrained, ftsmc-tracking, kulumani-lee, geometric-pd");
  EXPECT_EQ(mustText(key("keep_out")), "must be at most 16 [[keep_out]] tables");
  EXPECT_EQ(requiredText(key("desired.duration_s")), "required for model = \"slew\": must be > 0 [s]");
  EXPECT_EQ(requiredText(key("spacecraft.inertia")), "required [kg m^2]");
  EXPECT_EQ(errorOf({parseOverride("desired.model=slew"), parseOverride("desired.omega=[]")}),
            "full.toml: desired.omega = []: not used with model = \"slew\" (only with model = \"constant\" or \"spin\")");
  EXPECT_EQ(errorOf({parseOverride("montecarlo.initial_attitude=sobol")}),
            "full.toml: montecarlo.initial_attitude = \"sobol\": must be one of: nominal, uniform, gaussian");
  EXPECT_EQ(errorOf({parseOverride("controller.kulumani-lee.G=[1, 0, 1]")}),
            "full.toml: controller.kulumani-lee.G = [1, 0, 1]: each component must be > 0");
}

}  // namespace
}  // namespace keepout
