#pragma once
// The commands in flight and their resolution (docs/sensing.md, E10,
// `[timing]`): the command applied at step k was computed at step
// k - delay_steps, zero torque before the first arrives; the quantiser is
// the actuator's command step, which the actuator applies where its
// hardware takes the command (simulation/actuator.hpp).
//
// Lifecycle: construction from the Problem leaves it empty (zero torques in
// flight); reset() returns there; step() at each control instant.
// Allocation-free.

#include <array>

#include "keepout/limits.hpp"
#include "keepout/simulation/actuator.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout::sim {

class DelayLine {
 public:
  explicit DelayLine(const Problem& p) : delay_(p.sensing.delay_steps), quantise_{p.sensing.torque_quantum} {
    reset();
  }

  void reset() { in_flight_.fill(Vec3::Zero()); }

  /// At control step k: cmd_B [N*m], computed now, goes in; the command
  /// that reaches the actuator now comes out. Domain: k = 0, 1, ... in order.
  Vec3 step(long k, const Vec3& cmd_B) {
    if (delay_ == 0) return cmd_B;
    in_flight_[static_cast<std::size_t>(k % (delay_ + 1))] = cmd_B;
    return in_flight_[static_cast<std::size_t>((k + 1) % (delay_ + 1))];
  }

  const TorqueQuantiser& quantiser() const { return quantise_; }

 private:
  int delay_;  // [control steps]
  TorqueQuantiser quantise_;
  std::array<Vec3, limits::kMaxDelaySteps + 1> in_flight_;
};

}  // namespace keepout::sim
