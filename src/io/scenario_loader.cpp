// Scenario files: the loader's flow (docs/scenario.md).
//
// Parse the text -> reject unknown keys (key_check.cpp) -> apply overrides to
// the parsed table (overrides.cpp) -> read and validate every section through
// the schema (read_*.cpp, io/schema.hpp) -> cross-checks that need several
// sections (start attitude vs cones and Psi_max, the moving reference, the
// disturbance bound, lambda). Every rejection is one ScenarioError line
// "<file>: <key> = <value>: <fix>".

#include <filesystem>

#include "loader_parts.hpp"
#include "read_text.hpp"
#include "keepout/potential/potential.hpp"
#include "keepout/limits.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace detail {

namespace {

/// At attitude R (body -> inertial) every sensor must be strictly outside
/// its keep-out cones and strictly inside its keep-in zones (Assumption 2).
void checkAdmissible(const Section& parent, const Mat3& R, const Scenario& s) {
  const ConeSet& cones = s.cones;
  for (int i = 0; i < cones.size(); ++i) {
    if (cones.margin(i, R) > tol::kBoundaryMargin) continue;
    const bool in = cones[i].kind == ConstraintKind::KeepIn;
    const std::string what = fmt::format(
        "{} is {} or on the boundary of {} (angular margin {:.6g} deg, must be > 0): choose an attitude {}",
        s.cones.sensorCount() > 1 ? fmt::format("sensor {}", sensorName(s, cones[i].sensor)) : "the boresight",
        in ? "outside" : "inside", constraintLabel(s, i), cones.angularMargin(i, R) / kRadPerDeg,
        "that keeps every keep_out and keep_in constraint");
    parent.failAs("attitude", "identity", what);
  }
}

/// Constraint i's table: the [[keep_out]] tables come first, then the
/// [[keep_in]] ones (readConstraints). Domain: 0 <= i < s.cones.size().
Section constraintSection(const Section& top, const Scenario& s, int i) {
  const int n_out = s.cones.size() - static_cast<int>(top.tableCount("keep_in"));
  return i < n_out ? top.subAt("keep_out", static_cast<std::size_t>(i))
                   : top.subAt("keep_in", static_cast<std::size_t>(i - n_out));
}

/// The sensor directions some pairs of constraints leave empty on their
/// own, whatever the attitude: two disjoint keep-in zones, or a keep-in zone
/// inside a keep-out cone, on one sensor (docs/constraints.md, C4).
void checkNonEmpty(const Section& top, const Scenario& s) {
  const ConeSet& c = s.cones;
  for (int i = 0; i < c.size(); ++i) {
    if (c[i].kind != ConstraintKind::KeepIn) continue;
    for (int j = 0; j < c.size(); ++j) {
      if (j == i || c[j].sensor != c[i].sensor) continue;
      const Vec3 a = c[i].zoneAxis(), b = c[j].zoneAxis();
      const double sep = angleBetween(a, b);  // [rad]
      const double th_i = c[i].zoneHalfAngle(), th_j = c[j].zoneHalfAngle();
      const bool empty = c[j].kind == ConstraintKind::KeepIn ? (j > i && sep >= th_i + th_j) : sep + th_i <= th_j;
      if (!empty) continue;
      const std::string why =
          c[j].kind == ConstraintKind::KeepIn
              ? fmt::format("{} and {} do not intersect (axes {:.6g} deg apart >= {:.6g} + {:.6g} deg)",
                            constraintLabel(s, i), constraintLabel(s, j), sep / kRadPerDeg, th_i / kRadPerDeg,
                            th_j / kRadPerDeg)
              : fmt::format("{} lies inside {} (axes {:.6g} deg apart + {:.6g} deg <= {:.6g} deg)",
                            constraintLabel(s, i), constraintLabel(s, j), sep / kRadPerDeg, th_i / kRadPerDeg,
                            th_j / kRadPerDeg);
      constraintSection(top, s, i)
          .fail("half_angle_deg", fmt::format("{}: no attitude keeps sensor {} admissible, the target's included; "
                                              "widen or move the zones",
                                              why, sensorName(s, c[i].sensor)));
    }
  }
}

/// R_e(0) must be in the domain of the law: not antipodal, outside the
/// cones, Psi(R_e(0)) < Psi_max.
void checkStart(const Section& top, const Scenario& s) {
  const Section initial = top.sub("initial");
  checkNonEmpty(top, s);
  checkAdmissible(initial, s.initial.R_NB, s);
  checkAdmissible(top.sub("desired"), s.R_ND0, s);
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

/// A reference of angular speed up to `rate` turns at most
/// limits::kMaxReferenceTurnPerPeriod per control period T; otherwise the
/// error names where.key, the key that sets the rate.
void checkReferenceTurn(const Section& where, std::string_view key, double rate, double T, std::string_view fix) {
  if (rate * T <= limits::kMaxReferenceTurnPerPeriod) return;
  where.fail(key, fmt::format("the reference turns up to {:.3g} rad per control period ({:.3g} rad/s * {:.6g} s); at "
                              "most {:g} rad is allowed, or the sampled law aliases it (docs/scenario.md, "
                              "\"Limits\"): {}",
                              rate * T, rate, T, limits::kMaxReferenceTurnPerPeriod, fix));
}

/// Every rate that sets the reference: each segment's, and the campaign's
/// dispersed spin rate.
void checkReferenceRates(const Section& top, const Scenario& s) {
  const double T = s.sim.control_period;
  const Section desired = top.sub("desired");
  const auto& segs = s.reference.segments();
  if (s.reference.model == ReferenceModel::Table) {
    // A bound over every interval of the profile; the worst one is named.
    std::size_t worst = 0;
    for (std::size_t i = 0; i < segs.size(); ++i)
      if (segs[i].maxRate() > segs[worst].maxRate()) worst = i;
    checkReferenceTurn(desired, "file", segs[worst].maxRate(), T,
                       fmt::format("the profile is fastest from t = {:.6g} s; slow it or shorten "
                                   "simulation.control_period",
                                   segs[worst].t_start));
  } else {
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const bool spin = segs[i].kind == ReferenceTrajectory::Kind::Spin;
      checkReferenceTurn(s.reference.model == ReferenceModel::Sequence ? desired.subAt("segment", i) : desired,
                         spin ? "omega" : "duration_s", segs[i].maxRate(), T,
                         spin ? "lower the rate or shorten simulation.control_period"
                              : "lengthen duration_s or shorten simulation.control_period");
    }
  }
  checkReferenceTurn(top.sub("montecarlo"), "desired_rate_max", s.montecarlo.desired_rate_max, T,
                     "lower the dispersed rate or shorten simulation.control_period");
  // Turning axes: aliased like a reference, and bounded over the run.
  for (int i = 0; i < s.cones.size(); ++i) {
    const double rate = s.cones[i].axis_rate.norm();  // [rad/s]
    if (rate == 0.0) continue;
    const Section c = constraintSection(top, s, i);
    checkReferenceTurn(c, "axis_rate", rate, T, "lower the rate or shorten simulation.control_period");
    if (rate * s.sim.duration > limits::kMaxAxisTurn)
      c.fail("axis_rate", fmt::format("the axis turns {:.3g} rad over the run ({:.3g} rad/s * {:.6g} s); at most "
                                      "{:g} rad is allowed (docs/scenario.md, \"Limits\"): lower the rate or "
                                      "shorten simulation.duration",
                                      rate * s.sim.duration, rate, s.sim.duration, limits::kMaxAxisTurn));
  }
}

/// Assumption 2 for a moving reference: R_d(t) outside every cone over the
/// whole run (sampled, see firstConeContact).
void checkReference(const Section& desired, const Scenario& s) {
  if (s.reference.isStatic() && !s.cones.moving()) return;  // the t = 0 check in checkStart covers it
  const auto hit = firstConeContact(s.reference, s.cones, s.sim.duration);
  if (!hit) return;
  desired.failAs("model", fmt::format("\"{}\"", toString(s.reference.model)),
                 fmt::format("the reference {} {} at t = {:.6g} s (angular margin {:.4g} deg): "
                             "Assumption 2 needs R_d(t) admissible for the whole run; change the reference "
                             "or the duration",
                             s.cones[hit->cone].kind == ConstraintKind::KeepIn ? "leaves or touches the edge of"
                                                                               : "enters or touches",
                             constraintLabel(s, hit->cone), hit->t, hit->margin_deg));
}

/// A profile shorter than the run: after its last row the reference spins.
void warnProfileEnd(const Section& desired, Scenario& s) {
  if (s.reference.model != ReferenceModel::Table) return;
  // The table's last segment is the spin that follows its last row.
  const ReferenceTrajectory::Segment& after = s.reference.segments().back();
  if (s.sim.duration > after.t_start)
    s.warnings.push_back(fmt::format(
        "{} ends at t = {:.6g} s, before simulation.duration = {:.6g} s: after its last row the reference "
        "spins at that row's rate [{:.6g}, {:.6g}, {:.6g}] rad/s (give the last row omega = 0 to hold)",
        desired.key("file"), after.t_start, s.sim.duration, after.omega_D.x(), after.omega_D.y(), after.omega_D.z()));
}

void warnLowBound(const Section& d, Scenario& s) {
  // The signal's own resolution, not the integrator's: at 1 kHz, ten
  // samples a substep cost 60 ms of sin and cos for a 200 s run.
  const double peak = s.disturbance.sampledBound(s.sim.duration, s.disturbance.peakResolutionStep());
  if (s.disturbance_bound < peak)
    s.warnings.push_back(fmt::format(
        "{} = {:.6g} N m is below the peak disturbance {:.6g} N m over the run: the controller's gamma "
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
  Settings settings;
  const Section top(file, settings, &root, "", "");
  s.name = top.string("name", std::filesystem::path(file.label).stem().string());
  const Section sc = top.sub("spacecraft");
  s.inertia_B = readInertia(sc);
  readActuator(top.sub("actuator"), s);
  readSky(top, s);
  readConstraints(top, s);
  const Section constraints = top.sub("constraints");
  s.strict_assumption3 = constraints.boolean("strict_assumption3");
  checkOverlaps(constraints, s);
  readStates(top, s);
  readDisturbance(top.sub("disturbance"), s);
  readController(top.sub("controller"), s);
  s.sim = readSimulation(top.sub("simulation"));
  checkSkyDuration(top.sub("simulation"), s);
  s.safety = readSafety(top.sub("safety"), s);
  s.sensing = readSensing(top, s);
  readBackup(top.sub("safety"), s);
  s.montecarlo = readMonteCarlo(top.sub("montecarlo"));
  checkEpochSpread(top.sub("montecarlo"), s);
  checkStart(top, s);
  checkReferenceRates(top, s);
  checkReference(top.sub("desired"), s);
  warnProfileEnd(top.sub("desired"), s);
  if (s.cones.moving() && (s.controller.law == LawKind::Ftsmc || s.controller.law == LawKind::KulumaniLee))
    s.warnings.push_back(fmt::format(
        "some constraints move (axis_rate, or body = ...) and controller.law = \"{}\" takes them as fixed: it "
        "drops their terms of dPsi/dt and de_r/dt and can enter a cone that moves onto the boresight "
        "(docs/constraints.md, C7; docs/sky.md, Goals); law = \"ftsmc-tracking\" takes them in",
        toString(s.controller.law)));
  if (s.controller.law == LawKind::Ftsmc && !s.reference.isStatic() && !s.cones.empty())
    s.warnings.push_back(
        "controller.law = \"ftsmc\" with a moving reference: the paper's law drops the moving-axes term "
        "of dPsi/dt (ERRATA E7) and enters cones in Monte Carlo campaigns (docs/tracking.md); use "
        "law = \"ftsmc-tracking\"");
  warnLowBound(top.sub("disturbance"), s);
  resolveLambda(top.sub("controller"), s);
  s.settings = settings.nested();
  return s;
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

}  // namespace

}  // namespace detail

Scenario parseScenario(const std::string& toml_text, const std::string& source_name,
                       const std::vector<Override>& overrides) {
  const detail::Source file{source_name};
  toml::table root = detail::parseToml(file, toml_text);
  detail::checkKeys(file, root, "", "");
  for (const Override& o : overrides) detail::applyOverride(root, o);
  return detail::buildScenario(file, root);
}

Scenario loadScenario(const std::string& path, const std::vector<Override>& overrides) {
  return parseScenario(detail::readText(path, limits::kMaxScenarioBytes, "; a scenario is a few kB of TOML"), path,
                       overrides);
}

}  // namespace keepout
