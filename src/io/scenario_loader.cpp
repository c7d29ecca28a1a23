// Scenario files: TOML parsing, `--set` overrides, validation (docs/scenario.md).
//
// Flow: parse the text -> reject unknown keys -> apply overrides to the
// parsed table -> read and validate every section -> cross-checks that need
// several sections (start attitude vs cones and Psi_max, lambda, bound).
// Every rejection is one ScenarioError line "<file>: <key> = <value>: <fix>".

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>
#include <toml++/toml.h>

#include "keepout/control/law.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

// sampledBound() step: this many samples per integrator substep, so that the
// "true" peak is resolved more finely than the simulation itself samples tau_d.
constexpr double kBoundSamplesPerSubstep = 10.0;

// ---- the schema ------------------------------------------------------------
// Every key the loader reads, as a dotted path; '#' stands for the 0-based
// index of a [[keep_out]] table. A path that is a proper prefix of a leaf is
// a table.
constexpr auto kSchema = std::to_array<std::string_view>({
    "name",
    "spacecraft.inertia", "spacecraft.boresight",
    "keep_out.#.axis", "keep_out.#.half_angle_deg",
    "initial.attitude.rotvec", "initial.attitude.quaternion", "initial.attitude.matrix", "initial.omega",
    "desired.attitude.rotvec", "desired.attitude.quaternion", "desired.attitude.matrix", "desired.omega",
    "desired.model", "desired.final_attitude.rotvec", "desired.final_attitude.quaternion",
    "desired.final_attitude.matrix", "desired.start_s", "desired.duration_s",
    "desired.segment.#.model", "desired.segment.#.omega", "desired.segment.#.duration_s",
    "desired.segment.#.final_attitude.rotvec", "desired.segment.#.final_attitude.quaternion",
    "desired.segment.#.final_attitude.matrix",
    "disturbance.model", "disturbance.bound", "disturbance.vector", "disturbance.amplitude",
    "disturbance.frequency", "disturbance.phase",
    "controller.law", "controller.alpha", "controller.beta1", "controller.beta2", "controller.beta3",
    "controller.beta4", "controller.p", "controller.q", "controller.p1", "controller.q1",
    "controller.epsilon", "controller.tracking_epsilon", "controller.lambda", "controller.psi_max", "controller.boundary_layer",
    "controller.kulumani-lee.G", "controller.kulumani-lee.kp", "controller.kulumani-lee.kv",
    "controller.kulumani-lee.alpha", "controller.kulumani-lee.kd", "controller.kulumani-lee.c",
    "controller.kulumani-lee.adaptive", "controller.geometric-pd.kR", "controller.geometric-pd.kW",
    "simulation.duration", "simulation.control_period", "simulation.substeps",
    "simulation.output_every", "simulation.settle_tol_deg",
    "actuator.max_torque",
    "constraints.strict_assumption3",
    "montecarlo.initial_attitude", "montecarlo.sigma_deg", "montecarlo.min_initial_margin_deg",
    "montecarlo.tr_margin", "montecarlo.desired_attitude", "montecarlo.omega_sigma",
    "montecarlo.inertia_percent", "montecarlo.inertia_axis_deg", "montecarlo.disturbance_scale",
    "montecarlo.disturbance_phase_deg", "montecarlo.desired_rate_max",
});

std::string join(std::string_view prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
}

bool isLeaf(std::string_view pattern) { return std::find(kSchema.begin(), kSchema.end(), pattern) != kSchema.end(); }

/// The distinct next segments of the leaves below prefix ("" = the root).
std::vector<std::string> childrenOf(std::string_view prefix) {
  std::vector<std::string> out;
  for (std::string_view leaf : kSchema) {
    if (!prefix.empty() && !(leaf.size() > prefix.size() && leaf.starts_with(prefix) && leaf[prefix.size()] == '.'))
      continue;
    const std::string_view rest = prefix.empty() ? leaf : leaf.substr(prefix.size() + 1);
    if (!prefix.empty() && rest.empty()) continue;
    std::string child(rest.substr(0, rest.find('.')));
    if (std::find(out.begin(), out.end(), child) == out.end()) out.push_back(std::move(child));
  }
  return out;
}

bool isKnown(std::string_view pattern) { return isLeaf(pattern) || !childrenOf(pattern).empty(); }

