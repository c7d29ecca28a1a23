#pragma once
// The multiplicative extended Kalman filter for attitude and gyro bias
// (Markley and Crassidis, "Fundamentals of Spacecraft Attitude
// Determination and Control", 2014, sections 6.2.4 and 7.2.2;
// docs/sensing.md, E1 to E4).
//
// Estimate: R_hat_NB and the gyro bias b_hat_B [rad/s]. Error state, 6 x 1,
// in keepout's body-frame convention (geometry/so3.hpp):
//   R_NB = R_hat_NB exp(dtheta^),   b_B = b_hat_B + db   [rad, rad/s]
// Gyro model: omega_meas = omega_BN_B + b_B + eta_v, db/dt = eta_u, with
// white eta_v and eta_u of spectral densities sigma_v^2 and sigma_u^2.
// A star tracker measures R_meas = R_NB exp(nu^), nu ~ N(0, R_nu) in the
// body frame, so the residual log(R_hat^T R_meas) = dtheta + nu: H = [I 0].
// Fixed size, allocation-free.

#include <Eigen/Core>

#include "keepout/geometry/so3.hpp"

namespace keepout {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct GyroNoise {
  double sigma_v = 0.0;  // angle random walk, sqrt of eta_v's spectral density [rad/s^(1/2)] = [rad/s/sqrt(Hz)]
  double sigma_u = 0.0;  // rate random walk, sqrt of eta_u's spectral density [rad/s^(3/2)]
};

class Mekf {
 public:
  /// Starts at the estimate (R_hat_NB, b_hat_B) with error covariance P0
  /// (6 x 6, [rad^2, rad^2/s, rad^2/s^2] blocks). Domain: R_hat_NB in SO(3),
  /// P0 symmetric positive-definite, noise sigmas >= 0.
  Mekf(const Mat3& R_hat_NB, const Vec3& b_hat_B, const Mat6& P0, const GyroNoise& noise);

  /// Propagates over dt [s] with the gyro's rate omega_meas_B [rad/s] held
  /// over the interval: R_hat <- R_hat exp((omega_meas - b_hat) dt), and
  /// P <- Phi P Phi^T + Q, with Phi exact for the held rate and Q
  /// Farrenkopf's (E2). Domain: dt > 0, finite omega_meas_B.
  void propagate(const Vec3& omega_meas_B, double dt);

  /// A tracker's attitude R_meas_NB with noise covariance R_nu_B (body frame,
  /// symmetric positive-definite [rad^2]): the Kalman gain, the reset of
  /// the error into R_hat and b_hat, and the Joseph form of the
  /// covariance update (E3). Domain: R_meas_NB in SO(3), within a quarter
  /// turn of R_hat (the residual's log is then unambiguous).
  void update(const Mat3& R_meas_NB, const Mat3& R_nu_B);

  const Mat3& attitude() const { return R_hat_NB_; }  // R_hat_NB
  const Vec3& bias() const { return b_hat_B_; }       // b_hat_B [rad/s]
  const Mat6& covariance() const { return P_; }       // P of (dtheta, db)
  /// The largest standard deviation of the attitude error [rad]: the square
  /// root of the largest eigenvalue of P's attitude block.
  double attitudeSigmaMax() const;
  /// The attitude's normalised estimation error squared against a known
  /// truth R_NB: dtheta^T P_aa^-1 dtheta with dtheta = log(R_hat^T R_NB),
  /// chi-square with 3 degrees of freedom when the filter is consistent
  /// [-]. Domain: R_NB in SO(3), P_aa positive-definite.
  double attitudeNees(const Mat3& R_NB) const;

 private:
  Mat3 R_hat_NB_;
  Vec3 b_hat_B_;
  Mat6 P_;
  GyroNoise noise_;
};

/// The state transition of the error (dtheta, db) over dt with the held
/// estimated rate w = omega_meas - b_hat [rad/s]: d(dtheta)/dt = -w x dtheta
/// - db gives Phi = [[exp(-w^ dt), -dt J_r(w dt)], [0, I]] (E2).
Mat6 mekfTransition(const Vec3& w_B, double dt);

/// Farrenkopf's discrete process noise over dt for a held rate of zero,
/// [[(sv^2 dt + su^2 dt^3/3) I, -(su^2 dt^2/2) I], [-(su^2 dt^2/2) I, su^2 dt I]] (E2).
Mat6 mekfProcessNoise(const GyroNoise& noise, double dt);

}  // namespace keepout
