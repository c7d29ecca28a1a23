#pragma once
// The paper's geometric fixed-time sliding-mode law, eq. (control_law):
//
//   tau = w x I w - I e_w^ R_e^T w_d + I R_e^T dw_d/dt
//         - beta4 S|S|^(q1-1) - beta3 S|S|^(p1-1) - gamma sgn(S)
//         - beta1 I M_p de_r/dt - beta2 I M_q de_r/dt,      de_r/dt = J e_w
//   gamma = tau_bar_d + [-rho rho_dot]_+ / rho  (= tau_bar_d + [-rho_dot]_+, rho > 0)
//   rho   = beta1 (r^2+eps^2)^(p/2) + beta2 r^q + lambda h / sqrt(r^2+eps^2),
//   h     = Psi_max - Psi,  r = |e_r|.
//
// With constrained == false this is `ftsmc-unconstrained`: Psi = Psi_x and
// the cones are ignored (the paper's constraint-free case).
// With boundary_layer = phi > 0, sgn(S) is replaced by sat(S/phi).
//
// With tracking == true this is `ftsmc-tracking` (docs/tracking.md, T22-T24):
// for a moving reference the cone axes y_i = R_d(t)^T y'_i move, and
//   de_r/dt = J e_w + J_y nu,   dPsi/dt = e_w . e_r + nu . e_b,   nu = R_e^T omega_d
// (ERRATA E7). The law uses these true rates in its feed-forward and in
// rho_dot, and shifts the sliding variable by
//   kappa = e_r (nu . e_b) / (|e_r|^2 + eps_k^2)
// so that on S = 0, dPsi/dt = -beta1 e_r.f_p - beta2 |e_r|^(q+1) + (nu . e_b) eps_k^2/(|e_r|^2 + eps_k^2).
// eps_k (tracking_epsilon) caps |kappa| at |nu . e_b| / (2 eps_k), which matters
// near the E6 saddles, where e_r = 0 while e_b does not vanish.
// Axes that turn on their own (axis_rate) move each w_i at nu - rho_i instead
// of nu; ftsmc-tracking takes that in (sigma = sum_i e_b,i . (nu - rho_i),
// docs/constraints.md C7), ftsmc does not (the paper's fixed cones).
// With omega_d = 0 and fixed axes it is the paper's law exactly.

#include "keepout/platform.hpp"
#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/control/sliding.hpp"
#include "keepout/result.hpp"

namespace keepout {

// The gains' defaults: the gain table (gain_table.hpp), which the C
// interface's defaults read too.
template <typename T>
struct FtsmcConfigT {
  Mat3T<T> inertia_B = Mat3T<T>::Identity();            // I, body frame [kg*m^2]
  bool constrained = true;                              // false: Psi = Psi_x (ftsmc-unconstrained)
  T alpha = T(defaults::ftsmc::alpha);                  // barrier weight [-]
  SlidingGainsT<T> sliding;                             // beta1, beta2, p, q, epsilon
  T beta3 = T(defaults::ftsmc::beta3);                  // reaching gain on |S|^p1 [N*m/(rad/s)^p1]
  T beta4 = T(defaults::ftsmc::beta4);                  // reaching gain on |S|^q1 [N*m/(rad/s)^q1]
  T p1 = T(defaults::ftsmc::p1);                        // in (0, 1) [-]
  T q1 = T(defaults::ftsmc::q1);                        // > 1 [-]
  T lambda = T(defaults::ftsmc::lambda);                // rho barrier rate [1/s]
  T psi_max = T(defaults::ftsmc::psi_max);              // Psi_max [-]
  T boundary_layer = T(defaults::ftsmc::boundary_layer);  // phi [rad/s]; 0 = the paper's sgn
  T tau_bar_d = T(defaults::ftsmc::tau_bar_d);          // disturbance bound used in gamma [N*m]
  bool tracking = false;                                // ftsmc-tracking: moving-axes terms and the kappa shift
  T tracking_epsilon = T(defaults::ftsmc::tracking_epsilon);  // eps_k of kappa = e_r sigma/(|e_r|^2 + eps_k^2) [-]