bool isArrayOfTables(std::string_view pattern) {
  const auto c = childrenOf(pattern);
  return c.size() == 1 && c[0] == "#";
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// A schema pattern shown to the user: '#' becomes the first index, 0.
std::string shownPattern(std::string_view pattern) {
  std::string s(pattern);
  for (std::size_t at = s.find('#'); at != std::string::npos; at = s.find('#')) s[at] = '0';
  return s;
}

std::size_t commonPrefix(std::string_view a, std::string_view b) {
  return static_cast<std::size_t>(std::mismatch(a.begin(), a.begin() + static_cast<long>(std::min(a.size(), b.size())),
                                                b.begin()).first - a.begin());
}

/// The leaf named `key` in another section (e.g. `duration` misplaced under
/// [controller]), the one closest to where it was found; "" if none.
std::string_view misplacedLeaf(std::string_view pattern_prefix, std::string_view key) {
  std::string_view best;
  for (std::string_view leaf : kSchema) {
    const std::size_t dot = leaf.rfind('.');
    const std::string_view last = dot == std::string_view::npos ? leaf : leaf.substr(dot + 1);
    if (last == key && (best.empty() || commonPrefix(leaf, pattern_prefix) > commonPrefix(best, pattern_prefix)))
      best = leaf;
  }
  return best;
}

/// "unknown key 'a.b'; did you mean 'a.c'?": a key that exists in another
/// section is pointed there, otherwise the nearest sibling by edit distance
/// is suggested.
std::string unknownKeyText(std::string_view pattern_prefix, std::string_view display_prefix, std::string_view key) {
  const std::string shown = join(display_prefix, key);
  if (const std::string_view leaf = misplacedLeaf(pattern_prefix, key); !leaf.empty())
    return fmt::format("unknown key '{}'; did you mean '{}'?", shown, shownPattern(leaf));
  const std::vector<std::string> siblings = childrenOf(pattern_prefix);
  if (siblings.empty()) return fmt::format("unknown key '{}': '{}' takes no sub-keys", shown, display_prefix);
  const auto nearest = std::min_element(siblings.begin(), siblings.end(), [&](const auto& x, const auto& y) {
    return editDistance(key, x) < editDistance(key, y);
  });
  return fmt::format("unknown key '{}'; did you mean '{}'?", shown,
                     join(display_prefix, *nearest == "#" ? "0" : *nearest));
}

// ---- messages --------------------------------------------------------------

/// A value as it appears in messages: numbers to 6 significant digits,
/// arrays [a, b], tables {k = v}.
std::string render(const toml::node& n) {
  if (const auto* v = n.as_integer()) return fmt::format("{}", v->get());
  if (const auto* v = n.as_floating_point()) return fmt::format("{:.6g}", v->get());
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = n.as_string()) return fmt::format("\"{}\"", v->get());
  if (const auto* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + render(*a->get(i));
    return s + "]";
  }
  if (const auto* t = n.as_table()) {
    std::string s = "{";
    for (auto&& [k, v] : *t) s += fmt::format("{}{} = {}", s.size() > 1 ? ", " : "", k.str(), render(v));
    return s + "}";
  }
  std::ostringstream os;  // dates and times: TOML's own spelling
  n.visit([&os](const auto& x) { os << x; });
  return os.str();
}

/// Where messages come from: the file path as given, or "--set key=value".
struct Source {
  std::string label;

  [[noreturn]] void fail(std::string_view key, std::string_view value, std::string_view what) const {
    throw ScenarioError(fmt::format("{}: {} = {}: {}", label, key, value, what));
  }
  [[noreturn]] void failLine(std::string_view what) const {
    throw ScenarioError(fmt::format("{}: {}", label, what));
  }
};

// ---- typed reading ---------------------------------------------------------

std::optional<double> asDouble(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

/// n finite numbers from a TOML array of length n; nullopt on any mismatch.
template <int N>
std::optional<Eigen::Matrix<double, N, 1>> asVector(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != static_cast<std::size_t>(N)) return std::nullopt;
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    const auto x = asDouble(*a->get(static_cast<std::size_t>(i)));
    if (!x || !std::isfinite(*x)) return std::nullopt;
    v[i] = *x;
  }
  return v;
}

/// One TOML table of the scenario (possibly absent) and its dotted path.
class Section {
 public:
  Section(const Source& src, const toml::table* t, std::string path)
      : src_(src), t_(t), path_(std::move(path)) {}

  bool present() const { return t_ != nullptr; }
  const toml::node* get(std::string_view k) const { return t_ ? t_->get(k) : nullptr; }
  bool has(std::string_view k) const { return get(k) != nullptr; }
  std::string key(std::string_view k) const { return join(path_, k); }
  std::string shown(std::string_view k) const { return has(k) ? render(*get(k)) : "<missing>"; }

  [[noreturn]] void fail(std::string_view k, std::string_view what) const { src_.fail(key(k), shown(k), what); }
  /// For a check on a value that may have come from a default: shows
  /// default_text when the key is absent.
  [[noreturn]] void failAs(std::string_view k, std::string_view default_text, std::string_view what) const {
    src_.fail(key(k), has(k) ? shown(k) : fmt::format("{} (default)", default_text), what);
  }

  /// The i-th table of the array of tables at key k.
  Section subAt(std::string_view k, std::size_t i) const {
    return Section(src_, get(k)->as_array()->get(i)->as_table(), fmt::format("{}.{}", key(k), i));
  }

  Section sub(std::string_view k) const {
    const toml::node* n = get(k);
    if (n && !n->is_table()) fail(k, "must be a table");
    return Section(src_, n ? n->as_table() : nullptr, key(k));
  }

  std::optional<double> numberIf(std::string_view k) const {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    const auto x = asDouble(*n);
    if (!x) fail(k, "must be a number");
    if (!std::isfinite(*x)) fail(k, "must be finite");
    return x;
  }
  double number(std::string_view k) const { return require(k, numberIf(k)); }
  double number(std::string_view k, double fallback) const { return numberIf(k).value_or(fallback); }

  template <int N>
  std::optional<Eigen::Matrix<double, N, 1>> vectorIf(std::string_view k) const {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    const auto v = asVector<N>(*n);
    if (!v) fail(k, fmt::format("must be an array of {} finite numbers", N));
    return v;
  }
  Vec3 vec3(std::string_view k) const { return require(k, vectorIf<3>(k)); }
  Vec3 vec3(std::string_view k, const Vec3& fallback) const { return vectorIf<3>(k).value_or(fallback); }

