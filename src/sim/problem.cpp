#include "keepout/simulation/problem.hpp"

#include "keepout/simulation/backup.hpp"
#include "keepout/simulation/checked.hpp"

#include <algorithm>
#include <cmath>

namespace keepout {

long SimulationSettings::steps() const { return std::lround(duration / control_period); }

void resolveAutoLambda(Problem& p) { checked(resolveAutoLambda(p.controller, p.cones, p.initial, p.referenceAt(0.0))); }

std::string constraintName(const Problem& p, int i) {
  const std::size_t ui = static_cast<std::size_t>(i);
  if (ui < p.cone_names.size()) return p.cone_names[ui];
  return std::string(toString(p.cones[i].kind)) + "_" + std::to_string(i + 1);
}

std::string constraintLabel(const Problem& p, int i) {
  const std::string kind = toString(p.cones[i].kind);
  const std::string name = constraintName(p, i);
  // A default name is the kind and its table's number, "keep_in_1": say it
  // as "keep_in 1", not "keep_in keep_in_1".
  const std::string number = name.substr(std::min(name.size(), kind.size() + 1));
  if (name.starts_with(kind + "_") && !number.empty() &&
      std::all_of(number.begin(), number.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
    return kind + " " + number;
  return kind + " " + name;
}

std::string sensorName(const Problem& p, int k) {
  const std::size_t uk = static_cast<std::size_t>(k);
  if (uk < p.sensor_names.size()) return p.sensor_names[uk];
  return k == 0 ? "boresight" : "sensor_" + std::to_string(k + 1);
}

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
  if (p.backup) return backupStart(p).viable;
  const BrakingEnvelope env = brakingEnvelope(p);
  return directionalBarrier(p.cones, p.inertia_B, env, BrakeDrift::make(p.inertia_B, env), p.safety.buffer_rad,
                            p.initial) >= 0.0;
}

}  // namespace keepout
