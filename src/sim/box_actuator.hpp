#pragma once
// `[actuator] type = "ideal"` (dynamics/actuator.hpp): the command,
// quantised per body axis, clipped to the optional per-axis box, applied at
// once and held over the period. It keeps no state.

#include "keepout/dynamics/actuator.hpp"
#include "keepout/simulation/actuator.hpp"

namespace keepout::sim {

class BoxActuator final : public Actuator {
 public:
  explicit BoxActuator(const Problem& p) : limits_(p.actuator) {}

  void reset() override {}
  ActuatorOutput step(const ActuatorInput& in) override {
    ActuatorOutput out;
    out.tau_B = saturate(in.quantise(in.tau_cmd_B), limits_, out.clipped);
    out.tau_hold_B = out.tau_B;
    return out;
  }

 private:
  ActuatorLimits limits_;
};

}  // namespace keepout::sim