  Mat3 mat3(std::string_view k) const {
    const toml::node* n = get(k);
    if (!n) fail(k, "required");
    const toml::array* rows = n->as_array();
    Mat3 m;
    if (!rows || rows->size() != 3) fail(k, "must be a 3x3 array of finite numbers (3 rows of 3)");
    for (int i = 0; i < 3; ++i) {
      const auto row = asVector<3>(*rows->get(static_cast<std::size_t>(i)));
      if (!row) fail(k, "must be a 3x3 array of finite numbers (3 rows of 3)");
      m.row(i) = row->transpose();
    }
    return m;
  }

  long long integer(std::string_view k, long long fallback) const {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (!n->is_integer()) fail(k, "must be an integer");
    return n->as_integer()->get();
  }
  std::string string(std::string_view k, std::string fallback) const {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (!n->is_string()) fail(k, "must be a string");
    return n->as_string()->get();
  }
  bool boolean(std::string_view k, bool fallback) const {
    const toml::node* n = get(k);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(k, "must be true or false");
    return n->as_boolean()->get();
  }

 private:
  template <typename T>
  T require(std::string_view k, std::optional<T> v) const {
    if (!v) fail(k, "required");
    return *v;
  }

  const Source& src_;
  const toml::table* t_;
  std::string path_;
};

// ---- range checks ----------------------------------------------------------

double positive(const Section& s, std::string_view k, double fallback) {
  const double x = s.number(k, fallback);
  if (!(x > 0.0)) s.fail(k, "must be > 0");
  return x;
}

double inOpenUnit(const Section& s, std::string_view k, double fallback) {
  const double x = s.number(k, fallback);
  if (!(x > 0.0 && x < 1.0)) s.fail(k, "must be in (0, 1)");
  return x;
}

double aboveOne(const Section& s, std::string_view k, double fallback) {
  const double x = s.number(k, fallback);
  if (!(x > 1.0)) s.fail(k, "must be > 1");
  return x;
}

int countAtLeastOne(const Section& s, std::string_view k, int fallback) {
  const long long n = s.integer(k, fallback);
  if (n < 1 || n > INT_MAX) s.fail(k, fmt::format("must be an integer in [1, {}]", INT_MAX));
  return static_cast<int>(n);
}

/// A required direction: finite, non-zero; normalised, with a warning when
/// it was not unit.
Vec3 readDirection(const Section& s, std::string_view k, std::vector<std::string>& warnings) {
  const Vec3 v = s.vec3(k);
  const double n = v.norm();
  if (!(n > 0.0) || !std::isfinite(n)) s.fail(k, "must be a non-zero direction");
  if (std::abs(n - 1.0) > tol::kUnitNorm)
    warnings.push_back(fmt::format("{} = {} has norm {:.10g}, not 1: normalised", s.key(k), s.shown(k), n));
  return v / n;
}

// ---- sections --------------------------------------------------------------

Mat3 readInertia(const Section& sc) {
  const Mat3 I = sc.mat3("inertia");
  const double asym = (I - I.transpose()).cwiseAbs().maxCoeff();
  const double scale = I.cwiseAbs().maxCoeff();
  if (asym > tol::kInertiaSymmetry * scale)
    sc.fail("inertia", fmt::format("must be symmetric (max |I - I^T| = {:.3g} > {:.0e} max |I|)", asym,
                                   tol::kInertiaSymmetry));
  const Mat3 sym = 0.5 * (I + I.transpose());
  const Vec3 moments = Eigen::SelfAdjointEigenSolver<Mat3>(sym, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(moments.minCoeff() > 0.0))
    sc.fail("inertia", fmt::format("must be positive-definite (eigenvalues {:.6g}, {:.6g}, {:.6g})", moments[0],
                                   moments[1], moments[2]));
  // Only the largest moment can break the triangle inequality. The slack is
  // the symmetry tolerance: the eigenvalues of an input symmetric to that
  // relative precision are only known to it, so a thin rod or flat plate
  // (equality) is accepted.
  if (moments[2] > (moments[0] + moments[1]) + tol::kInertiaSymmetry * moments[2])
    sc.fail("inertia", fmt::format("principal moments {:.6g}, {:.6g}, {:.6g} break the triangle inequality "
                                   "(each must be <= the sum of the other two): not a rigid body",
                                   moments[0], moments[1], moments[2]));
  return sym;
}

ConeSet readCones(const Source& src, const toml::table& root, const Vec3& boresight_B,
                  std::vector<std::string>& warnings) {
  ConeSet cones(boresight_B);
  const toml::node* n = root.get("keep_out");
  if (!n) return cones;
  const toml::array* arr = n->as_array();
  if (!arr || !std::all_of(arr->begin(), arr->end(), [](const toml::node& e) { return e.is_table(); }))
    src.fail("keep_out", render(*n), "must be an array of tables ([[keep_out]] sections)");
  if (arr->size() > static_cast<std::size_t>(kMaxCones))
    src.fail("keep_out", fmt::format("<{} tables>", arr->size()),
             fmt::format("at most {} keep-out cones are supported", kMaxCones));
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const Section c(src, arr->get(i)->as_table(), fmt::format("keep_out.{}", i));
    const Vec3 axis_N = readDirection(c, "axis", warnings);
    const double half_deg = c.number("half_angle_deg");
    if (!(half_deg > 0.0 && half_deg < 180.0)) c.fail("half_angle_deg", "must be in (0, 180) deg");
    cones.add(Cone::fromAxisAngle(axis_N, half_deg * kRadPerDeg));
  }
  return cones;
}

