#pragma once
// The controller lifecycle shared by every law: a config struct, reset(),
// and update(state, reference, t) returning the torque and diagnostics.

#include <cmath>

#include "keepout/geometry/so3.hpp"
#include "keepout/potential/potential.hpp"

namespace keepout {

struct AttitudeState {
  Mat3 R_NB = Mat3::Identity();      // body -> inertial [-]
  Vec3 omega_BN_B = Vec3::Zero();    // body rate w.r.t. inertial, body frame [rad/s]
};

struct AttitudeReference {
  Mat3 R_ND = Mat3::Identity();          // desired -> inertial [-]
  Vec3 omega_DN_D = Vec3::Zero();        // omega_d, desired frame [rad/s]
  Vec3 omega_dot_DN_D = Vec3::Zero();    // d(omega_d)/dt, desired frame [rad/s^2]
};

/// Every input of an update is finite: the state, the reference and the time.
/// A law returns DomainStatus::NonFinite and zero torque otherwise.
inline bool finiteInputs(const AttitudeState& x, const AttitudeReference& ref, double t) {
  return x.R_NB.allFinite() && x.omega_BN_B.allFinite() && ref.R_ND.allFinite() && ref.omega_DN_D.allFinite() &&
         ref.omega_dot_DN_D.allFinite() && std::isfinite(t);
}

struct ControlDiagnostics {
  DomainStatus status = DomainStatus::Ok;
  int cone = -1;               // offending (or closest) cone, -1 if none
  double tr_Re = 3.0;          // tr R_e [-]
  double psi = 0.0;            // Psi of the law that ran [-]
  double psi_x = 0.0;          // attractive part [-]
  double psi_y = 0.0;          // barrier sum [-]
  double rho = 0.0;            // barrier radius on |S| [rad/s]
  double rho_dot = 0.0;        // d rho / dt along the flow [rad/s^2]
  double gamma = 0.0;          // switching gain [N*m]
  double h = 0.0;              // Psi_max - Psi [-]
  Vec3 e_r = Vec3::Zero();     // attitude error vector [-]
  Vec3 e_w = Vec3::Zero();     // rate error, body frame [rad/s]
  Vec3 S = Vec3::Zero();       // sliding variable [rad/s]
  Vec3 e_r_dot = Vec3::Zero(); // J e_w [1/s]
};

struct ControlOutput {
  Vec3 tau_B = Vec3::Zero();   // commanded torque, body frame [N*m]; zero unless diag.status == Ok
  ControlDiagnostics diag;
};

class AttitudeController {
 public:
  virtual ~AttitudeController() = default;
  /// Clears any internal state (caches, estimates) to the initial condition.
  virtual void reset() = 0;
  /// Torque at time t [s]. Never NaN: a state outside the law's domain
  /// returns tau_B = 0 and diag.status != Ok; a non-finite state, reference
  /// or t gives DomainStatus::NonFinite.
  virtual ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) = 0;
  virtual const char* name() const = 0;

  // Optional continuous internal state z (a 3-vector, e.g. an adaptive
  // disturbance estimate) that is part of the simulated state: the simulator
  // integrates dz/dt = internalStateRate(...) together with (R, omega) by
  // the same RK4 step (rk4StepAugmented), evaluating the rate at every stage
  // state and time, and writes z back with setInternalState() before the
  // next update(). update() uses the z held at the control instant.
  virtual bool hasInternalState() const { return false; }
  virtual Vec3 internalState() const { return Vec3::Zero(); }
  virtual void setInternalState(const Vec3& /*z*/) {}
  /// dz/dt at (x, z, ref, t). Never NaN: zero outside the law's domain.
  virtual Vec3 internalStateRate(const AttitudeState& /*x*/, const Vec3& /*z*/, const AttitudeReference& /*ref*/,
                                 double /*t*/) const {
    return Vec3::Zero();
  }
};

}  // namespace keepout
