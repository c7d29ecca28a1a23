// keepout check SCENARIO [--set key=value ...]
#include <numbers>
#include <fmt/format.h>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "keepout/campaign/check.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/io/output.hpp"

namespace keepout::cli {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct CheckArgs {
  std::string scenario;
  std::vector<std::string> sets;
};

void printMargins(const Scenario& sc, const std::vector<ConstraintCheck>& margins) {
  if (sc.cones.empty()) {
    fmt::print("constraints: none\n");
    return;
  }
  fmt::print("margins: the angle from the sensor's boresight to each constraint's edge (> 0 where it holds: outside a "
             "keep_out cone, inside a keep_in zone), and m_i = cos theta_i - y_i . R g_i (cos units; a keep_in zone "
             "in its keep-out form, docs/constraints.md)\n");
  fmt::print("{:>6} {:<16} {:<8} {:<12} {:>10} {:>19} {:>19} {:>14} {:>14}\n", "cone", "name", "kind", "sensor",
             "theta_deg", "initial_margin_deg", "desired_margin_deg", "initial_m", "desired_m");
  for (int i = 0; i < sc.cones.size(); ++i) {
    const ConstraintCheck& c = margins[static_cast<std::size_t>(i)];
    fmt::print("{:>6} {:<16} {:<8} {:<12} {:>10.4f} {:>19.6f} {:>19.6f} {:>14.6e} {:>14.6e}\n", i + 1,
               constraintName(sc, i), toString(sc.cones[i].kind), sensorName(sc, sc.cones[i].sensor),
               c.half_angle_rad * kRadToDeg, c.initial_margin_rad * kRadToDeg, c.desired_margin_rad * kRadToDeg,
               c.initial_m, c.desired_m);
  }
}

/// The filter's barrier at the start (docs/safety.md, S9): whether a bounded
/// torque can keep every cone from there.
void printViability(const Scenario& sc, const std::optional<ViabilityCheck>& v) {
  if (!v) return;
  const char* verdict = v->viable ? "yes" : "NO";
  switch (v->bound) {
    case BrakingBound::Unbounded:
      fmt::print("viable start: {} (no torque bound: the start's margin to {} minus buffer_deg is {:.6g} deg)\n",
                 verdict, constraintLabel(sc, v->constraint), v->barrier_rad * kRadToDeg);
      break;
    case BrakingBound::None:
      fmt::print("viable start: NO (min max_torque {:.6g} N m <= disturbance.bound {:.6g} N m: nothing is left to "
                 "brake with)\n", v->min_max_torque_Nm, sc.disturbance_bound);
      break;
    case BrakingBound::Bounded:
      fmt::print("viable start: {} (barrier H' = {:.6g} deg at {}: margin minus buffer minus {:.3g} of the "
                 "stopping angle E/(U_bar - d_bar) = {:.6g} J / {:.6g} N m = {:.6g} deg, the share that can close on "
                 "it)\n",
                 verdict, v->barrier_rad * kRadToDeg, constraintLabel(sc, v->constraint), v->closing_share,
                 v->kinetic_energy_J, v->guaranteed_brake_Nm, v->stopping_angle_rad * kRadToDeg);
      break;
    case BrakingBound::Backup: {
      const Vec3& d = v->harbour_N;
      fmt::print("viable start: {} (backup barrier h = {:.6g} deg at {}: the backup from the start turns the "
                 "boresight to harbour {} of {}, [{:.4f}, {:.4f}, {:.4f}] inertial, {}; terminal term {:.6g} deg)\n",
                 verdict, v->barrier_rad * kRadToDeg,
                 v->constraint >= 0 ? constraintLabel(sc, v->constraint) : std::string("the terminal set"),
                 v->harbour + 1, v->harbours, d.x(), d.y(), d.z(),
                 v->viable ? "clear of every cone on the way" : "and some cone closes on it first (or it gets there too late)",
                 v->terminal_rad * kRadToDeg);
      break;
    }
  }
  fmt::print("safety filter: {}\n", !sc.safety.enabled ? "none"
                                     : sc.backup       ? "cbf (the backup-set filter on moving cones, S10)"
                                                       : "cbf");
}

/// What the law reads (docs/sensing.md): the estimator, its sensors and the timing.
void printSensing(const Scenario& sc) {
  const SensingSpec& n = sc.sensing;
  const double T = sc.sim.control_period;
  const std::string timing = fmt::format("delay {} control periods ({:.6g} s), torque quantum {}", n.delay_steps,
                                         n.delay_steps * T,
                                         n.torque_quantum > 0.0 ? fmt::format("{:.6g} N m", n.torque_quantum) : "none");
  if (!n.estimated()) {
    fmt::print("sensing: the law reads the true state (estimator.type = \"truth\"); {}\n", timing);
    return;
  }
  constexpr double kArcsec = 180.0 / std::numbers::pi * 3600.0;
  const StarTrackerSpec& st = n.tracker;
  fmt::print("sensing: mekf; {}\n", timing);
  fmt::print("  star tracker: {:.4g} / {:.4g} arcsec (across / about its boresight) every {} control periods "
             "({:.6g} Hz)\n",
             st.sigma_cross * kArcsec, st.sigma_about * kArcsec, n.tracker_every, 1.0 / (n.tracker_every * T));
  if (st.sun_exclusion > 0.0) {
    const double sun = angleBetween(Vec3(sc.initial.R_NB * st.boresight_B), st.sun_N);
    fmt::print("  Sun exclusion {:.4g} deg; at the start the tracker is {:.4g} deg from the Sun{}\n",
               st.sun_exclusion * kRadToDeg, sun * kRadToDeg, sun < st.sun_exclusion ? ": BLIND" : "");
  }
  fmt::print("  gyro: {} samples per control period, sigma_v = {:.4g} rad/s^(1/2), sigma_u = {:.4g} rad/s^(3/2), "
             "initial bias {:.4g} deg/h (1 sigma per axis)\n",
             n.gyro_per_period, n.gyro.sigma_v, n.gyro.sigma_u, n.gyro_bias_sigma * kRadToDeg * 3600.0);
}

/// With a torque box: whether it will clip the law. A clipped law loses the
/// paper's guarantee, so the check warns and points to the filter.
void printTorqueLimit(const Scenario& sc, const std::optional<TorqueLimitCheck>& c) {
  if (!c) return;
  const Vec3& U = c->max_torque_B;
  const Vec3& u0 = c->initial_torque_B;
  const Vec3& peak = c->peak_torque_B;
  fmt::print("torque limit: max_torque = [{:.4g}, {:.4g}, {:.4g}] N m; the law asks [{:.4g}, {:.4g}, {:.4g}] N m at "
             "t = 0 and up to [{:.4g}, {:.4g}, {:.4g}] N m per axis along the run without the limit\n",
             U.x(), U.y(), U.z(), u0.x(), u0.y(), u0.z(), peak.x(), peak.y(), peak.z());
  if (!c->binds) {
    fmt::print("  the limit does not bind along the nominal run (dispersed runs may still reach it)\n");
    return;
  }
  fmt::print("  WARNING: the limit binds: the law asks up to {:.3g}x the box. The paper's guarantee assumes "
             "unbounded torque, and a clipped run can enter a cone. {}\n",
             c->ratio,
             sc.safety.enabled ? "The safety filter is on ([safety] filter = \"cbf\")."
                               : "Add [safety] filter = \"cbf\" (docs/safety.md), or slow the law down "
                                 "(docs/gains.md, scaling the gains).");
}

/// With wheels (docs/actuators.md, "Sizing check"): what the law's nominal
/// slew needs of the wheels, and the shortest rest-to-rest slew they allow
/// against the run's duration.
void printWheels(const Scenario& sc, const std::optional<WheelCheck>& c) {
  if (!c) return;
  fmt::print("wheels: {} ({} working), the largest {:.4g} N m, {:.4g} N m s and {:.6g} rpm\n", c->wheels, c->working,
             c->max_torque_Nm, c->max_momentum_Nms, c->max_speed_rpm);
  fmt::print("  the law's nominal slew (ideal actuator) needs wheel momentum up to {:.4g} N m s ({:.3g} % of the "
             "capacity along it, t = {:.4g} s) and wheel torque up to {:.4g} N m ({:.3g} % of the capacity along it, "
             "t = {:.4g} s); disturbances come on top\n",
             c->momentum_need_Nms, 100.0 * c->momentum_ratio, c->momentum_t_s, c->torque_need_Nm,
             100.0 * c->torque_ratio, c->torque_t_s);
  if (c->momentum_ratio > 1.0)
    fmt::print("  WARNING: the slew needs more momentum than the wheels hold: they will saturate\n");
  if (c->torque_ratio > 1.0)
    fmt::print("  WARNING: the law asks more torque than the wheels give: the allocation scales it down{}\n",
               sc.safety.enabled ? "" : "; add [safety] filter = \"cbf\" (docs/safety.md)");
  if (!c->slew) return;
  const SlewCheck& s = *c->slew;
  if (!s.min_time_s) {
    fmt::print("  WARNING: along the start's eigenaxis the wheels give {:.4g} N m, not more than disturbance.bound = "
               "{:.4g} N m: no rest-to-rest slew is guaranteed\n",
               s.torque_capacity_Nm, sc.disturbance_bound);
    return;
  }
  fmt::print("  a rest-to-rest slew of {:.4g} deg about the start's eigenaxis takes at least {:.4g} s with these "
             "wheels ({:.4g} N m after disturbance.bound and {:.4g} N m s along the axis); the run lasts {:.6g} s\n",
             s.angle_rad * kRadToDeg, *s.min_time_s, s.torque_Nm, s.momentum_Nms, sc.sim.duration);
  if (!s.fits) fmt::print("  WARNING: that slew cannot fit the wheels' torque and momentum within the run\n");
}

void printBounds(const Scenario& sc, const PaperBounds& b) {
  fmt::print("lambda = {:.6g} 1/s ({}; smallest with ||S(0)|| <= rho(0): {:.6g} 1/s)\n", sc.controller.ftsmc.lambda,
             sc.controller.lambda_auto ? "auto" : "given", sc.controller.lambda_smallest);
  if (b.has_cones) {
    fmt::print("delta = {:.6g} (smallest initial/desired margin, cos units); m (Lemma 7) = {:.6g}\n", b.delta,
               b.m_lemma7);
    const double alpha = sc.controller.ftsmc.alpha;
    const auto verdict = [&](const char* name, double star, const char* thm) {
      fmt::print("{} = {:.6g}: controller alpha = {:.6g} is {} it, so the sufficient condition of {} {}\n", name, star,
                 alpha, alpha >= star ? "at or above" : "below", thm, alpha >= star ? "holds" : "does not hold");
    };
    verdict("alpha_1*(delta)", b.alpha1_star, "Thm 1(ii) (a unique critical point; ERRATA E6: a saddle remains)");
    verdict("alpha_2*(delta)", b.alpha2_star, "Thm 1(iii)");
  } else {
    fmt::print("alpha_1*, alpha_2*: not defined without cones\n");
  }
  fmt::print("T_r bound = {:.6g} s (reaching, Thm 3(i))\n", b.T_r);
  if (b.has_cones) {
    fmt::print("T_s bound = {:.6g} s: Lemma 1 applied to the paper's printed rates (summary.json T_s_bound_s)\n",
               b.T_s_lemma1);
    fmt::print("T_s as printed = {:.6g} s: the paper's eq. (T_s), which does not follow from those rates "
               "(T_s_bound_printed_s); both rest on Lemma 7(i), which fails near the identity (ERRATA E10)\n",
               b.T_s_printed);
  }
}

/// The baselines' gains as resolved (given or the inertia-scaled defaults).
void printBaselineGains(const Scenario& sc) {
  const KulumaniLeeConfig& k = sc.controller.kulumani_lee;
  if (sc.controller.law == LawKind::KulumaniLee)
    fmt::print("kulumani-lee gains: G = [{:.6g}, {:.6g}, {:.6g}], kp = {:.6g}, kv = {:.6g}, alpha = {:.6g}, "
               "kd = {:.6g}, c = {:.6g}, adaptive = {}\n",
               k.G.x(), k.G.y(), k.G.z(), k.kp, k.kv, k.alpha, k.kd, k.c, k.adaptive);
  if (sc.controller.law == LawKind::GeometricPd)
    fmt::print("geometric-pd gains: kR = {:.6g}, kW = {:.6g}\n", sc.controller.geometric_pd.kR, sc.controller.geometric_pd.kW);
  if (sc.controller.law == LawKind::KulumaniLee || sc.controller.law == LawKind::GeometricPd)
    fmt::print("(lambda and the bounds below are those of the ftsmc gains)\n");
}

/// With [epoch]: each body's direction and each constraint's margin at the
/// start (the initial attitude) and the end (the reference's), from the sky
/// evaluated directly (docs/sky.md).
void printSky(const Scenario& sc, const std::optional<SkyCheck>& sky) {
  if (!sky) return;
  const auto deg = [](double r) { return r * 180.0 / std::numbers::pi; };
  fmt::print("sky: epoch {}, {} (N is the GCRF)\n", sc.sky->epoch().formatUtc(0.0, 3)->view(),
             sc.sky->orbit() ? "with an orbit" : "no orbit: the spacecraft at the geocentre");
  for (const auto& [what, at] : {std::pair{"start", &sky->start}, std::pair{"end", &sky->end}}) {
    fmt::print("  {} t = {:.6g} s ({}):", what, at->t_s, sc.sky->epoch().formatUtc(at->t_s, 3)->view());
    for (int b = 0; b < sky::kBodyCount; ++b) {
      if (b == static_cast<int>(sky::Body::Earth) && !sc.sky->orbit()) continue;
      const Vec3& u = at->body_N[static_cast<std::size_t>(b)];
      fmt::print(" {} [{:.6f}, {:.6f}, {:.6f}]", toString(static_cast<sky::Body>(b)), u.x(), u.y(), u.z());
    }
    if (sc.sky->orbit()) fmt::print(", limb radius {:.4f} deg", deg(at->limb_rad));
    fmt::print("\n    margins ({} attitude) [deg]:", what == std::string("start") ? "initial" : "reference");
    for (std::size_t i = 0; i < at->margin_rad.size(); ++i)
      fmt::print(" {} {:.6g}", constraintName(sc, static_cast<int>(i)), deg(at->margin_rad[i]));
    fmt::print("\n");
  }
}

int runCheck(const CheckArgs& a) {
  const Scenario sc = loadScenario(a.scenario, parseOverrides(a.sets));
  requireTrajectoryFits(sc, a.scenario);  // what simulate refuses, check refuses
  fmt::print("scenario: {} ({})\nlaw: {}\n", sc.name, a.scenario, toString(sc.controller.law));
  printBaselineGains(sc);
  const CheckReport rep = checkProblem(sc);
  printMargins(sc, rep.constraints);
  fmt::print("Assumption 3 (pairwise disjoint cones): {}\n", sc.assumption3_holds ? "holds" : "FAILS (warning)");
  printViability(sc, rep.viability);
  printTorqueLimit(sc, rep.torque_limit);
  printWheels(sc, rep.wheels);
  printSky(sc, rep.sky);
  printSensing(sc);
  if (!sc.reference.isStatic()) {
    // A profile has a segment per interval, then the spin after its last row.
    const auto& segs = sc.reference.segments();
    const std::string what = sc.reference.model == ReferenceModel::Table
                                 ? fmt::format("table ({} rows, t = 0 to {:.6g} s)", segs.size(), segs.back().t_start)
                                 : std::string(toString(sc.reference.model));
    fmt::print("reference: {}, |omega_d| <= {:.6g} rad/s; outside every cone over the {:.6g} s run (Assumption 2)\n",
               what, sc.reference.maxRate(), sc.sim.duration);
  }
  printBounds(sc, computeBounds(sc.controller.ftsmc, sc.cones, sc.initial.R_NB, sc.R_ND0));
  fmt::print("outputs: simulate writes trajectory.csv of about {:.3g} MB ({} control steps, output_every = {})\n",
             trajectoryBytesEstimate(sc) / 1e6, sc.sim.steps(), sc.sim.output_every);
  fmt::print("warnings: {}\n", sc.warnings.size());
  for (const std::string& w : sc.warnings) fmt::print("  - {}\n", w);
  return 0;
}

}  // namespace

void addCheckCommand(CLI::App& app, Command& run) {
  auto args = std::make_shared<CheckArgs>();
  auto* sub = app.add_subcommand("check", "Validate a scenario and print margins, Assumption 3, lambda and bounds");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--set", args->sets, "Override a key (repeatable)");
  sub->callback([&run, args] { run = [args] { return runCheck(*args); }; });
}

}  // namespace keepout::cli
