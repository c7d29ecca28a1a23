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
// With omega_d = 0 it is the paper's law exactly.

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/control/sliding.hpp"

namespace keepout {

struct FtsmcConfig {
  Mat3 inertia_B = Mat3::Identity();  // I, body frame [kg*m^2]
  bool constrained = true;            // false: Psi = Psi_x (ftsmc-unconstrained)
  double alpha = 20.0;                // barrier weight [-]
  SlidingGains sliding;               // beta1, beta2, p, q, epsilon
  double beta3 = 2.0;                 // reaching gain on |S|^p1 [N*m/(rad/s)^p1]
  double beta4 = 2.0;                 // reaching gain on |S|^q1 [N*m/(rad/s)^q1]
  double p1 = 0.6;                    // in (0, 1) [-]
  double q1 = 1.4;                    // > 1 [-]
  double lambda = 1e-3;               // rho barrier rate [1/s]
  double psi_max = 10.0;              // Psi_max [-]
  double boundary_layer = 0.0;        // phi [rad/s]; 0 = the paper's sgn
  double tau_bar_d = 0.9;             // disturbance bound used in gamma [N*m]
  bool tracking = false;              // ftsmc-tracking: moving-axes terms and the kappa shift
  double tracking_epsilon = 0.5;      // eps_k of kappa = e_r sigma/(|e_r|^2 + eps_k^2) [-]
};

/// The kappa shift of ftsmc-tracking and its time derivative.
struct TrackingShift {
  Vec3 kappa = Vec3::Zero();      // [rad/s]
  Vec3 kappa_dot = Vec3::Zero();  // [rad/s^2]
  double sigma = 0.0;             // nu . e_b = dPsi/dt|_y [1/s]
};

/// kappa = e_r sigma / (|e_r|^2 + eps_k^2), sigma = nu . e_b, and d kappa/dt along
/// the flow. nu = R_e^T omega_d [rad/s], nu_dot = nu x e_w + R_e^T domega_d/dt,
/// e_r_dot = the true de_r/dt. Domain: an evaluated PotentialEval with Jacobians.
TrackingShift trackingShift(const PotentialEval& p, const Vec3& e_w, const Vec3& nu, const Vec3& nu_dot,
                            const Vec3& e_r_dot, double epsilon);

/// rho and its derivative along the closed-loop flow (constant R_d).
struct RhoEval {
  double rho = 0.0;      // [rad/s]
  double rho_dot = 0.0;  // [rad/s^2]
};

/// rho(r, h) and rho_dot given e_r, de_r/dt and dPsi/dt.
/// Domain: epsilon > 0. Uses t.r, t.r_pow_q and t.r_pow_qm1.
RhoEval evaluateRho(const FtsmcConfig& c, const SlidingTerms& t, const Vec3& e_r, const Vec3& e_r_dot,
                    double h, double psi_dot);

class FtsmcController final : public AttitudeController {
 public:
  /// cones_N: the keep-out cones in the inertial frame, with the boresight.
  FtsmcController(const FtsmcConfig& config, const ConeSet& cones_N);

  void reset() override;
  ControlOutput update(const AttitudeState& x, const AttitudeReference& ref, double t) override;
  const char* name() const override {
    return config_.tracking ? "ftsmc-tracking" : config_.constrained ? "ftsmc" : "ftsmc-unconstrained";
  }
  const FtsmcConfig& config() const { return config_; }

  /// The smallest lambda [1/s] for which |S(0)| <= rho(0) at (x, ref), or 0
  /// when it holds for every lambda >= 0. Domain: x admissible, Psi < Psi_max
  /// (throws std::invalid_argument otherwise: it is a boundary check).
  double smallestLambda(const AttitudeState& x, const AttitudeReference& ref);
  /// The same without exceptions, for the C interface: writes lambda_smallest
  /// and returns Ok, or returns why (x, ref) is outside the domain (then
  /// lambda_smallest is untouched). NonFinite for a non-finite input.
  DomainStatus smallestLambda(const AttitudeState& x, const AttitudeReference& ref, double& lambda_smallest);

 private:
  const ConeSet& conesInDesired(const Mat3& R_ND);

  FtsmcConfig config_;
  ConeSet cones_N_;
  ConeSet cones_D_;           // cache: cones_N_ expressed in the last R_ND
  Mat3 cached_R_ND_;
  bool cache_valid_ = false;
  Mat3 inertia_inv_B_;
};

/// lambda = max(kLambdaSafety * smallest, kLambdaFloor) for `lambda = "auto"`.
inline constexpr double kLambdaSafety = 1.05;   // 5 % above the smallest value
inline constexpr double kLambdaFloor = 1e-6;    // [1/s], lambda must be > 0
double autoLambda(double smallest);

}  // namespace keepout
