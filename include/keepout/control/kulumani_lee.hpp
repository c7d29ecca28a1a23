#pragma once
// The constrained geometric adaptive attitude controller of S. Kulumani and
// T. Lee, "Constrained geometric attitude control on SO(3)", IJCAS 2017, as
// in the authors' public code. R = R_NB maps body to inertial, r is the body
// boresight, v_i the inertial cone axes, theta_i the half-angles:
//
//   A      = 1/2 tr[G (I - R_d^T R)],   e_RA = 1/2 (G R_d^T R - R^T R_d G)^vee
//   m_i    = cos theta_i - v_i^T R r                        (> 0 outside cone i)
//   B_i    = -(1/alpha) ln(m_i / (1 + cos theta_i))         (>= 0)
//   Psi    = A (1 + sum B_i)
//   e_RBi  = (1/alpha) (r x R^T v_i) / m_i                  (= dB_i, body frame)
//   e_R    = e_RA (1 + sum B_i) + A sum e_RBi               (dPsi = e_R . d, R -> R exp(d^))
//   e_W    = Omega - R^T R_d Omega_d
//   u      = -kp e_R - kv e_W + Omega x J Omega - J (Omega^ R^T R_d Omega_d - R^T R_d Omega_dot_d)
//            - delta_hat                                    (W = I; the last term only if adaptive)
//   d delta_hat/dt = kd (e_W + c e_R)
//
// Sign convention: the plant is J dOmega/dt = u + tau_d - Omega x J Omega,
// so the closed loop carries tau_d - delta_hat and delta_hat -> +tau_d for a
// constant tau_d (the authors' code: m = W delta in the dynamics, u = ... -
// W delta_est, d delta_est/dt = kd W^T (e_W + c e_R)).
//
// delta_hat is the controller's internal state (AttitudeController::
// hasInternalState): the simulator integrates it with the plant by RK4.
// adaptive = false removes -delta_hat from u; the update law still runs and
// is recorded, as in the authors' code, so delta_hat then shows what it would
// have learned.
//
// The feed-forward term vanishes for a constant R_d (the authors' case); it
// is Lee's tracking term (ACC 2012), so that with Omega_d != 0 the error
// dynamics are J de_W/dt = -kp e_R - kv e_W + tau_d - delta_hat.
//
// Domain: every m_i > tol::kMinMargin (else InsideCone, zero torque). A and
// e_R are finite on all of SO(3) (no antipodal singularity; e_R vanishes at
// the critical points of Psi).

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"

namespace keepout {

template <typename T>
struct KulumaniLeeConfigT {
  Mat3T<T> inertia_B = Mat3T<T>::Identity();  // J, the controller's model [kg*m^2]
  Vec3T<T> G = Vec3T<T>(T(0.9), T(1.0), T(1.1));  // diagonal of G, each > 0 [-]
  T kp = T(0.4);                         // attitude gain [N*m]
  T kv = T(0.296);                       // rate gain [N*m*s/rad]
  T alpha = T(15);                       // barrier weight [-]
  T kd = T(0.5);                         // adaptation gain [N*m/rad]
  T c = T(1);                            // e_R weight in the update law [rad/s]
  bool adaptive = true;                  // feed delta_hat back

