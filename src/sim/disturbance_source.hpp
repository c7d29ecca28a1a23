#pragma once
// The disturbance torque on the plant (dynamics/disturbance.hpp): its time
// model at each RK4 step's stage times, through a DisturbanceSampler (one
// sincos per 64 steps), and its attitude-dependent part (the gravity
// gradient), which the steps evaluate at their stage attitudes. The sky's
// orbit will feed the gravity gradient's nadir here.
//
// Lifecycle: construction from the Problem leaves it at t = 0; reset()
// returns there; step(ts) gives one RK4 step's stage torques, the steps
// taken in order. Allocation-free.

#include "keepout/dynamics/disturbance.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout::sim {

class DisturbanceSource {
 public:
  explicit DisturbanceSource(const Problem& p)
      : model_(massDistribution(p)), h_(p.sim.control_period / p.sim.substeps), sampler_(model_, h_) {
    reset();
  }

  void reset() { sampler_ = DisturbanceSampler(model_, h_); }

  /// The time model's torques at ts, ts + h/2 and ts + h [N*m], for the
  /// RK4 step from ts [s]; the steps in order, one call each.
  StageTorques step(double ts) { return sampler_.next(ts); }

  /// The whole model, the gravity gradient's inertia set (the RK4 steps'
  /// attitude-dependent part).
  const Disturbance& model() const { return model_; }

  /// The whole torque at t and attitude R_NB [N*m] (a sample's tau_d).
  Vec3 at(double t, const Mat3& R_NB) const { return model_.at(t, R_NB); }

 private:
  // The gravity gradient acts on the whole mass distribution: the wheels locked.
  static Disturbance massDistribution(const Problem& p) {
    Disturbance d = p.disturbance;
    if (d.gravity_gradient)
      d.gravity_gradient->inertia_B = p.inertia_B + (p.wheels ? p.wheels->spinInertiaB() : Mat3::Zero());
    return d;
  }

  Disturbance model_;
  double h_;  // the RK4 step [s]
  DisturbanceSampler sampler_;
};

}  // namespace keepout::sim
