#pragma once
// `[actuator] type = "wheels"` (docs/actuators.md): the reaction wheels
// between the command and the body. At a control instant the command is
// allocated to the motors (allocateWheels), quantised per motor and passed
// through their limits; the net wheel torques a = u + f (friction f) are
// held over the period, and the wheels' momentum h advances by h a over
// each RK4 step, exactly. The body receives -G a - omega x G h (W1). The
// wheel metrics (the peak speed and the drift of the system momentum H_N
// over every RK4 step) are kept here too, since only the wheels know them.

#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/simulation/actuator.hpp"

namespace keepout::sim {

class WheelActuator final : public Actuator {
 public:
  /// The problem must outlive it. Domain: p.wheels set.
  explicit WheelActuator(const Problem& p);

  void reset() override;
  ActuatorOutput step(const ActuatorInput& in) override;
  StoredMomentum stored() const override { return stored_; }
  StoredMomentum advance(double dt, const RigidState& x) override {
    h_ += dt * a_;  // exact: a is held over the period
    stored_.h_B = w_.storedMomentumB(h_);
    observe(x);
    return stored_;
  }
  bool finite() const override { return allCoeffsFinite(h_); }
  void record(const RigidState& x, TrajectorySample& s) const override;
  void finish(RunSummary& sum) const override;

 private:
  /// H_N = R (J omega + G h), the system's angular momentum [N*m*s].
  Vec3 momentumN(const RigidState& x) const { return x.R_NB * (J_B_ * x.omega_BN_B + w_.storedMomentumB(h_)); }
  void observe(const RigidState& x);

  const Problem& p_;
  const WheelArray& w_;
  Mat3 J_B_;                   // the body's inertia J of (W1) [kg*m^2]
  double T_;                   // control period [s]
  WheelVec h_;                 // absolute axial momenta [N*m*s]
  WheelVec a_;                 // held net axial torques [N*m]
  StoredMomentum stored_;      // G h and G a
  Vec3 H_N0_ = Vec3::Zero();   // H_N at t = 0 [N*m*s]
  double max_speed_ = 0.0;     // [rad/s]
  double max_drift_ = 0.0;     // [N*m*s]
};

}  // namespace keepout::sim