/// Overlapping cones break Assumption 3 (ERRATA E9): a warning, or an error
/// in strict mode.
void checkOverlaps(const Section& constraints, Scenario& s) {
  std::array<ConeOverlap, kMaxCones * (kMaxCones - 1) / 2> pairs;
  const int n = s.cones.overlaps(pairs);
  for (int k = 0; k < n; ++k) {
    const ConeOverlap& o = pairs[static_cast<std::size_t>(k)];
    const std::string text = fmt::format(
        "keep_out {} and {} overlap: axes {:.3g} deg apart {} {:.3g} + {:.3g} = {:.3g} deg (Assumption 3 fails, "
        "ERRATA E9)",
        o.i + 1, o.j + 1, o.separation / kRadPerDeg, o.separation < o.half_angle_sum ? "<" : "<=",
        s.cones[o.i].half_angle / kRadPerDeg, s.cones[o.j].half_angle / kRadPerDeg, o.half_angle_sum / kRadPerDeg);
    if (s.strict_assumption3)
      constraints.fail("strict_assumption3", text + "; set it to false to run with overlapping cones");
    s.warnings.push_back(text);
  }
  s.assumption3_holds = n == 0;
}

Mat3 readRotationMatrix(const Section& att) {
  const Mat3 M = att.mat3("matrix");
  const double orth = so3::orthogonalityError(M);
  const double det = M.determinant();
  if (!(orth <= tol::kRotationInput && std::abs(det - 1.0) <= tol::kRotationInput))
    att.fail("matrix", fmt::format("not a rotation (||R^T R - I||_F = {:.3g}, det = {:.6g}; both must be within "
                                   "{:.0e} of a rotation)",
                                   orth, det, tol::kRotationInput));
  return so3::project(M);
}

Mat3 readQuaternion(const Section& att, std::vector<std::string>& warnings) {
  const Eigen::Vector4d q = *att.vectorIf<4>("quaternion");
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) att.fail("quaternion", "must be a non-zero [w, x, y, z]");
  if (std::abs(n - 1.0) > tol::kUnitNorm)
    warnings.push_back(
        fmt::format("{} = {} has norm {:.10g}, not 1: normalised", att.key("quaternion"), att.shown("quaternion"), n));
  return so3::fromQuaternion(Quat(q[0], q[1], q[2], q[3]));
}

/// parent.<key> (default "attitude"): a table with exactly one of rotvec,
/// quaternion, matrix.
Mat3 readAttitude(const Section& parent, std::vector<std::string>& warnings, std::string_view key = "attitude") {
  const Section att = parent.sub(key);
  const int forms = att.has("rotvec") + att.has("quaternion") + att.has("matrix");
  if (forms != 1)
    parent.fail(key, "give exactly one of rotvec = [..] (rad), quaternion = [w, x, y, z], matrix = [[..], "
                     "[..], [..]] (rows)");
  if (att.has("rotvec")) return so3::exp(att.vec3("rotvec"));
  if (att.has("quaternion")) return readQuaternion(att, warnings);
  return readRotationMatrix(att);
}

/// Keys of [desired] (or of one [[desired.segment]]) that a model uses.
void rejectKeysOfOtherModels(const Section& d, const std::string& model, bool in_segment) {
  const auto only = [&](std::string_view k, std::initializer_list<std::string_view> models) {
    if (d.has(k) && std::find(models.begin(), models.end(), model) == models.end())
      d.fail(k, fmt::format("not used with model = \"{}\"", model));
  };
  only("omega", {"constant", "spin"});
  only("final_attitude", {"slew"});
  only("duration_s", in_segment ? std::initializer_list<std::string_view>{"spin", "slew", "hold"}
                                : std::initializer_list<std::string_view>{"slew"});
  if (!in_segment) {
    only("start_s", {"slew"});
    only("segment", {"sequence"});
  }
}

double positiveDuration(const Section& d) {
  const double T = d.number("duration_s");
  if (!(T > 0.0)) d.fail("duration_s", "must be > 0 [s]");
  return T;
}

/// One [[desired.segment]]: spin (omega, duration_s), slew (final_attitude,
/// duration_s) or hold (duration_s). Rate continuity with the previous
/// segment is required.
void appendSegment(const Section& g, ReferenceTrajectory& r, std::vector<std::string>& warnings) {
  const std::string model = g.string("model", "");
  rejectKeysOfOtherModels(g, model, true);
  if (model == "spin") r.appendSpin(g.vec3("omega"), positiveDuration(g));
  else if (model == "slew") r.appendSlew(readAttitude(g, warnings, "final_attitude"), positiveDuration(g));
  else if (model == "hold") r.appendHold(positiveDuration(g));
  else g.fail("model", "must be one of: spin, slew, hold");
  const std::size_t i = r.segments().size() - 1;
  if (i == 0) return;
  const Vec3 before = r.rateAtEnd(i - 1), after = r.rateAtStart(i);
  if ((before - after).norm() > tol::kRateJump)
    g.fail("model", fmt::format("omega_d jumps from [{:.6g}, {:.6g}, {:.6g}] to [{:.6g}, {:.6g}, {:.6g}] rad/s at "
                                "t = {:.6g} s: a segment must start with the rate the previous one ends with",
                                before.x(), before.y(), before.z(), after.x(), after.y(), after.z(),
                                r.segments()[i].t_start));
}

