// The loader's run settings: [disturbance], [simulation], [safety] and the
// dispersions of [montecarlo] (docs/scenario.md, docs/montecarlo.md).

#include <numbers>
#include "loader_parts.hpp"
#include "keepout/limits.hpp"
#include "keepout/sky/constants.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {

namespace {

/// [disturbance.gravity_gradient] of a circular orbit given by its keys (G1).
GravityGradient circularGravityGradient(const Section& gg, Scenario& s) {
  // Their schema default is "computed" (from [orbit]), which without an orbit is no default at all.
  for (const char* k : {"mean_motion", "nadir", "orbit_normal"})
    if (!gg.has(k))
      gg.fail(k, "required without an [orbit] table: give the circular orbit's mean_motion, nadir and "
                 "orbit_normal, or an [orbit]");
  GravityGradient g;
  g.mean_motion = gg.number("mean_motion");
  g.nadir0_N = readDirection(gg, "nadir", s.warnings);
  const Vec3 normal = readDirection(gg, "orbit_normal", s.warnings);
  if (std::abs(normal.dot(g.nadir0_N)) > tol::kOrbitNormal)
    gg.fail("orbit_normal", fmt::format("must be perpendicular to nadir (cosine {:.3g}, allowed {:g})",
                                        normal.dot(g.nadir0_N), tol::kOrbitNormal));
  g.orbit_normal_N = (normal - normal.dot(g.nadir0_N) * g.nadir0_N).normalized();
  return g;
}

/// The gravity gradient of [orbit]: the simulator takes the nadir and
/// n^2 = mu / |r|^3 from the orbit at each RK4 stage (DisturbanceSource,
/// docs/sky.md), so the nadir and normal here (the orbit's at t = 0) only
/// describe it; the mean motion is the perigee's, the largest, so that
/// bound() bounds the torque over the orbit.
GravityGradient orbitGravityGradient(const Section& gg, const sky::Orbit& orbit) {
  for (const char* k : {"mean_motion", "nadir", "orbit_normal"})
    if (gg.has(k))
      gg.fail(k, "not used with an [orbit] table, which gives the nadir and the mean motion: remove one of them");
  const sky::OrbitState x = orbit.at(0.0);
  GravityGradient g;
  const double r_p = orbit.semiMajorAxis_km() * (1.0 - orbit.eccentricity());  // [km]
  g.mean_motion = std::sqrt(sky::kMuEarth / (r_p * r_p * r_p));
  g.nadir0_N = -x.r_N_km.normalized();
  g.orbit_normal_N = x.r_N_km.cross(x.v_N_km_s).normalized();
  return g;
}

}  // namespace

void readDisturbance(const Section& d, Scenario& s) {
  const std::string model = d.choice("model");
  d.rejectUnused(model);
  if (model == "none") s.disturbance = Disturbance::none();
  else if (model == "paper") s.disturbance = Disturbance::paper();
  else if (model == "constant") s.disturbance = Disturbance::constant(d.vec3("vector"));
  else if (model == "sinusoid") s.disturbance = Disturbance::sinusoid(d.vec3("amplitude"), d.vec3("frequency"), d.vec3("phase"));
  const Section gg = d.sub("gravity_gradient");
  if (gg.present() || model == "gravity_gradient") {
    if (!gg.present()) d.fail("model", "\"gravity_gradient\" needs a [disturbance.gravity_gradient] table");
    GravityGradient g = s.sky && s.sky->orbit() ? orbitGravityGradient(gg, *s.sky->orbit()) : circularGravityGradient(gg, s);
    // The mass distribution's inertia: the wheels locked (the simulator refreshes it per run).
    g.inertia_B = s.inertia_B + (s.wheels ? s.wheels->spinInertiaB() : Mat3::Zero());
    s.disturbance.gravity_gradient = g;
  }
  s.disturbance_bound = d.number("bound", s.disturbance.amplitudeBound());
}

