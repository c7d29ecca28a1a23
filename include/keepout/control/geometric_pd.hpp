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

template <typename T>
struct GeometricPdConfigT {
  Mat3T<T> inertia_B = Mat3T<T>::Identity();  // J, the controller's model [kg*m^2]
  T kR = T(4);                        // attitude gain [N*m]
  T kW = T(80);                       // rate gain [N*m*s/rad]

  template <typename U>
  GeometricPdConfigT<U> cast() const {
    return {inertia_B.template cast<U>(), static_cast<U>(kR), static_cast<U>(kW)};
  }
};
using GeometricPdConfig = GeometricPdConfigT<double>;

/// The law in scalar T, without virtual dispatch (docs/precision.md).
template <typename T>
class GeometricPdLaw {
 public:
  explicit GeometricPdLaw(const GeometricPdConfigT<T>& config) : config_(config) {}

  void reset() {}
  /// It ignores the cones: any set and time are accepted, and nothing changes.
  Status setCones(const ConeSetT<T>& /*cones_N*/, T /*t*/) { return Status::success(); }
  ControlOutputT<T> update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) const;
  const char* name() const { return "geometric-pd"; }
  const GeometricPdConfigT<T>& config() const { return config_; }

 private:
  GeometricPdConfigT<T> config_;
};
extern template class GeometricPdLaw<double>;
extern template class GeometricPdLaw<float>;

class GeometricPdController final : public AttitudeController {
 public:
  explicit GeometricPdController(const GeometricPdConfig& config) : law_(config) {}

  void reset() override {}
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override {
    return law_.update(x, ref, t);
  }
  const char* name() const override { return law_.name(); }
  Status setCones(const ConeSet& cones_N, double t) override { return law_.setCones(cones_N, t); }
  const GeometricPdConfig& config() const { return law_.config(); }

 private:
  GeometricPdLaw<double> law_;
};

}  // namespace keepout