/// [desired]: the reference trajectory (docs/scenario.md, "Reference trajectories").
void readReference(const Section& d, Scenario& s) {
  const std::string model = d.string("model", "constant");
  rejectKeysOfOtherModels(d, model, false);
  const Mat3 R0 = d.has("attitude") ? readAttitude(d, s.warnings) : Mat3::Identity();
  if (model == "constant" || model == "spin") {
    if (model == "spin" && !d.has("omega")) d.fail("omega", "required for model = \"spin\" [rad/s, desired frame]");
    s.reference = ReferenceTrajectory::constant(R0, d.vec3("omega", Vec3::Zero()));
  } else if (model == "slew") {
    const double t0 = d.number("start_s", 0.0);
    if (!(t0 >= 0.0)) d.fail("start_s", "must be >= 0 [s]");
    s.reference = ReferenceTrajectory::slew(R0, readAttitude(d, s.warnings, "final_attitude"), t0, positiveDuration(d));
  } else if (model == "sequence") {
    const toml::node* n = d.get("segment");
    const toml::array* arr = n ? n->as_array() : nullptr;
    if (!arr || arr->empty()) d.fail("segment", "model = \"sequence\" needs one or more [[desired.segment]] tables");
    s.reference = ReferenceTrajectory(R0);
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table* t = arr->get(i)->as_table();
      if (!t) d.fail("segment", "must be an array of tables ([[desired.segment]] sections)");
      appendSegment(d.subAt("segment", i), s.reference, s.warnings);
    }
  } else {
    d.fail("model", "must be one of: constant, spin, slew, sequence");
  }
  s.reference.model = model;
  s.R_ND0 = R0;
  s.omega_DN_D = s.reference.at(0.0).omega_DN_D;
}

void readStates(const Section& top, Scenario& s) {
  const Section initial = top.sub("initial");
  if (!initial.has("attitude")) initial.fail("attitude", "required");
  s.initial.R_NB = readAttitude(initial, s.warnings);
  s.initial.omega_BN_B = initial.vec3("omega", Vec3::Zero());
  readReference(top.sub("desired"), s);
}

void rejectUnusedKeys(const Section& d, const std::string& model) {
  for (std::string_view k : {"vector"})
    if (model != "constant" && d.has(k)) d.fail(k, "only used with model = \"constant\"");
  for (std::string_view k : {"amplitude", "frequency", "phase"})
    if (model != "sinusoid" && d.has(k)) d.fail(k, "only used with model = \"sinusoid\"");
}

void readDisturbance(const Section& d, Scenario& s) {
  const std::string model = d.string("model", "none");
  rejectUnusedKeys(d, model);
  if (model == "none") s.disturbance = Disturbance::none();
  else if (model == "paper") s.disturbance = Disturbance::paper();
  else if (model == "constant") s.disturbance = Disturbance::constant(d.vec3("vector"));
  else if (model == "sinusoid")
    s.disturbance = Disturbance::sinusoid(d.vec3("amplitude"), d.vec3("frequency"), d.vec3("phase", Vec3::Zero()));
  else d.fail("model", "must be one of: none, paper, constant, sinusoid");
  s.disturbance_bound = d.number("bound", s.disturbance.amplitudeBound());
  if (!(s.disturbance_bound >= 0.0)) d.fail("bound", "must be >= 0 [N m]");
}

/// lambda = "auto" or a positive number [1/s].
void readLambda(const Section& c, Scenario& s) {
  const toml::node* n = c.get("lambda");
  s.controller.lambda_auto = !n || (n->is_string() && n->as_string()->get() == "auto");
  if (s.controller.lambda_auto) return;
  const auto x = asDouble(*n);
  if (!x || !(*x > 0.0) || !std::isfinite(*x)) c.fail("lambda", "must be \"auto\" or a positive number [1/s]");
  s.controller.ftsmc.lambda = *x;
}

/// [controller.kulumani-lee]: defaults scale with the inertia (defaultKulumaniLeeConfig).
KulumaniLeeConfig readKulumaniLee(const Section& k, const Mat3& inertia_B) {
  KulumaniLeeConfig c = defaultKulumaniLeeConfig(inertia_B);
  c.G = k.vec3("G", c.G);
  if (!(c.G.minCoeff() > 0.0)) k.fail("G", "each entry of the diagonal must be > 0");
  c.kp = positive(k, "kp", c.kp);
  c.kv = positive(k, "kv", c.kv);
  c.alpha = positive(k, "alpha", c.alpha);
  c.kd = positive(k, "kd", c.kd);
  c.c = positive(k, "c", c.c);
  c.adaptive = k.boolean("adaptive", c.adaptive);
  return c;
}

/// [controller.geometric-pd]: defaults scale with the inertia (defaultGeometricPdConfig).
GeometricPdConfig readGeometricPd(const Section& g, const Mat3& inertia_B) {
  GeometricPdConfig c = defaultGeometricPdConfig(inertia_B);
  c.kR = positive(g, "kR", c.kR);
  c.kW = positive(g, "kW", c.kW);
  return c;
}