  template <typename U>
  KulumaniLeeConfigT<U> cast() const {
    return {inertia_B.template cast<U>(), G.template cast<U>(), static_cast<U>(kp), static_cast<U>(kv),
            static_cast<U>(alpha), static_cast<U>(kd), static_cast<U>(c), adaptive};
  }
};
using KulumaniLeeConfig = KulumaniLeeConfigT<double>;

/// Psi, e_R and their parts at one state.
template <typename T>
struct KulumaniLeeEvalT {
  DomainStatus status = DomainStatus::Ok;
  int worst_cone = -1;               // cone of smallest m_i, -1 without cones
  T tr_Re = T(3);                    // [-]
  T A = T(0);                        // attractive part [-]
  T B = T(0);                        // sum_i B_i (>= 0) [-]
  T psi = T(0);                      // A (1 + B) [-]
  Vec3T<T> e_RA = Vec3T<T>::Zero();  // [-]
  Vec3T<T> e_RB = Vec3T<T>::Zero();  // sum_i e_RBi [-]
  Vec3T<T> e_R = Vec3T<T>::Zero();   // [-]
};
using KulumaniLeeEval = KulumaniLeeEvalT<double>;

/// Evaluates the potential at R_NB for R_d = R_ND; cones_N in the inertial frame.
/// Domain: R_NB, R_ND in SO(3), alpha > 0, G > 0; outside the admissible set the
/// status says why and the numeric fields are not meaningful. T: float or
/// double (double unless named); the margin guard is tol::Precision<T>'s.
template <typename T = double>
KulumaniLeeEvalT<T> evaluateKulumaniLee(const std::type_identity_t<Mat3T<T>>& R_NB,
                                        const std::type_identity_t<Mat3T<T>>& R_ND,
                                        const std::type_identity_t<ConeSetT<T>>& cones_N,
                                        const std::type_identity_t<Vec3T<T>>& G, std::type_identity_t<T> alpha);

/// The law in scalar T, without virtual dispatch (docs/precision.md).
template <typename T>
class KulumaniLeeLaw {
 public:
  /// cones_N: the keep-out cones in the inertial frame, with the boresight.
  KulumaniLeeLaw(const KulumaniLeeConfigT<T>& config, const ConeSetT<T>& cones_N)
      : config_(config), cones_N_(cones_N) {}

  void reset() { delta_hat_.setZero(); }
  /// The cones at time t [s], as FtsmcLaw::setCones (T35); refused, the law
  /// unchanged, for another shape (sameConeShape).
  Status setCones(const ConeSetT<T>& cones_N, T t) {
    const Status shape = sameConeShape<T>(cones_N_, cones_N, t);
    if (!shape) return shape;
    cones_N_ = cones_N;
    cones_t_ = t;
    return Status::success();
  }
  /// diag: psi = Psi, psi_x = A, psi_y = -sum B_i (so psi = psi_x (1 - psi_y), as for
  /// ftsmc), e_r = e_R, e_w = e_W, S = e_W + c e_R (the update law's error).
  ControlOutputT<T> update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) const;
  const char* name() const { return "kulumani-lee"; }
  const KulumaniLeeConfigT<T>& config() const { return config_; }
  /// The cones the law holds, inertial frame.
  const ConeSetT<T>& cones() const { return cones_N_; }

  const Vec3T<T>& internalState() const { return delta_hat_; }
  void setInternalState(const Vec3T<T>& z) { delta_hat_ = z; }
  /// kd (e_W + c e_R); zero outside the domain.
  Vec3T<T> internalStateRate(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t) const;

 private:
  KulumaniLeeConfigT<T> config_;
  ConeSetT<T> cones_N_;
  T cones_t_ = T(0);  // the instant cones_N_ holds at [s]
  /// The cones at time t [s]: turned from cones_t_ when an axis turns.
  ConeSetT<T> conesAt(T t) const { return cones_N_.moving() ? cones_N_.atTime(t - cones_t_) : cones_N_; }
  Vec3T<T> delta_hat_ = Vec3T<T>::Zero();  // [N*m]
};
extern template class KulumaniLeeLaw<double>;
extern template class KulumaniLeeLaw<float>;

class KulumaniLeeController final : public AttitudeController {
 public:
  /// cones_N: the keep-out cones in the inertial frame, with the boresight.
  KulumaniLeeController(const KulumaniLeeConfig& config, const ConeSet& cones_N) : law_(config, cones_N) {}

  void reset() override { law_.reset(); }
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override {
    return law_.update(x, ref, t);
  }
  const char* name() const override { return law_.name(); }
  Status setCones(const ConeSet& cones_N, double t) override { return law_.setCones(cones_N, t); }
  const KulumaniLeeConfig& config() const { return law_.config(); }

  bool hasInternalState() const override { return true; }
  Vec3 internalState() const override { return law_.internalState(); }
  void setInternalState(const Vec3& z) override { law_.setInternalState(z); }
  /// kd (e_W + c e_R); zero outside the domain. z is unused: the rate does not depend on it.
  Vec3 internalStateRate(const AttitudeState& x, const Vec3& /*z*/, const AttitudeReference& ref,
                         double t) const override {
    return law_.internalStateRate(x, ref, t);
  }

 private:
  KulumaniLeeLaw<double> law_;
};

}  // namespace keepout