  /// The config in scalar U, each gain rounded from this one.
  template <typename U>
  FtsmcConfigT<U> cast() const {
    FtsmcConfigT<U> c;
    c.inertia_B = inertia_B.template cast<U>();
    c.constrained = constrained;
    c.alpha = static_cast<U>(alpha);
    c.sliding = sliding.template cast<U>();
    c.beta3 = static_cast<U>(beta3);
    c.beta4 = static_cast<U>(beta4);
    c.p1 = static_cast<U>(p1);
    c.q1 = static_cast<U>(q1);
    c.lambda = static_cast<U>(lambda);
    c.psi_max = static_cast<U>(psi_max);
    c.boundary_layer = static_cast<U>(boundary_layer);
    c.tau_bar_d = static_cast<U>(tau_bar_d);
    c.tracking = tracking;
    c.tracking_epsilon = static_cast<U>(tracking_epsilon);
    return c;
  }
};
using FtsmcConfig = FtsmcConfigT<double>;

/// The kappa shift of ftsmc-tracking and its time derivative.
template <typename T>
struct TrackingShiftT {
  Vec3T<T> kappa = Vec3T<T>::Zero();      // [rad/s]
  Vec3T<T> kappa_dot = Vec3T<T>::Zero();  // [rad/s^2]
  T sigma = T(0);                         // nu . e_b = dPsi/dt|_y [1/s] (with turning axes: sum_i e_b,i . (nu - rho_i))
  T sigma_dot = T(0);                     // its rate [1/s^2]
};
using TrackingShift = TrackingShiftT<double>;

/// kappa = e_r sigma / (|e_r|^2 + eps_k^2), sigma = nu . e_b, and d kappa/dt along
/// the flow. nu = R_e^T omega_d [rad/s], nu_dot = nu x e_w + R_e^T domega_d/dt,
/// e_r_dot = the true de_r/dt. Domain: an evaluated PotentialEval with Jacobians.
/// T is float or double (double unless named).
template <typename T = double>
TrackingShiftT<T> trackingShift(const std::type_identity_t<PotentialEvalT<T>>& p,
                                const std::type_identity_t<Vec3T<T>>& e_w, const std::type_identity_t<Vec3T<T>>& nu,
                                const std::type_identity_t<Vec3T<T>>& nu_dot,
                                const std::type_identity_t<Vec3T<T>>& e_r_dot, std::type_identity_t<T> epsilon);

/// rho and its derivative along the closed-loop flow (constant R_d).
template <typename T>
struct RhoEvalT {
  T rho = T(0);      // [rad/s]
  T rho_dot = T(0);  // [rad/s^2]
};
using RhoEval = RhoEvalT<double>;

/// rho(r, h) and rho_dot given e_r, de_r/dt and dPsi/dt.
/// Domain: epsilon > 0. Uses t.r, t.r_pow_q and t.r_pow_qm1. T: float or double.
template <typename T = double>
RhoEvalT<T> evaluateRho(const std::type_identity_t<FtsmcConfigT<T>>& c,
                        const std::type_identity_t<SlidingTermsT<T>>& t, const std::type_identity_t<Vec3T<T>>& e_r,
                        const std::type_identity_t<Vec3T<T>>& e_r_dot, std::type_identity_t<T> h,
                        std::type_identity_t<T> psi_dot);

/// The law in scalar T (float or double), without virtual dispatch: what
/// FtsmcController runs in double, and FloatController and a flight build
/// run in float (docs/precision.md). Its domain guards are
/// tol::Precision<T>'s.
template <typename T>
class FtsmcLaw {
 public:
  /// cones_N: the keep-out cones in the inertial frame, with the boresight.
  FtsmcLaw(const FtsmcConfigT<T>& config, const ConeSetT<T>& cones_N);