void readController(const Section& c, Scenario& s) {
  const std::string law = c.string("law", "ftsmc");
  if (!lawFromString(law, s.controller.law))
    c.fail("law", "must be one of: ftsmc, ftsmc-unconstrained, ftsmc-tracking, kulumani-lee, geometric-pd");
  s.controller.kulumani_lee = readKulumaniLee(c.sub("kulumani-lee"), s.inertia_B);
  s.controller.geometric_pd = readGeometricPd(c.sub("geometric-pd"), s.inertia_B);
  FtsmcConfig& f = s.controller.ftsmc;
  f.constrained = s.controller.law == LawKind::Ftsmc || s.controller.law == LawKind::FtsmcTracking;
  f.tracking = s.controller.law == LawKind::FtsmcTracking;
  f.tracking_epsilon = positive(c, "tracking_epsilon", f.tracking_epsilon);
  f.alpha = positive(c, "alpha", f.alpha);
  f.sliding.beta1 = positive(c, "beta1", f.sliding.beta1);
  f.sliding.beta2 = positive(c, "beta2", f.sliding.beta2);
  f.beta3 = positive(c, "beta3", f.beta3);
  f.beta4 = positive(c, "beta4", f.beta4);
  f.sliding.p = inOpenUnit(c, "p", f.sliding.p);
  f.sliding.q = aboveOne(c, "q", f.sliding.q);
  f.p1 = inOpenUnit(c, "p1", f.p1);
  f.q1 = aboveOne(c, "q1", f.q1);
  f.sliding.epsilon = positive(c, "epsilon", f.sliding.epsilon);
  f.psi_max = positive(c, "psi_max", f.psi_max);
  f.boundary_layer = c.number("boundary_layer", f.boundary_layer);
  if (!(f.boundary_layer >= 0.0)) c.fail("boundary_layer", "must be >= 0 [rad/s] (0 = the paper's sgn)");
  readLambda(c, s);
  f.inertia_B = s.inertia_B;
  f.tau_bar_d = s.disturbance_bound;
}

SimulationSettings readSimulation(const Section& m) {
  SimulationSettings sim;
  sim.duration = positive(m, "duration", sim.duration);
  sim.control_period = positive(m, "control_period", sim.control_period);
  sim.substeps = countAtLeastOne(m, "substeps", sim.substeps);
  sim.output_every = countAtLeastOne(m, "output_every", sim.output_every);
  sim.settle_tol_deg = positive(m, "settle_tol_deg", sim.settle_tol_deg);
  const double ratio = sim.duration / sim.control_period;
  const double n = std::round(ratio);
  if (!(n >= 1.0 && std::abs(n - ratio) <= tol::kStepCount * ratio))
    m.failAs("duration", fmt::format("{:.6g}", sim.duration),
           fmt::format("must be an integer multiple of simulation.control_period = {:.6g} s (ratio {:.10g})",
                       sim.control_period, ratio));
  return sim;
}

ActuatorLimits readActuator(const Section& a) {
  ActuatorLimits lim;
  if (!a.present()) return lim;
  lim.enabled = true;
  lim.max_torque = a.vec3("max_torque");
  if (!(lim.max_torque.minCoeff() > 0.0)) a.fail("max_torque", "each component must be > 0 [N m]");
  return lim;
}

double inRange(const Section& s, std::string_view k, double fallback, double lo, double hi, std::string_view what) {
  const double x = s.number(k, fallback);
  if (!(x >= lo && x < hi)) s.fail(k, what);
  return x;
}

/// [montecarlo]: the dispersions of `keepout montecarlo` (docs/montecarlo.md).
DispersionSpec readMonteCarlo(const Section& m) {
  DispersionSpec d;
  const std::string init = m.string("initial_attitude", toString(d.initial_attitude));
  if (init == "nominal") d.initial_attitude = AttitudeDispersion::Nominal;
  else if (init == "uniform") d.initial_attitude = AttitudeDispersion::Uniform;
  else if (init == "gaussian") d.initial_attitude = AttitudeDispersion::Gaussian;
  else m.fail("initial_attitude", "must be one of: nominal, uniform, gaussian");
  const std::string des = m.string("desired_attitude", toString(d.desired_attitude));
  if (des == "nominal") d.desired_attitude = AttitudeDispersion::Nominal;
  else if (des == "uniform") d.desired_attitude = AttitudeDispersion::Uniform;
  else m.fail("desired_attitude", "must be one of: nominal, uniform");
  d.sigma_deg = positive(m, "sigma_deg", d.sigma_deg);
  d.min_initial_margin_deg =
      inRange(m, "min_initial_margin_deg", d.min_initial_margin_deg, 0.0, 180.0, "must be in [0, 180) [deg]");
  d.tr_margin = inRange(m, "tr_margin", d.tr_margin, 0.0, 4.0, "must be in [0, 4) (reject tr R_e(0) < -1 + tr_margin)");
  d.omega_sigma = inRange(m, "omega_sigma", d.omega_sigma, 0.0, INFINITY, "must be >= 0 [rad/s]");
  d.inertia_percent = inRange(m, "inertia_percent", d.inertia_percent, 0.0, 100.0, "must be in [0, 100) [%]");
  d.inertia_axis_deg = inRange(m, "inertia_axis_deg", d.inertia_axis_deg, 0.0, INFINITY, "must be >= 0 [deg]");
  d.disturbance_scale = inRange(m, "disturbance_scale", d.disturbance_scale, 0.0, 1.0 + 1e-12, "must be in [0, 1]");
  d.disturbance_phase_deg =
      inRange(m, "disturbance_phase_deg", d.disturbance_phase_deg, 0.0, INFINITY, "must be >= 0 [deg]");
  d.desired_rate_max = inRange(m, "desired_rate_max", d.desired_rate_max, 0.0, INFINITY, "must be >= 0 [rad/s]");
  return d;
}

// ---- cross-checks ----------------------------------------------------------

/// The boresight at attitude R (body -> inertial) must be strictly outside
/// every cone (Assumption 2).
void checkOutsideCones(const Section& parent, const Mat3& R, const ConeSet& cones) {
  for (int i = 0; i < cones.size(); ++i) {
    if (cones.margin(i, R) > tol::kBoundaryMargin) continue;
    const std::string what = fmt::format(
        "the boresight is inside or on the boundary of keep_out {} (angular margin {:.6g} deg, must be > 0): "
        "choose an attitude outside every cone",
        i + 1, cones.angularMargin(i, R) / kRadPerDeg);
    parent.failAs("attitude", "identity", what);
  }
}

