#pragma once
// The attitude sensors a run's estimator reads (docs/sensing.md, E5 and E6):
// a rate-integrating gyro with angle and rate random walks, and a star
// tracker with white noise across and about its boresight, an optional
// fixed misalignment, and a Sun exclusion cone in which it is blind. Every
// draw comes from a RunRng the caller owns (one per sensor and run), so a
// campaign stays deterministic whatever the thread count. Allocation-free.

#include <optional>

#include "keepout/estimation/mekf.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/random/rng.hpp"

namespace keepout {

/// The gyro's noise from its data-sheet figures: angle random walk
/// [deg/sqrt(h)] and rate random walk [deg/h/sqrt(h)] (E5).
GyroNoise gyroNoiseFromSpec(double arw_deg_per_sqrt_h, double rrw_deg_per_h_per_sqrt_h);

class GyroSim {
 public:
  /// Samples every dt [s]; the true bias starts at bias0_B [rad/s].
  /// Domain: dt > 0, sigmas >= 0.
  GyroSim(const GyroNoise& noise, const Vec3& bias0_B, double dt) : noise_(noise), bias_B_(bias0_B), dt_(dt) {}

  /// One sample over the next interval, given the body's mean rate over it
  /// [rad/s] (log(R_k^T R_k+1)/dt for an integrating gyro): Crassidis'
  /// discrete model, the mean rate plus the interval's mean bias plus white
  /// noise of variance sigma_v^2/dt + sigma_u^2 dt/12, the bias then
  /// stepping by sigma_u sqrt(dt) N(0, I) (E5).
  Vec3 sample(const Vec3& mean_omega_BN_B, RunRng& rng);

  const Vec3& bias() const { return bias_B_; }  // the true bias now [rad/s]
  double dt() const { return dt_; }             // [s]

 private:
  GyroNoise noise_;
  Vec3 bias_B_;
  double dt_;
};

struct StarTrackerSpec {
  Vec3 boresight_B = Vec3::UnitZ();  // the tracker's optical axis, body frame (unit)
  double sigma_cross = 0.0;          // 1 sigma across the boresight [rad]
  double sigma_about = 0.0;          // 1 sigma about the boresight [rad]
  Vec3 bias_B = Vec3::Zero();        // fixed misalignment, a body-frame rotation vector [rad]
  double sun_exclusion = 0.0;        // blind within this angle of the Sun [rad]; 0: never blind
  Vec3 sun_N = Vec3::UnitX();        // the Sun's direction, inertial frame (unit)
};

class StarTrackerSim {
 public:
  /// Domain: unit boresight_B and sun_N, sigmas >= 0.
  explicit StarTrackerSim(const StarTrackerSpec& spec);

  /// The measured attitude R_NB exp(bias^) exp(nu^), nu = C (s_c n1, s_c n2,
  /// s_a n3) with C's third column the boresight; nullopt when the
  /// boresight R g is within sun_exclusion of the Sun (E6). The draws are
  /// taken either way, so that the stream does not depend on blindness.
  std::optional<Mat3> measure(const Mat3& R_NB, RunRng& rng) const;
  /// nu's covariance in the body frame, C diag(s_c^2, s_c^2, s_a^2) C^T
  /// [rad^2]: the R_nu the estimator is told.
  const Mat3& noiseCovariance() const { return R_nu_B_; }

 private:
  StarTrackerSpec spec_;
  Mat3 C_B_;     // columns: two axes across the boresight, then the boresight
  Mat3 R_nu_B_;  // [rad^2]
  Mat3 bias_;    // exp(bias_B^)
};

}  // namespace keepout