  void reset() { cache_valid_ = false; }
  /// The cones where a moving sky puts them at time t [s], from the next
  /// update on (AttitudeController::setCones; T35): each axis then turns at
  /// its axis_rate from t, the half-angles and the other rates held.
  /// Refused (sameConeShape), the law unchanged, for another shape.
  Status setCones(const ConeSetT<T>& cones_N, T t);
  /// The cones the law holds, inertial frame, and the instant they hold at [s].
  const ConeSetT<T>& cones() const { return cones_N_; }
  T conesTime() const { return cones_t_; }
  /// The torque at (x, ref); t [s] is only checked for finiteness. Never NaN.
  ControlOutputT<T> update(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T t);
  /// The smallest lambda [1/s] with |S(0)| <= rho(0) at (x, ref), or 0 when
  /// every lambda >= 0 gives it: written to lambda_smallest with Ok, or the
  /// status of a state outside the domain (lambda_smallest untouched);
  /// NonFinite for a non-finite input or a lambda that overflows.
  DomainStatus smallestLambda(const AttitudeStateT<T>& x, const AttitudeReferenceT<T>& ref, T& lambda_smallest);
  const FtsmcConfigT<T>& config() const { return config_; }
  const char* name() const {
    return config_.tracking ? "ftsmc-tracking" : config_.constrained ? "ftsmc" : "ftsmc-unconstrained";
  }

 private:
  /// The cones at time t [s] in the frame of R_ND (cached while R_ND is
  /// unchanged and no axis turns); sets R_ND_identity_ for this R_ND.
  KEEPOUT_ALWAYS_INLINE const ConeSetT<T>& conesInDesired(const Mat3T<T>& R_ND, T t);

  FtsmcConfigT<T> config_;
  T eps_pm1_;                    // epsilon^(p-1) of the sliding gains [-]
  bool inertia_diagonal_;        // config_.inertia_B is diagonal (principal axes)
  Vec3T<T> inertia_diag_;        // its diagonal [kg*m^2]
  ConeSetT<T> cones_N_;
  T cones_t_ = T(0);             // the instant cones_N_ holds at (setCones; 0 as built) [s]
  ConeSetT<T> cones_D_;          // cache: cones_N_ expressed in the last R_ND
  Mat3T<T> cached_R_ND_;
  bool R_ND_identity_ = true;    // cached_R_ND_ is the identity (R_d = I)
  bool cache_valid_ = false;
};
extern template class FtsmcLaw<double>;
extern template class FtsmcLaw<float>;

class FtsmcController final : public AttitudeController {
 public:
  /// cones_N: the keep-out cones in the inertial frame, with the boresight.
  FtsmcController(const FtsmcConfig& config, const ConeSet& cones_N) : law_(config, cones_N) {}

  void reset() override { law_.reset(); }
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override {
    return law_.update(x, ref, t);
  }
  const char* name() const override { return law_.name(); }
  Status setCones(const ConeSet& cones_N, double t) override { return law_.setCones(cones_N, t); }
  const FtsmcConfig& config() const { return law_.config(); }

  /// The smallest lambda [1/s] for which |S(0)| <= rho(0) at (x, ref), or 0
  /// when it holds for every lambda >= 0. Domain: x admissible, Psi < Psi_max;
  /// outside it an InvalidArgument Error that says what to change (the
  /// scenario loader's message).
  Result<double> smallestLambda(const AttitudeState& x, const AttitudeReference& ref);
  /// The same with the DomainStatus itself, for the C interface: writes
  /// lambda_smallest and returns Ok, or returns why (x, ref) is outside the
  /// domain (then lambda_smallest is untouched). NonFinite for a non-finite input.
  DomainStatus smallestLambda(const AttitudeState& x, const AttitudeReference& ref, double& lambda_smallest) {
    return law_.smallestLambda(x, ref, lambda_smallest);
  }

 private:
  FtsmcLaw<double> law_;
};

/// lambda = max(kLambdaSafety * smallest, kLambdaFloor) for `lambda = "auto"`.
inline constexpr double kLambdaSafety = 1.05;   // 5 % above the smallest value
inline constexpr double kLambdaFloor = 1e-6;    // [1/s], lambda must be > 0
double autoLambda(double smallest);

}  // namespace keepout
