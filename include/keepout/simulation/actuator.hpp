#pragma once
// The simulator's actuator (docs/actuators.md; docs/architecture.md, "The
// simulator's components"): it turns the command that reaches it at a
// control instant into the torque the body receives over the period. The
// library builds two, the ideal box and the reaction wheels (makeActuator);
// a caller may bring its own through SimulationOptions::make_actuator. A new
// one is one class that implements Actuator and one line in makeActuator
// (src/sim/actuator.cpp).
//
// Lifecycle, as the laws': construction from the Problem leaves it at the
// run's start; reset() returns there; step() at each control instant,
// advance() after each RK4 substep. Nothing here may allocate after
// construction: the step loop allocates nothing (tests/test_law_contract.cpp).

#include <functional>
#include <memory>

#include "keepout/simulation/problem.hpp"
#include "keepout/simulation/rk4.hpp"

namespace keepout {

struct TrajectorySample;  // simulation/simulator.hpp
struct RunSummary;

/// The command's resolution (`[timing] torque_quantum_Nm`, E10): each
/// component to the nearest multiple of quantum [N*m], none when 0. The
/// delay line holds it; an actuator applies it where its hardware takes
/// the command (the box per body axis, the wheels per motor). V: a fixed
/// or bounded Eigen vector (Vec3, WheelVec).
struct TorqueQuantiser {
  double quantum = 0.0;  // [N*m]

  template <class V>
  V operator()(const V& v) const {
    return quantum > 0.0 ? V((v.array() / quantum).round() * quantum) : v;
  }
};

/// What an actuator receives at a control instant.
struct ActuatorInput {
  const Vec3& tau_cmd_B;             // the command that reaches it now (after the delay line) [N*m]
  const RigidState& x;               // the true state at the instant
  const TorqueQuantiser& quantise;   // the command's resolution
};

/// What the body receives from it over the period [t, t + T).
struct ActuatorOutput {
  Vec3 tau_B = Vec3::Zero();       // the torque on the body at t [N*m]: the trajectory's tau, the run's peak and effort
  Vec3 tau_hold_B = Vec3::Zero();  // the part held over the period, the RK4 steps' tau_B [N*m]; with stored
                                   // momentum the body also feels -omega x h_B, which the steps add
  StoredMomentum stored;           // the momentum kept inside the body at t and its rate (inactive: none)
  bool clipped = false;            // a limit changed the command (summary: saturated_steps)
  bool torque_limited = false;     // a torque or power limit bound (wheel_torque_saturated_steps)
  bool speed_limited = false;      // a speed limit bound, the momentum saturated (wheel_speed_saturated_steps)
};

class Actuator {
 public:
  virtual ~Actuator() = default;
  /// Back to the run's start: the problem's initial state.
  virtual void reset() = 0;
  /// At a control instant: the command in, what the body receives over
  /// the period out. Domain: finite input.
  virtual ActuatorOutput step(const ActuatorInput& in) = 0;
  /// The momentum kept inside the body now and its rate: at the run's
  /// start, then as step() and advance() return it (the safety filter
  /// shapes the reaction torque of such an actuator, docs/safety.md S8);
  /// inactive for an actuator that keeps none.
  virtual StoredMomentum stored() const { return {}; }
  /// After each RK4 substep of dt [s], which ended at the true state x:
  /// its own state advanced to the substep's end; returns stored() there.
  /// An actuator that keeps momentum overrides both.
  virtual StoredMomentum advance(double /*dt*/, const RigidState& /*x*/) { return {}; }
  /// Whether its own state is finite (a diverged integration stops the run).
  virtual bool finite() const { return true; }
  /// Its columns of the sample at the true state x (wheels: their speeds
  /// and torques, and the system momentum H_N).
  virtual void record(const RigidState& /*x*/, TrajectorySample& /*s*/) const {}
  /// Its figures of the run's summary (wheels: the peak speed, the drift of H_N).
  virtual void finish(RunSummary& /*sum*/) const {}
};

/// The actuator the problem names: reaction wheels with p.wheels, else the
/// ideal box (p.actuator; it passes the command through when disabled).
/// Domain: a validated problem.
std::unique_ptr<Actuator> makeActuator(const Problem& p);

/// How SimulationOptions builds a run's actuator instead of makeActuator.
using ActuatorFactory = std::function<std::unique_ptr<Actuator>(const Problem&)>;

}  // namespace keepout
