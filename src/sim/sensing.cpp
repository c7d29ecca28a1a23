#include "keepout/simulation/sensing.hpp"

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>

namespace keepout {

namespace {

// The sensing streams' components, after the dispersion's (1 to 6), so that
// adding sensors to a campaign changes none of its other draws.
enum Stream : std::uint64_t { kGyroStream = 101, kTrackerStream, kInitialErrorStream };

Vec3 normal3(RunRng& r) { return Vec3(r.normal(), r.normal(), r.normal()); }

GyroNoise scaled(const GyroNoise& n, double variance_scale) {
  const double s = std::sqrt(variance_scale);
  return {n.sigma_v * s, n.sigma_u * s};
}

Mat6 initialCovariance(const SensingSpec& spec) {
  Mat6 P0 = Mat6::Zero();
  P0.topLeftCorner<3, 3>() = spec.initial_sigma * spec.initial_sigma * Mat3::Identity();
  P0.bottomRightCorner<3, 3>() = spec.gyro_bias_sigma * spec.gyro_bias_sigma * Mat3::Identity();
  return P0;
}

}  // namespace

const char* toString(EstimatorKind k) { return k == EstimatorKind::Mekf ? "mekf" : "truth"; }

SensingLoop::SensingLoop(const SensingSpec& spec, const Mat3& R_NB0, const Vec3& omega_BN_B0, double control_period)
    : SensingLoop(spec, R_NB0, omega_BN_B0, control_period, RunRng(spec.seed, spec.run, kInitialErrorStream)) {}

SensingLoop::SensingLoop(const SensingSpec& spec, const Mat3& R_NB0, const Vec3& omega_BN_B0, double control_period,
                         RunRng init)
    : spec_(spec),
      // The true bias, then the estimate's initial error, from their own stream.
      gyro_(spec.gyro, spec.gyro_bias_sigma * normal3(init), control_period / spec.gyro_per_period),
      tracker_(spec.tracker),
      R_nu_told_(spec.noise_scale * tracker_.noiseCovariance()),
      mekf_(R_NB0 * so3::exp(spec.initial_sigma * normal3(init)), Vec3::Zero(), initialCovariance(spec),
            scaled(spec.gyro, spec.noise_scale)),
      gyro_rng_(spec.seed, spec.run, kGyroStream),
      tracker_rng_(spec.seed, spec.run, kTrackerStream),
      gyro_dt_(control_period / spec.gyro_per_period),
      tracker_period_(control_period * spec.tracker_every) {
  assert(spec.estimated() && control_period > 0.0 && spec.gyro_per_period >= 1 && spec.tracker_every >= 1);
  // Before the first interval the gyro has no mean rate to report: the
  // first control instant reads the body's initial rate through the gyro's
  // bias and white noise, as one sample would.
  omega_meas_B_ = gyro_.sample(omega_BN_B0, gyro_rng_);
}

Estimate SensingLoop::atControl(long k, const Mat3& R_NB) {
  epoch_ = Epoch::NotDue;
  if (k % spec_.tracker_every == 0) {
    const std::optional<Mat3> m = tracker_.measure(R_NB, tracker_rng_);
    if (m) mekf_.update(*m, R_nu_told_);
    epoch_ = m ? Epoch::Measured : Epoch::Blind;
  }
  return {mekf_.attitude(), omega_meas_B_ - mekf_.bias()};
}

void SensingLoop::gyroInterval(const Mat3& R_start_NB, const Mat3& R_end_NB) {
  const Vec3 mean_rate = so3::log(R_start_NB.transpose() * R_end_NB) / gyro_dt_;
  omega_meas_B_ = gyro_.sample(mean_rate, gyro_rng_);
  mekf_.propagate(omega_meas_B_, gyro_dt_);
}

Mat3 SensingLoop::predicted(double s) const {
  return mekf_.attitude() * so3::exp((omega_meas_B_ - mekf_.bias()) * s);
}

double SensingLoop::estimationMargin(const Mat3& inertia_B, double brake) const {
  const double sigma_theta = mekf_.attitudeSigmaMax();
  if (!std::isfinite(brake)) return spec_.margin_sigma * sigma_theta;
  const Mat6& P = mekf_.covariance();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(P.bottomRightCorner<3, 3>(), Eigen::EigenvaluesOnly);
  const double sv = spec_.gyro.sigma_v, su = spec_.gyro.sigma_u;
  const double white = sv * sv / gyro_dt_ + su * su * gyro_dt_ / 12.0;  // a sample's white noise variance (E5)
  const double sigma_omega = std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 0.0) + white);
  const Vec3 omega_hat = omega_meas_B_ - mekf_.bias();
  return spec_.margin_sigma * (sigma_theta + (inertia_B * omega_hat).norm() * sigma_omega / brake);
}

}  // namespace keepout