/// R_e(0) must be in the domain of the law: not antipodal, outside the
/// cones, Psi(R_e(0)) < Psi_max.
void checkStart(const Section& top, const Scenario& s) {
  const Section initial = top.sub("initial");
  checkOutsideCones(initial, s.initial.R_NB, s.cones);
  checkOutsideCones(top.sub("desired"), s.R_ND0, s.cones);
  const Mat3 R_DB = s.R_ND0.transpose() * s.initial.R_NB;
  const double s2 = evaluatePotential(R_DB, ConeSet(), s.controller.ftsmc.alpha, false, false).s2;
  if (s2 <= tol::kAntipodeInput)
    initial.fail("attitude", fmt::format("R_e(0) = R_ND0^T R_NB(0) is a 180 deg rotation (1 + tr R_e = {:.3g} <= "
                                         "{:.0e}), where e_r is undefined: change initial or desired attitude",
                                         s2, tol::kAntipodeInput));
  const double psi =
      evaluatePotential(R_DB, s.cones.inFrame(s.R_ND0), s.controller.ftsmc.alpha, s.controller.ftsmc.constrained, false).psi;
  if (!(s.controller.ftsmc.psi_max > psi))
    top.sub("controller")
        .failAs("psi_max", fmt::format("{:.6g}", s.controller.ftsmc.psi_max),
              fmt::format("must be > Psi(R_e(0)) = {:.6g} (law {}): raise it", psi, toString(s.controller.law)));
}

/// Assumption 2 for a moving reference: R_d(t) outside every cone over the
/// whole run (sampled, see firstConeContact).
void checkReference(const Section& desired, const Scenario& s) {
  if (s.reference.isStatic()) return;  // the t = 0 check in checkStart covers it
  const auto hit = firstConeContact(s.reference, s.cones, s.sim.duration, s.sim.control_period);
  if (!hit) return;
  desired.failAs("model", fmt::format("\"{}\"", s.reference.model),
                 fmt::format("the reference enters or touches keep_out {} at t = {:.6g} s (angular margin {:.4g} deg): "
                             "Assumption 2 needs R_d(t) outside every cone for the whole run; change the reference "
                             "or the duration",
                             hit->cone + 1, hit->t, hit->margin_deg));
}

void warnLowBound(const Section& d, Scenario& s) {
  const double dt = s.sim.control_period / s.sim.substeps / kBoundSamplesPerSubstep;
  const double peak = s.disturbance.sampledBound(s.sim.duration, dt);
  if (s.disturbance_bound < peak)
    s.warnings.push_back(fmt::format(
        "WARNING: {} = {:.6g} N m is below the peak disturbance {:.6g} N m over the run: the controller's gamma "
        "may not dominate the disturbance (raise it to at least {:.6g})",
        d.key("bound"), s.disturbance_bound, peak, peak));
}

/// lambda_smallest always; lambda itself when "auto".
void resolveLambda(const Section& c, Scenario& s) {
  resolveAutoLambda(s);
  if (!s.controller.lambda_auto && s.controller.ftsmc.lambda < s.controller.lambda_smallest) {
    s.warnings.push_back(fmt::format(
        "{} = {:.6g} is below the smallest value {:.6g} 1/s: ||S(0)|| > rho(0): the rho barrier starts violated "
        "(use lambda = \"auto\" or a larger value)",
        c.key("lambda"), s.controller.ftsmc.lambda, s.controller.lambda_smallest));
  }
}

Scenario buildScenario(const Source& file, const toml::table& root) {
  Scenario s;
  s.source = file.label;
  const Section top(file, &root, "");
  s.name = top.string("name", std::filesystem::path(file.label).stem().string());
  const Section sc = top.sub("spacecraft");
  s.inertia_B = readInertia(sc);
  const Vec3 boresight_B = readDirection(sc, "boresight", s.warnings);
  s.cones = readCones(file, root, boresight_B, s.warnings);
  const Section constraints = top.sub("constraints");
  s.strict_assumption3 = constraints.boolean("strict_assumption3", false);
  checkOverlaps(constraints, s);
  readStates(top, s);
  readDisturbance(top.sub("disturbance"), s);
  readController(top.sub("controller"), s);
  s.sim = readSimulation(top.sub("simulation"));
  s.actuator = readActuator(top.sub("actuator"));
  s.montecarlo = readMonteCarlo(top.sub("montecarlo"));
  checkStart(top, s);
  checkReference(top.sub("desired"), s);
  if (s.controller.law == LawKind::Ftsmc && !s.reference.isStatic() && !s.cones.empty())
    s.warnings.push_back(
        "WARNING: controller.law = \"ftsmc\" with a moving reference: the paper's law drops the moving-axes term "
        "of dPsi/dt (ERRATA E7) and enters cones in Monte Carlo campaigns (docs/tracking.md); use "
        "law = \"ftsmc-tracking\"");
  warnLowBound(top.sub("disturbance"), s);
  resolveLambda(top.sub("controller"), s);
  return s;
}

// ---- unknown keys ----------------------------------------------------------

void checkKeys(const Source& src, const toml::table& t, const std::string& pattern, const std::string& display);

