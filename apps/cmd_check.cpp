// keepout check SCENARIO [--set key=value ...]
#include <numbers>
#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <memory>

#include "commands.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/io/output.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout::cli {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct CheckArgs {
  std::string scenario;
  std::vector<std::string> sets;
};

void printMargins(const Scenario& sc) {
  if (sc.cones.empty()) {
    fmt::print("constraints: none\n");
    return;
  }
  fmt::print("margins: the angle from the sensor's boresight to each constraint's edge (> 0 where it holds: outside a "
             "keep_out cone, inside a keep_in zone), and m_i = cos theta_i - y_i . R g_i (cos units; a keep_in zone "
             "in its keep-out form, docs/constraints.md)\n");
  fmt::print("{:>6} {:<16} {:<8} {:<12} {:>10} {:>19} {:>19} {:>14} {:>14}\n", "cone", "name", "kind", "sensor",
             "theta_deg", "initial_margin_deg", "desired_margin_deg", "initial_m", "desired_m");
  for (int i = 0; i < sc.cones.size(); ++i)
    fmt::print("{:>6} {:<16} {:<8} {:<12} {:>10.4f} {:>19.6f} {:>19.6f} {:>14.6e} {:>14.6e}\n", i + 1,
               constraintName(sc, i), toString(sc.cones[i].kind), sensorName(sc, sc.cones[i].sensor),
               sc.cones[i].zoneHalfAngle() * kRadToDeg, sc.cones.angularMargin(i, sc.initial.R_NB) * kRadToDeg,
               sc.cones.angularMargin(i, sc.R_ND0) * kRadToDeg, sc.cones.margin(i, sc.initial.R_NB),
               sc.cones.margin(i, sc.R_ND0));
}

