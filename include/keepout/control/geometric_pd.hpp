#pragma once
// The unconstrained geometric PD tracking law of T. Lee, "Exponential
// stability of an attitude tracking control system on SO(3) for large-angle
// rotational maneuvers", ACC 2012 (with R = R_NB, body to inertial):
//
//   R_e = R_d^T R,  e_R = 1/2 (R_e - R_e^T)^vee,  e_W = Omega - R_e^T Omega_d
//   u   = -kR e_R - kW e_W + Omega x J Omega - J (Omega^ R_e^T Omega_d - R_e^T Omega_dot_d)
//
// giving J de_W/dt = -kR e_R - kW e_W + tau_d. Its potential is
// Psi = A = 1/2 tr[I - R_e] = 1 - cos(theta) (dA = e_R . d), reported as
// psi and psi_x. It ignores the cones; the simulator still measures them.
// S is reported as zero (the law has no sliding variable).
//
// Domain: all of SO(3) (e_R vanishes at the antipodal rotations, where the
// law gives no attitude torque); only non-finite inputs are rejected.

#include "keepout/control/controller.hpp"

namespace keepout {

struct GeometricPdConfig {
  Mat3 inertia_B = Mat3::Identity();  // J, the controller's model [kg*m^2]
  double kR = 4.0;                    // attitude gain [N*m]
  double kW = 80.0;                   // rate gain [N*m*s/rad]
};

class GeometricPdController final : public AttitudeController {
 public:
  explicit GeometricPdController(const GeometricPdConfig& config) : config_(config) {}

  void reset() override {}
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override;
  const char* name() const override { return "geometric-pd"; }
  const GeometricPdConfig& config() const { return config_; }

 private:
  GeometricPdConfig config_;
};

}  // namespace keepout
