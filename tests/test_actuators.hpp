#pragma once
// A test-only actuator, to prove that a new actuator is one class
// (docs/architecture.md, "Where a new part goes"): a torque source whose
// output slews at most rate [N*m/s] per axis. At each control instant the
// torque moves from the last one toward the quantised command by at most
// rate * T per axis, and is held over the period; it starts at zero torque.
// It keeps no momentum inside the body. Runs through
// SimulationOptions::make_actuator (tests/test_actuator.cpp) and allocates
// nothing in the loop (tests/test_law_contract.cpp).

#include <algorithm>
#include <cmath>

#include "keepout/simulation/actuator.hpp"

namespace kt {

class SlewLimitedActuator final : public keepout::Actuator {
 public:
  SlewLimitedActuator(const keepout::Problem& p, double rate) : max_step_(rate * p.sim.control_period) {}

  void reset() override { tau_B_ = keepout::Vec3::Zero(); }

  keepout::ActuatorOutput step(const keepout::ActuatorInput& in) override {
    const keepout::Vec3 want_B = in.quantise(in.tau_cmd_B);
    keepout::ActuatorOutput out;
    for (int i = 0; i < 3; ++i) {
      const double d = want_B[i] - tau_B_[i];
      if (std::abs(d) <= max_step_) {
        tau_B_[i] = want_B[i];
      } else {
        tau_B_[i] += std::clamp(d, -max_step_, max_step_);
        out.clipped = true;
      }
    }
    out.tau_B = out.tau_hold_B = tau_B_;
    return out;
  }

 private:
  double max_step_;                             // rate * T [N*m]
  keepout::Vec3 tau_B_ = keepout::Vec3::Zero();  // the torque held now [N*m]
};

}  // namespace kt