/// The filter's barrier at the start (docs/safety.md, S9): whether a bounded
/// torque can keep every cone from there.
void printViability(const Scenario& sc) {
  if (sc.cones.empty()) return;
  const BrakingEnvelope env = brakingEnvelope(sc);
  int cone = -1;
  const double h = directionalBarrier(sc.cones, sc.inertia_B, env, BrakeDrift::make(sc.inertia_B, env),
                                      sc.safety.buffer_rad, sc.initial, &cone);
  const double brake = env.guaranteedBrake();
  if (!std::isfinite(brake)) {
    fmt::print("viable start: {} (no torque bound: the start's margin to {} minus buffer_deg is {:.6g} deg)\n",
               h >= 0.0 ? "yes" : "NO", constraintLabel(sc, cone), h * kRadToDeg);
  } else if (!(brake > 0.0)) {
    fmt::print("viable start: NO (min max_torque {:.6g} N m <= disturbance.bound {:.6g} N m: nothing is left to brake "
               "with)\n", env.max_torque_B.minCoeff(), sc.disturbance_bound);
  } else {
    const double E = RigidBody::fromInertia(sc.inertia_B).energy(sc.initial.omega_BN_B);  // [J]
    const double L = stoppingAngle(sc.inertia_B, sc.initial.omega_BN_B, env);           // [rad]
    const double delta = sc.cones.angularMargin(cone, sc.initial.R_NB) - sc.safety.buffer_rad;
    fmt::print("viable start: {} (barrier H' = {:.6g} deg at {}: margin minus buffer minus {:.3g} of the "
               "stopping angle E/(U_bar - d_bar) = {:.6g} J / {:.6g} N m = {:.6g} deg, the share that can close on it)\n",
               h >= 0.0 ? "yes" : "NO", h * kRadToDeg, constraintLabel(sc, cone), L > 0.0 ? (delta - h) / L : 0.0, E, brake,
               L * kRadToDeg);
  }
  fmt::print("safety filter: {}\n", sc.safety.enabled ? "cbf" : "none");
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

/// With a torque box: whether it will clip the law, from the law's torque at
/// the start and along the nominal run with the box removed. A clipped law
/// loses the paper's guarantee, so the check warns and points to the filter.
void printTorqueLimit(const Scenario& sc) {
  if (!sc.actuator.enabled) return;
  const Vec3& U = sc.actuator.max_torque;
  const ControlOutput u0 = checked(makeController(sc.controller, sc.cones))->update(sc.initial, sc.referenceAt(0.0), 0.0);
  Problem free = sc;
  free.actuator.enabled = false;
  free.safety.enabled = false;
  Vec3 peak = Vec3::Zero();  // per-axis peak of the law's torque along the unlimited run [N*m]
  for (const TrajectorySample& x : simulate(free).samples) peak = peak.cwiseMax(x.tau.cwiseAbs());
  fmt::print("torque limit: max_torque = [{:.4g}, {:.4g}, {:.4g}] N m; the law asks [{:.4g}, {:.4g}, {:.4g}] N m at "
             "t = 0 and up to [{:.4g}, {:.4g}, {:.4g}] N m per axis along the run without the limit\n",
             U.x(), U.y(), U.z(), u0.tau_B.x(), u0.tau_B.y(), u0.tau_B.z(), peak.x(), peak.y(), peak.z());
  const bool binds = (peak.array() > U.array()).any() || (u0.tau_B.cwiseAbs().array() > U.array()).any();
  if (!binds) {
    fmt::print("  the limit does not bind along the nominal run (dispersed runs may still reach it)\n");
    return;
  }
  const double over = (peak.array() / U.array()).maxCoeff();
  fmt::print("  WARNING: the limit binds: the law asks up to {:.3g}x the box. The paper's guarantee assumes "
             "unbounded torque, and a clipped run can enter a cone. {}\n",
             over,
             sc.safety.enabled ? "The safety filter is on ([safety] filter = \"cbf\")."
                               : "Add [safety] filter = \"cbf\" (docs/safety.md), or slow the law down "
                                 "(docs/gains.md, scaling the gains).");
}

/// With wheels (docs/actuators.md, "Sizing check"): the wheel momentum and
/// torque the law's nominal slew needs, from the run with an ideal
/// unbounded actuator, against the wheels' capacity along the same body
/// direction; and the shortest rest-to-rest slew of the start's error angle
/// about its eigenaxis that the wheels allow, against the run's duration.
void printWheels(const Scenario& sc) {
  if (!sc.wheels) return;
  const WheelArray& w = *sc.wheels;
  const int n = w.size();
  WheelVec H_max(n), U_max(n);
  for (int i = 0; i < n; ++i) {
    H_max[i] = w.wheel(i).spin_inertia * w.wheel(i).max_speed;
    U_max[i] = w.wheel(i).max_torque;
  }
  double rpm_max = 0.0;
  for (int i = 0; i < n; ++i) rpm_max = std::max(rpm_max, w.wheel(i).max_speed * 30.0 / std::numbers::pi);
  fmt::print("wheels: {} ({} working), the largest {:.4g} N m, {:.4g} N m s and {:.6g} rpm\n", n, w.workingCount(),
             U_max.maxCoeff(), H_max.maxCoeff(), rpm_max);
  Problem ideal = sc;
  ideal.wheels.reset();
  ideal.safety.enabled = false;
  const WheelVec h0 = w.momentum(w.initialSpeed(), sc.initial.omega_BN_B);
  const Vec3 H_N0 = sc.initial.R_NB * (sc.inertia_B * sc.initial.omega_BN_B + w.storedMomentumB(h0));  // [N*m*s]
  double worst_h = 0.0, need_h = 0.0, worst_u = 0.0, need_u = 0.0, t_h = 0.0, t_u = 0.0;
  for (const TrajectorySample& x : simulate(ideal).samples) {
    // The wheels hold what the body does not: G h = R^T H_N - J omega; they
    // give the body tau = -G a - omega x G h, so G a = -(tau + omega x G h).
    const Mat3 R = x.q_NB.toRotationMatrix();
    const Vec3 Gh = R.transpose() * H_N0 - sc.inertia_B * x.omega_B;
    const Vec3 Ga = x.tau + x.omega_B.cross(Gh);
    if (Gh.norm() > 0.0) {
      const double r = Gh.norm() / capacityAlong(w, H_max, Gh);
      if (r > worst_h) worst_h = r, need_h = Gh.norm(), t_h = x.t;
    }
    if (Ga.norm() > 0.0) {
      const double r = Ga.norm() / capacityAlong(w, U_max, Ga);
      if (r > worst_u) worst_u = r, need_u = Ga.norm(), t_u = x.t;
    }
  }
  fmt::print("  the law's nominal slew (ideal actuator) needs wheel momentum up to {:.4g} N m s ({:.3g} % of the "
             "capacity along it, t = {:.4g} s) and wheel torque up to {:.4g} N m ({:.3g} % of the capacity along it, "
             "t = {:.4g} s); disturbances come on top\n",
             need_h, 100.0 * worst_h, t_h, need_u, 100.0 * worst_u, t_u);
  if (worst_h > 1.0) fmt::print("  WARNING: the slew needs more momentum than the wheels hold: they will saturate\n");
  if (worst_u > 1.0)
    fmt::print("  WARNING: the law asks more torque than the wheels give: the allocation scales it down{}\n",
               sc.safety.enabled ? "" : "; add [safety] filter = \"cbf\" (docs/safety.md)");
  // The shortest rest-to-rest slew: bang-bang at the torque left after the
  // disturbance bound, coasting at the momentum limit if it is reached.
  const Vec3 u = so3::log(sc.R_ND0.transpose() * sc.initial.R_NB);  // body frame [rad]
  const double theta = u.norm();
  if (theta == 0.0) return;
  const Vec3 e = u / theta;
  const double J_e = e.dot(sc.inertia_B * e);                            // [kg*m^2]
  const double torque = capacityAlong(w, U_max, e) - sc.disturbance_bound;  // [N*m]
  const double momentum = capacityAlong(w, H_max, e);                    // [N*m*s]
  if (!(torque > 0.0)) {
    fmt::print("  WARNING: along the start's eigenaxis the wheels give {:.4g} N m, not more than disturbance.bound = "
               "{:.4g} N m: no rest-to-rest slew is guaranteed\n",
               torque + sc.disturbance_bound, sc.disturbance_bound);
    return;
  }
  const double a = torque / J_e, w_max = momentum / J_e;  // [rad/s^2], [rad/s]
  const double t_min = std::sqrt(theta * a) <= w_max ? 2.0 * std::sqrt(theta / a) : theta / w_max + w_max / a;
  fmt::print("  a rest-to-rest slew of {:.4g} deg about the start's eigenaxis takes at least {:.4g} s with these "
             "wheels ({:.4g} N m after disturbance.bound and {:.4g} N m s along the axis); the run lasts {:.6g} s\n",
             theta * kRadToDeg, t_min, torque, momentum, sc.sim.duration);
  if (t_min > sc.sim.duration)
    fmt::print("  WARNING: that slew cannot fit the wheels' torque and momentum within the run\n");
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

int runCheck(const CheckArgs& a) {
  const Scenario sc = loadScenario(a.scenario, parseOverrides(a.sets));
  requireTrajectoryFits(sc, a.scenario);  // what simulate refuses, check refuses
  fmt::print("scenario: {} ({})\nlaw: {}\n", sc.name, a.scenario, toString(sc.controller.law));
  printBaselineGains(sc);
  printMargins(sc);
  fmt::print("Assumption 3 (pairwise disjoint cones): {}\n", sc.assumption3_holds ? "holds" : "FAILS (warning)");
  printViability(sc);
  printTorqueLimit(sc);
  printWheels(sc);
  printSensing(sc);
  if (!sc.reference.isStatic()) {
    // A profile has a segment per interval, then the spin after its last row.
    const auto& segs = sc.reference.segments();
    const std::string what = sc.reference.model == "table"
                                 ? fmt::format("table ({} rows, t = 0 to {:.6g} s)", segs.size(), segs.back().t_start)
                                 : sc.reference.model;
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
