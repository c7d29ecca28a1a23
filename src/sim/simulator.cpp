#include "keepout/simulation/simulator.hpp"

#include <algorithm>
#include <chrono>

#include "delay_line.hpp"
#include "disturbance_source.hpp"
#include "keepout/simulation/environment.hpp"
#include "law_stage.hpp"
#include "library_actuator.hpp"
#include "plant.hpp"
#include "reference_source.hpp"
#include "run_metrics.hpp"
#include "state_estimator.hpp"

namespace keepout {

// The loop over the components (docs/architecture.md, "The simulator's
// components"). At each control instant t: the environment at t; the state
// the law reads; the law and the filter; the command through the delay
// line into the actuator; the record. Then the period's RK4 substeps, with
// the torque held (zero-order hold), each followed by the environment, the
// margins, the gyro and the actuator's own state at its end.
SimulationResult simulate(const Problem& sc, const SimulationOptions& opt) {
  using namespace sim;
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult res;
  Environment env(sc);
  Plant plant(sc);
  DisturbanceSource dist(sc);
  StateEstimator est(sc);
  const ReferenceSource reference(sc);
  LawStage law(sc, est, reference);
  DelayLine delay(sc);
  ActuatorStage act(sc, opt);
  RunMetrics metrics(sc, opt, res, env, est, act.get(), dist);
  metrics.observe(0.0, plant.state());

  const long n_steps = sc.sim.steps();
  const double T = sc.sim.control_period;
  const double h = plant.substepLength();
  const long progress_every = std::max(1L, n_steps / 100);
  StoredMomentum stored = act.stored();  // the actuator's, at t and then at each RK4 step's start
  long k = 0;
  for (;; ++k) {
    const double t = static_cast<double>(k) * T;
    const AttitudeReference ref = reference(t);
    env.step(t);
    const LawStep u = law.step(est.step(k, plant.state()), ref, env.cones(), t, stored);
    const ActuatorOutput a = act.step({delay.step(k, u.f.tau_B), plant.state(), delay.quantiser()});
    if (metrics.step({k, t, plant.state(), ref, u, a})) break;
    stored = a.stored;
    // The period's last RK4 step ends at the next control instant: the
    // environment is evaluated there, at t_(k+1) as the next step forms it,
    // so that instant does not evaluate it again (t + T is t_(k+1) to an
    // ulp, a different double in about 30 % of the periods).
    const double t_next = static_cast<double>(k + 1) * T;
    for (int j = 0; j < sc.sim.substeps; ++j) {
      const double ts = t + j * h;
      plant.step(ts, a.tau_hold_B, stored, dist, law);
      env.step(j + 1 == sc.sim.substeps ? t_next : ts + h);
      metrics.observe(ts + h, plant.state());
      est.substep(j, plant.state());
      stored = act.advance(h, plant.state());
    }
    law.endPeriod();
    if (!plant.finite() || !law.finite() || !act.finite()) {
      metrics.diverged(t, T, h);
      ++k;
      break;
    }
    if (opt.progress && k % progress_every == 0) opt.progress(static_cast<double>(k) / n_steps);
  }
  metrics.finish(k);
  if (opt.progress) opt.progress(1.0);
  res.summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace keepout
