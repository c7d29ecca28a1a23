#pragma once
// What the flight computer sees (docs/sensing.md, E7 to E10): the sensing
// configuration of a run ([sensors.star_tracker], [sensors.gyro],
// [estimator], [timing]) and the loop that turns the true motion into the
// estimate the law and the safety filter read. Every draw comes from the
// run's streams RunRng(seed, run, component), so a campaign's run k draws
// the same noise whatever the thread count, and `simulate --mc-run K`
// replays it. Allocation-free after construction.

#include <cstdint>

#include "keepout/dynamics/sensors.hpp"
#include "keepout/estimation/mekf.hpp"
#include "keepout/random/rng.hpp"

namespace keepout {

/// `[estimator] type`: the law reads the true state, or the MEKF's estimate.
enum class EstimatorKind { Truth, Mekf };
const char* toString(EstimatorKind k);

struct SensingSpec {
  EstimatorKind estimator = EstimatorKind::Truth;
  // [sensors.gyro] (E5)
  GyroNoise gyro;                  // the gyro's noise (sigma_v [rad/s^(1/2)], sigma_u [rad/s^(3/2)])
  double gyro_bias_sigma = 0.0;    // 1 sigma per axis of the true initial bias, drawn per run [rad/s]
  int gyro_per_period = 1;         // gyro samples per control period (each spans substeps / this RK4 steps)
  // [sensors.star_tracker] (E6)
  StarTrackerSpec tracker;         // noise, misalignment, Sun exclusion, boresight (body frame)
  int tracker_every = 1;           // control periods between tracker measurements
  // [estimator] (E8)
  double initial_sigma = 0.0;      // 1 sigma per axis of the estimate's initial attitude error [rad]
  double noise_scale = 1.0;        // the filter's Q and R_nu are the specs' times this [-]
  double margin_sigma = 3.0;       // the safety filter's estimation margin, in standard deviations [-] (E9)
  // [timing] (E10)
  int delay_steps = 0;             // the torque applied over [t_k, t_k+1) was computed at t_(k - delay_steps)
  double torque_quantum = 0.0;     // the actuator's command step per axis (0: none) [N*m]
  // The run's noise streams: RunRng(seed, run, kGyroStream ...). A campaign's run
  // k has its seed and k; a single run has [estimator] seed and run 0.
  std::uint64_t seed = 1;
  std::uint64_t run = 0;

  bool estimated() const { return estimator == EstimatorKind::Mekf; }
};

/// The estimate the law reads at a control instant.
struct Estimate {
  Mat3 R_NB = Mat3::Identity();      // R_hat_NB
  Vec3 omega_BN_B = Vec3::Zero();    // the last gyro sample minus b_hat [rad/s]
};

/// The sensors and the MEKF of one run (E7, E8). Domain: spec.estimated(),
/// a control period > 0 and substeps divisible by spec.gyro_per_period.
class SensingLoop {
 public:
  /// Draws the true initial bias and the estimate's initial attitude error
  /// from the run's streams; the estimate starts at R_NB(0) exp(e0^), e0 ~
  /// N(0, initial_sigma^2 I), b_hat = 0, with P0 = diag(initial_sigma^2,
  /// gyro_bias_sigma^2) (the truth lies where the filter says it may).
  SensingLoop(const SensingSpec& spec, const Mat3& R_NB0, const Vec3& omega_BN_B0, double control_period);

  /// At control step k with the true attitude R_NB: the tracker's
  /// measurement when one is due (every tracker_every steps from k = 0)
  /// and the Sun leaves it one, folded into the estimate (E3); then the
  /// estimate.
  Estimate atControl(long k, const Mat3& R_NB);

  /// One gyro interval of dt = control_period / gyro_per_period [s], from
  /// the true attitude R_start to R_end: the gyro's sample of the mean
  /// rate log(R_start^T R_end) / dt (E5), and the MEKF's propagation (E2).
  void gyroInterval(const Mat3& R_start_NB, const Mat3& R_end_NB);

  /// The flight computer's own prediction of its attitude s [s] after the
  /// last control instant, R_hat exp((omega_hat s)^) (for a law's internal
  /// state, integrated between control instants).
  Mat3 predicted(double s) const;

  /// The safety filter's estimation margin [rad] (E9): margin_sigma times
  /// the attitude error's largest standard deviation, plus the stopping
  /// angle's first-order change with the rate error,
  ///   k (sigma_theta + |J omega_hat| sigma_omega / brake),
  /// sigma_omega the rate error's largest standard deviation (the bias
  /// block and the gyro's white noise per sample). brake = U_bar - d_bar
  /// [N*m]; +inf brake (no box) drops the rate term.
  double estimationMargin(const Mat3& inertia_B, double brake) const;

  const Mekf& filter() const { return mekf_; }
  bool trackerValid() const { return epoch_ == Epoch::Measured; }  // a measurement arrived at the last control step
  bool trackerBlind() const { return epoch_ == Epoch::Blind; }     // one was due there, and the Sun was in the way
  double trackerPeriod() const { return tracker_period_; }         // [s]

 private:
  SensingLoop(const SensingSpec& spec, const Mat3& R_NB0, const Vec3& omega_BN_B0, double control_period, RunRng init);

  SensingSpec spec_;
  GyroSim gyro_;
  StarTrackerSim tracker_;
  Mat3 R_nu_told_;         // the tracker covariance the filter is told [rad^2]
  Mekf mekf_;
  RunRng gyro_rng_, tracker_rng_;
  Vec3 omega_meas_B_ = Vec3::Zero();  // the last gyro sample [rad/s]
  double gyro_dt_;         // [s]
  double tracker_period_;  // [s]
  enum class Epoch { NotDue, Measured, Blind };
  Epoch epoch_ = Epoch::NotDue;  // the tracker at the last control step
};

}  // namespace keepout
