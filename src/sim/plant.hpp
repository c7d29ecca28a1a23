#pragma once
// The plant: the rigid body (W1 with the actuator's stored momentum) and its
// RK4 substeps on SO(3) x R^3 (simulation/rk4.hpp), with the law's internal
// state z (kulumani-lee's delta_hat) integrated by the same stages when it
// has one. The step is a template, defined here, so that the stage rates
// stay inlined into the loop (docs/performance.md).
//
// Lifecycle: construction from the Problem leaves it at the initial state;
// reset() returns there; step() takes one RK4 substep. Allocation-free.

#include "disturbance_source.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/simulation/problem.hpp"
#include "keepout/simulation/rk4.hpp"

namespace keepout::sim {

class Plant {
 public:
  /// The problem must outlive it.
  explicit Plant(const Problem& p)
      : p_(p), body_(RigidBody::fromInertia(p.inertia_B)), h_(p.sim.control_period / p.sim.substeps) {
    reset();
  }

  void reset() { x_ = RigidState{p_.initial.R_NB, p_.initial.omega_BN_B}; }

  /// The true state.
  const RigidState& state() const { return x_; }
  /// The RK4 step h = control_period / substeps [s].
  double substepLength() const { return h_; }

  /// One RK4 step from ts [s] with the actuator's tau_hold_B [N*m] and
  /// stored momentum held, and the disturbance's stage torques. When the
  /// law has an internal state (law.integrated() non-null), it advances by
  /// the same stages at law.rate()(R_NB, omega_B, z, t) -> dz/dt.
  /// Domain: as rk4Step.
  template <class Law>
  void step(double ts, const Vec3& tau_hold_B, const StoredMomentum& stored, DisturbanceSource& d, Law& law) {
    const StageTorques td = d.step(ts);
    if (Vec3* z = law.integrated())
      x_ = rk4StepAugmented(body_, x_, tau_hold_B, d.model(), td, ts, h_, *z, law.rate(), stored, d.gravityStages());
    else
      x_ = rk4Step(body_, x_, tau_hold_B, d.model(), td, ts, h_, stored, d.gravityStages());
  }

  /// Whether the state is finite (a step too long for the dynamics diverges).
  bool finite() const { return allCoeffsFinite(x_.R_NB, x_.omega_BN_B); }

 private:
  const Problem& p_;
  RigidBody body_;
  double h_;  // [s]
  RigidState x_;
};

}  // namespace keepout::sim