SimulationSettings readSimulation(const Section& m) {
  SimulationSettings sim;
  sim.duration = m.number("duration");
  sim.control_period = m.number("control_period");
  sim.substeps = m.integer("substeps");
  sim.output_every = m.integer("output_every");
  sim.settle_tol_deg = m.number("settle_tol_deg");
  const double ratio = sim.duration / sim.control_period;
  // Before the multiple check, whose rounding means nothing at 1e22 steps.
  const double work = ratio * sim.substeps;
  if (!(work <= limits::kMaxIntegratorSteps))
    m.failAs("duration", fmt::format("{:.6g}", sim.duration),
             fmt::format("with simulation.control_period = {:.6g} s and simulation.substeps = {} the run takes "
                         "{:.3g} integrator steps; at most {:.0e} are allowed (docs/scenario.md, \"Limits\"): "
                         "shorten the duration, lengthen control_period or use fewer substeps",
                         sim.control_period, sim.substeps, work, limits::kMaxIntegratorSteps));
  const double n = std::round(ratio);
  if (!(n >= 1.0 && std::abs(n - ratio) <= tol::kStepCount * ratio))
    m.failAs("duration", fmt::format("{:.6g}", sim.duration),
             fmt::format("must be an integer multiple of simulation.control_period = {:.6g} s (ratio {:.10g})",
                         sim.control_period, ratio));
  return sim;
}

SafetyConfig readSafety(const Section& f, const Scenario& s) {
  SafetyConfig cfg;
  cfg.enabled = f.choice("filter") == "cbf";
  cfg.buffer_rad = f.number("buffer_deg") * std::numbers::pi / 180.0;
  cfg.alpha = f.number("alpha");
  if (cfg.alpha * s.sim.control_period > 1.0)
    f.failAs("alpha", fmt::format("{:.6g}", cfg.alpha),
             fmt::format("must be <= 1 / simulation.control_period = {:.6g} 1/s", 1.0 / s.sim.control_period));
  if (!cfg.enabled) return cfg;
  if (!s.actuator.enabled && !s.wheels)
    f.failAs("filter", "\"cbf\"",
             "needs a torque bound to brake with: add [actuator] max_torque = [Ux, Uy, Uz] (N m), or wheels");
  const BrakingEnvelope env = brakingEnvelope(s);
  if (!(env.guaranteedBrake() > 0.0)) {
    if (s.wheels)
      f.failAs("filter", "\"cbf\"",
               fmt::format("needs the wheels' torque cube ({:.6g} N m per axis) above disturbance.bound plus the "
                           "wheels' friction ({:.6g} N m): no torque is left to brake with",
                           env.max_torque_B.x(), env.disturbance_bound));
    f.failAs("filter", "\"cbf\"",
             fmt::format("needs every [actuator] max_torque component above disturbance.bound = {:.6g} N m "
                         "(smallest is {:.6g} N m): no torque is left to brake with after the worst disturbance",
                         s.disturbance_bound, s.actuator.max_torque.minCoeff()));
  }
  return cfg;
}

namespace {

AttitudeDispersion dispersionNamed(const std::string& name) {
  for (AttitudeDispersion d : {AttitudeDispersion::Nominal, AttitudeDispersion::Uniform, AttitudeDispersion::Gaussian})
    if (name == toString(d)) return d;
  return AttitudeDispersion::Nominal;  // unreachable: the schema's choices are toString's names
}

}  // namespace

DispersionSpec readMonteCarlo(const Section& m) {
  DispersionSpec d;
  d.initial_attitude = dispersionNamed(m.choice("initial_attitude"));
  d.desired_attitude = dispersionNamed(m.choice("desired_attitude"));
  d.sigma_deg = m.number("sigma_deg");
  d.min_initial_margin_deg = m.number("min_initial_margin_deg");
  d.tr_margin = m.number("tr_margin");
  d.omega_sigma = m.number("omega_sigma");
  d.inertia_percent = m.number("inertia_percent");
  d.inertia_axis_deg = m.number("inertia_axis_deg");
  d.disturbance_scale = m.number("disturbance_scale");
  d.disturbance_phase_deg = m.number("disturbance_phase_deg");
  d.desired_rate_max = m.number("desired_rate_max");
  d.epoch_spread_s = m.number("epoch_spread_s");
  return d;
}

}  // namespace keepout::detail