/// node sits at the (known, non-leaf) schema path pattern: a table, or for
/// keep_out an array of tables.
void checkChildren(const Source& src, const toml::node& node, const std::string& pattern, const std::string& display) {
  if (!isArrayOfTables(pattern)) {
    if (!node.is_table()) src.fail(display, render(node), "must be a table");
    checkKeys(src, *node.as_table(), pattern, display);
    return;
  }
  const toml::array* arr = node.as_array();
  if (!arr) src.fail(display, render(node), fmt::format("must be an array of tables ([[{}]] sections)", display));
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string d = fmt::format("{}.{}", display, i);
    if (!arr->get(i)->is_table()) src.fail(d, render(*arr->get(i)), "must be a table");
    checkKeys(src, *arr->get(i)->as_table(), pattern + ".#", d);
  }
}

void checkKeys(const Source& src, const toml::table& t, const std::string& pattern, const std::string& display) {
  for (auto&& [k, node] : t) {
    const std::string p = join(pattern, k.str());
    if (isLeaf(p)) continue;
    if (!isKnown(p)) src.failLine(unknownKeyText(pattern, display, k.str()));
    checkChildren(src, node, p, join(display, k.str()));
  }
}

// ---- overrides -------------------------------------------------------------

bool isIndex(std::string_view seg) {
  return !seg.empty() && std::all_of(seg.begin(), seg.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> segs;
  std::size_t from = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', from)) {
    segs.push_back(path.substr(from, dot - from));
    from = dot + 1;
  }
  segs.push_back(path.substr(from));
  return segs;
}

/// The schema pattern of an override path; rejects paths not in the schema.
std::string overridePattern(const Source& src, const std::vector<std::string>& segs) {
  std::string pattern, display;
  for (const std::string& seg : segs) {
    const std::string p = join(pattern, isIndex(seg) ? "#" : seg);
    if (!isKnown(p)) src.failLine(unknownKeyText(pattern, display, seg));
    pattern = p;
    display = join(display, seg);
  }
  return pattern;
}

/// The value text read as TOML (`v = <text>`); a bare string if that fails.
toml::table overrideValue(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
    // not a TOML value: the text itself, e.g. auto or ftsmc-unconstrained
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

std::size_t indexOf(const Source& src, const toml::array& arr, const std::string& seg, const std::string& display) {
  std::size_t i = 0;
  if (std::from_chars(seg.data(), seg.data() + seg.size(), i).ec != std::errc() || i >= arr.size())
    src.failLine(fmt::format("{}: index {} out of range: the file has {} [[{}]] tables (indices from 0)", display,
                             seg, arr.size(), display));
  return i;
}

/// The container (table or array) that holds the last segment, creating
/// missing tables on the way.
toml::node& overrideParent(const Source& src, toml::table& root, const std::vector<std::string>& segs) {
  toml::node* cur = &root;
  std::string display;
  for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
    const std::string& seg = segs[k];
    toml::node* next = nullptr;
    if (toml::array* arr = cur->as_array()) {
      next = arr->get(indexOf(src, *arr, seg, display));
    } else {
      toml::table& t = *cur->as_table();
      if (!t.contains(seg)) {
        if (isIndex(segs[k + 1]))
          src.failLine(fmt::format("{}: the file has no [[{}]] tables", join(display, seg), join(display, seg)));
        t.insert(seg, toml::table{});
      }
      next = t.get(seg);
    }
    display = join(display, seg);
    if (!next->is_table() && !next->is_array())
      src.failLine(fmt::format("'{}' is a value in the file, not a table", display));
    cur = next;
  }
  return *cur;
}

void applyOverride(toml::table& root, const Override& o) {
  const Source src{fmt::format("--set {}={}", o.path, o.value)};
  const std::vector<std::string> segs = splitPath(o.path);
  const std::string pattern = overridePattern(src, segs);
  toml::table parsed = overrideValue(o.value);
  toml::node& value = *parsed.get("v");
  if (!isLeaf(pattern)) checkChildren(src, value, pattern, o.path);  // a whole table given inline
  toml::node& parent = overrideParent(src, root, segs);
  if (toml::array* arr = parent.as_array()) {
    const std::size_t i = indexOf(src, *arr, segs.back(), o.path.substr(0, o.path.rfind('.')));
    arr->replace(arr->cbegin() + static_cast<long>(i), std::move(value));
  } else {
    parent.as_table()->insert_or_assign(segs.back(), std::move(value));
  }
}

toml::table parseToml(const Source& file, const std::string& text) {
  try {
    return toml::parse(text, file.label);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    std::replace(what.begin(), what.end(), '\n', ' ');
    file.failLine(fmt::format("line {}, column {}: TOML syntax error: {}", e.source().begin.line,
                              e.source().begin.column, what));
  }
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

}  // namespace

Override parseOverride(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  Override o;
  if (eq != std::string::npos) o = {trim(std::string_view(arg).substr(0, eq)), trim(std::string_view(arg).substr(eq + 1))};
  if (eq == std::string::npos || o.path.empty())
    throw ScenarioError(fmt::format("--set {}: expected key.path=value, e.g. controller.alpha=5", arg));
  return o;
}

Scenario parseScenario(const std::string& toml_text, const std::string& source_name,
                       const std::vector<Override>& overrides) {
  const Source file{source_name};
  toml::table root = parseToml(file, toml_text);
  checkKeys(file, root, "", "");
  for (const Override& o : overrides) applyOverride(root, o);
  return buildScenario(file, root);
}

Scenario loadScenario(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) throw ScenarioError(fmt::format("{}: cannot open file", path));
  std::ostringstream text;
  text << in.rdbuf();
  return parseScenario(text.str(), path, overrides);
}

}  // namespace keepout
