#include "wheel_actuator.hpp"

#include <algorithm>
#include <numbers>

#include "keepout/simulation/simulator.hpp"

namespace keepout::sim {

WheelActuator::WheelActuator(const Problem& p)
    : p_(p), w_(*p.wheels), J_B_(p.inertia_B), T_(p.sim.control_period) {
  reset();
}

void WheelActuator::reset() {
  const RigidState x0{p_.initial.R_NB, p_.initial.omega_BN_B};
  h_ = w_.momentum(w_.initialSpeed(), x0.omega_BN_B);
  a_ = WheelVec::Zero(w_.size());
  stored_ = StoredMomentum{w_.storedMomentumB(h_), Vec3::Zero(), true};
  H_N0_ = momentumN(x0);
  max_speed_ = max_drift_ = 0.0;
  observe(x0);
}

ActuatorOutput WheelActuator::step(const ActuatorInput& in) {
  const Vec3& omega_B = in.x.omega_BN_B;
  const WheelVec Om = w_.speed(h_, omega_B);
  const WheelVec fr = w_.friction(Om, T_);
  const WheelCommand cmd = allocateWheels(w_, in.tau_cmd_B, omega_B, h_, Om, fr, T_);
  WheelLimitFlags lim;
  a_ = w_.limit(in.quantise(cmd.u), Om, fr, T_, &lim) + fr;
  ActuatorOutput out;
  out.torque_limited = cmd.flags.torque || lim.torque;
  out.speed_limited = cmd.flags.speed || lim.speed;
  out.clipped = out.torque_limited || out.speed_limited;
  out.tau_hold_B = -(w_.axes() * a_);
  out.tau_B = out.tau_hold_B - omega_B.cross(stored_.h_B);  // tau_w of (W1) at t
  stored_.rate_B = w_.axes() * a_;
  out.stored = stored_;
  return out;
}

void WheelActuator::observe(const RigidState& x) {
  max_speed_ = std::max(max_speed_, w_.speed(h_, x.omega_BN_B).cwiseAbs().maxCoeff());
  max_drift_ = std::max(max_drift_, (momentumN(x) - H_N0_).norm());
}

void WheelActuator::record(const RigidState& x, TrajectorySample& s) const {
  const WheelVec Om = w_.speed(h_, x.omega_BN_B);
  for (int i = 0; i < w_.size(); ++i) {
    s.wheel_speed[static_cast<std::size_t>(i)] = Om[i];
    s.wheel_torque[static_cast<std::size_t>(i)] = a_[i];
  }
  s.H_N = momentumN(x);
}

void WheelActuator::finish(RunSummary& sum) const {
  sum.max_wheel_speed_rpm = max_speed_ * 30.0 / std::numbers::pi;
  sum.momentum_drift_Nms = max_drift_;
}

}  // namespace keepout::sim
