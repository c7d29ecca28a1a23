#pragma once
// The disturbance torque on the plant (dynamics/disturbance.hpp): its time
// model at each RK4 step's stage times, through a DisturbanceSampler (one
// sincos per 64 steps), and its attitude-dependent part (the gravity
// gradient), which the steps evaluate at their stage attitudes. With an
// orbit ([orbit], docs/sky.md) the gravity gradient's nadir and n^2 are the
// orbit's own at each stage time, r(t) evaluated analytically there
// (GravityStages): not the circular model, and not held from the control
// instant.
//
// Lifecycle: construction from the Problem leaves it at t = 0; reset()
// returns there; step(ts) gives one RK4 step's stage torques, the steps
// taken in order. Allocation-free.

#include <limits>
#include <optional>

#include "keepout/dynamics/disturbance.hpp"
#include "keepout/simulation/problem.hpp"
#include "keepout/sky/constants.hpp"

namespace keepout::sim {

class DisturbanceSource {
 public:
  explicit DisturbanceSource(const Problem& p)
      : model_(massDistribution(p)), h_(p.sim.control_period / p.sim.substeps), sampler_(model_, h_) {
    if (model_.gravity_gradient && p.sky && p.sky->orbit()) orbit_ = *p.sky->orbit();
    reset();
  }

  void reset() {
    sampler_ = DisturbanceSampler(model_, h_);
    end_t_ = std::numeric_limits<double>::quiet_NaN();
  }

  /// The time model's torques at ts, ts + h/2 and ts + h [N*m], for the
  /// RK4 step from ts [s]; the steps in order, one call each. With an
  /// orbit it also sets gravityStages() to the orbit at those three times.
  StageTorques step(double ts) {
    if (orbit_) orbitStages(ts);
    return sampler_.next(ts);
  }

  /// The last step's gravity stages from the orbit; null without an orbit
  /// (the gravity gradient's circular model, G1, or none).
  const GravityStages* gravityStages() const { return orbit_ ? &stages_ : nullptr; }

  /// The whole model, the gravity gradient's inertia set (the RK4 steps'
  /// attitude-dependent part).
  const Disturbance& model() const { return model_; }

  /// The whole torque at t and attitude R_NB [N*m] (a sample's tau_d);
  /// with an orbit, its gravity gradient at r(t).
  Vec3 at(double t, const Mat3& R_NB) const {
    if (!orbit_) return model_.at(t, R_NB);
    Vec3 nadir_N;
    double n2 = 0.0;
    orbitAt(t, nadir_N, n2);
    return model_.at(t) + model_.gravity_gradient->torqueB(nadir_N, n2, R_NB);
  }

 private:
  // The gravity gradient acts on the whole mass distribution: the wheels locked.
  static Disturbance massDistribution(const Problem& p) {
    Disturbance d = p.disturbance;
    if (d.gravity_gradient)
      d.gravity_gradient->inertia_B = p.inertia_B + (p.wheels ? p.wheels->spinInertiaB() : Mat3::Zero());
    return d;
  }

  // The nadir -r/|r| and n^2 = mu/|r|^3 of the orbit at t.
  void orbitAt(double t, Vec3& nadir_N, double& n2) const {
    const Vec3 r = orbit_->at(t).r_N_km;  // [km]
    const double d = r.norm();
    nadir_N = -r / d;
    n2 = sky::kMuEarth / (d * d * d);
  }

  // The stages of the step from ts: t, t + h/2, t + h. A step that starts
  // where the last one ended (the same double) takes its end stage.
  void orbitStages(double ts) {
    if (ts == end_t_) {
      stages_.nadir_N[0] = stages_.nadir_N[2];
      stages_.n2[0] = stages_.n2[2];
    } else {
      orbitAt(ts, stages_.nadir_N[0], stages_.n2[0]);
    }
    orbitAt(ts + 0.5 * h_, stages_.nadir_N[1], stages_.n2[1]);
    end_t_ = ts + h_;
    orbitAt(end_t_, stages_.nadir_N[2], stages_.n2[2]);
  }

  Disturbance model_;
  double h_;  // the RK4 step [s]
  DisturbanceSampler sampler_;
  std::optional<sky::Orbit> orbit_;  // the problem's orbit, when the gravity gradient takes it
  GravityStages stages_;             // the last step's, from the orbit
  double end_t_;                     // the last step's end time [s]; NaN before the first
};

}  // namespace keepout::sim
