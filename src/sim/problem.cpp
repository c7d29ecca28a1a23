#include "keepout/simulation/problem.hpp"

#include <cmath>

namespace keepout {

long SimulationSettings::steps() const { return std::lround(duration / control_period); }

void resolveAutoLambda(Problem& p) { resolveAutoLambda(p.controller, p.cones, p.initial, p.referenceAt(0.0)); }

BrakingEnvelope brakingEnvelope(const Problem& p) {
  BrakingEnvelope env;
  if (p.actuator.enabled) env.max_torque_B = p.actuator.max_torque;
  env.disturbance_bound = p.disturbance_bound;
  if (p.wheels) {
    // The wheels' reaction torque -G u, in the cube they always deliver;
    // their friction counts as disturbance (docs/safety.md, "With wheels").
    env.max_torque_B = Vec3::Constant(wheelTorqueCube(*p.wheels));
    env.disturbance_bound += wheelFrictionBound(*p.wheels);
    env.stored_momentum = true;
  }
  return env;
}

bool viableStart(const Problem& p) {
  const BrakingEnvelope env = brakingEnvelope(p);
  return directionalBarrier(p.cones, p.inertia_B, env, BrakeDrift::make(p.inertia_B, env), p.safety.buffer_rad,
                            p.initial) >= 0.0;
}

}  // namespace keepout
