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
};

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
  const char* name() const override { return config_.constrained ? "ftsmc" : "ftsmc-unconstrained"; }
  const FtsmcConfig& config() const { return config_; }

  /// The smallest lambda [1/s] for which |S(0)| <= rho(0) at (x, ref), or 0
  /// when it holds for every lambda >= 0. Domain: x admissible, Psi < Psi_max
  /// (throws std::invalid_argument otherwise: it is a boundary check).
  double smallestLambda(const AttitudeState& x, const AttitudeReference& ref);

 private:
  const ConeSet& conesInDesired(const Mat3& R_DN);

  FtsmcConfig config_;
  ConeSet cones_N_;
  ConeSet cones_D_;           // cache: cones_N_ expressed in the last R_DN
  Mat3 cached_R_DN_;
  bool cache_valid_ = false;
  Mat3 inertia_inv_B_;
};

/// lambda = max(kLambdaSafety * smallest, kLambdaFloor) for `lambda = "auto"`.
inline constexpr double kLambdaSafety = 1.05;   // 5 % above the smallest value
inline constexpr double kLambdaFloor = 1e-6;    // [1/s], lambda must be > 0
double autoLambda(double smallest);

}  // namespace keepout
