#pragma once
// Rigid-body rotational dynamics: Euler's equations with a full inertia
// matrix (products of inertia allowed) and dR/dt = R omega^.
//   I domega/dt = -omega x (I omega + h_w) + tau + tau_d
// h_w is momentum stored inside the body (the reaction wheels' G h, (W1));
// zero for a rigid spacecraft.

#include <Eigen/Cholesky>
#include <stdexcept>

#include "keepout/platform.hpp"
#include "keepout/geometry/so3.hpp"

namespace keepout {

class RigidBody {
 public:
  /// Domain: inertia_B symmetric positive-definite (checked: throws
  /// std::invalid_argument otherwise). [kg*m^2], body frame.
  static RigidBody fromInertia(const Mat3& inertia_B) {
    Eigen::LLT<Mat3> llt(inertia_B);
    if (llt.info() != Eigen::Success || !inertia_B.isApprox(inertia_B.transpose()))
      throw std::invalid_argument("inertia must be symmetric positive-definite");
    RigidBody b;
    b.I_B_ = inertia_B;
    b.I_inv_B_ = llt.solve(Mat3::Identity());
    // A principal-axes inertia (every product of inertia zero, the usual
    // case) takes the diagonal path: the solve leaves the inverse's
    // off-diagonal entries exactly zero, so both paths give the same bits
    // for finite inputs, and the diagonal one is three products instead of
    // nine per matrix (docs/performance.md).
    b.diagonal_ = inertia_B.isDiagonal(0.0);
    b.I_diag_ = inertia_B.diagonal();
    b.I_inv_diag_ = b.I_inv_B_.diagonal();
    const Vec3& d = b.I_diag_;
    b.euler_k_ = Vec3((d.y() - d.z()) / d.x(), (d.z() - d.x()) / d.y(), (d.x() - d.y()) / d.z());
    return b;
  }

  const Mat3& inertia() const { return I_B_; }          // [kg*m^2]
  const Mat3& inertiaInverse() const { return I_inv_B_; }  // [1/(kg*m^2)]

  /// domega/dt [rad/s^2] for total external torque tau_B [N*m]. Domain: finite inputs.
  /// In principal axes it is Euler's form, domega_x/dt = tau_x/I_x +
  /// (I_y - I_z)/I_x omega_y omega_z and its cyclic turns: six products where
  /// the cross product took twelve operations, and three fewer on each RK4
  /// stage's chain. It agrees with the full products to their rounding
  /// (tests/test_dynamics.cpp), and an axisymmetric body's k is exactly zero.
  /// Both forms are always inlined: out of line, each RK4 stage passed its
  /// rate and result through memory, on the chain to the next state.
  KEEPOUT_ALWAYS_INLINE Vec3 angularAcceleration(const Vec3& omega_B, const Vec3& tau_B) const {
    if (diagonal_) {
      const Vec3& w = omega_B;
      return I_inv_diag_.cwiseProduct(tau_B) + euler_k_.cwiseProduct(Vec3(w.y() * w.z(), w.z() * w.x(), w.x() * w.y()));
    }
    return I_inv_B_ * (tau_B - omega_B.cross(I_B_ * omega_B));
  }
  /// The same with stored momentum h_w_B [N*m*s] (reaction wheels, (W1)).
  KEEPOUT_ALWAYS_INLINE Vec3 angularAcceleration(const Vec3& omega_B, const Vec3& tau_B, const Vec3& h_w_B) const {
    if (diagonal_)
      return I_inv_diag_.cwiseProduct(tau_B - omega_B.cross(Vec3(I_diag_.cwiseProduct(omega_B) + h_w_B)));
    return I_inv_B_ * (tau_B - omega_B.cross(I_B_ * omega_B + h_w_B));
  }

  /// Angular momentum in the inertial frame, R I omega [N*m*s].
  Vec3 momentumInertial(const Mat3& R_NB, const Vec3& omega_B) const { return R_NB * (I_B_ * omega_B); }
  /// Rotational kinetic energy, omega^T I omega / 2 [J].
  double energy(const Vec3& omega_B) const { return 0.5 * omega_B.dot(I_B_ * omega_B); }

 private:
  Mat3 I_B_ = Mat3::Identity();
  Mat3 I_inv_B_ = Mat3::Identity();
  bool diagonal_ = true;              // I_B_ is diagonal (principal axes)
  Vec3 I_diag_ = Vec3::Ones();        // its diagonal [kg*m^2]
  Vec3 I_inv_diag_ = Vec3::Ones();    // the inverse's diagonal [1/(kg*m^2)]
  Vec3 euler_k_ = Vec3::Zero();       // ((I_y - I_z)/I_x, (I_z - I_x)/I_y, (I_x - I_y)/I_z) [-]
};

}  // namespace keepout
