// The attitude estimator (estimation/mekf.hpp) and the sensor models
// (dynamics/sensors.hpp); docs/sensing.md.
//
// Oracles (none uses the quantity under test):
//  * the error dynamics' transition against the linearised flow integrated
//    in small steps, and the process noise against its closed form at zero
//    rate (Farrenkopf);
//  * consistency: over 50 seeded runs of a truth simulated here (a spin,
//    a random-walk bias, the gyro and tracker noise drawn from the per-run
//    streams), the mean normalised estimation error squared lies within the
//    two-sided 95 % chi-square bounds, and the bias error ends within 3 sigma;
//  * blindness: without tracker updates the covariance grows as the gyro
//    model predicts, P_aa(t) = P_aa(0) + sb0^2 t^2 + sv^2 t + su^2 t^3 / 3.

#include <numbers>
#include <gtest/gtest.h>

#include <cmath>

#include "keepout/dynamics/sensors.hpp"
#include "keepout/estimation/mekf.hpp"
#include "keepout/random/rng.hpp"
#include "test_support.hpp"

using namespace keepout;

namespace {

constexpr double kArcsec = std::numbers::pi / 180.0 / 3600.0;  // [rad]

// A 5 arcsec tracker at 5 Hz and a 0.01 deg/sqrt(h) gyro at 50 Hz, the
// sensing issue's goal sensors, with a rate random walk of 0.001 deg/h/sqrt(h).
const GyroNoise kGyro{0.01 * std::numbers::pi / 180.0 / 60.0, 0.001 * std::numbers::pi / 180.0 / 3600.0 / 60.0};
constexpr double kTrackerSigma = 5.0 * kArcsec;
constexpr double kGyroDt = 0.02, kTrackerDt = 0.2;  // [s]

/// chi-square quantile by Wilson and Hilferty, accurate to 0.1 % at k = 300.
double chi2Quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3);
}

Vec3 normal3(RunRng& r) { return Vec3(r.normal(), r.normal(), r.normal()); }

struct RunResult {
  std::vector<double> nees;  // at each checkpoint
  Vec3 bias_err;             // at the end [rad/s]
  Vec3 bias_sigma;           // its 1 sigma from P [rad/s]
};

/// One seeded run of `seconds` s: truth, sensors and the filter.
RunResult run(std::uint64_t k, double seconds, const std::vector<double>& checkpoints) {
  RunRng truth(11, k, 0), gyro(11, k, 1), tracker(11, k, 2);
  const Vec3 omega = 0.01 * Vec3(truth.normal(), truth.normal(), truth.normal()).normalized();  // [rad/s]
  const Mat3 R0 = kt::expq(Vec3(truth.uniform(-3, 3), truth.uniform(-1, 1), truth.uniform(-1, 1)));
  const double s_att0 = 0.1 * std::numbers::pi / 180.0, s_b0 = 1.0 * std::numbers::pi / 180.0 / 3600.0;  // [rad], [rad/s]
  Vec3 b = s_b0 * normal3(truth);  // the true bias
  Mat6 P0 = Mat6::Zero();
  P0.topLeftCorner<3, 3>() = s_att0 * s_att0 * Mat3::Identity();
  P0.bottomRightCorner<3, 3>() = s_b0 * s_b0 * Mat3::Identity();
  // The estimate starts off by a draw from P0: R = R_hat exp(dtheta^).
  const Vec3 dtheta0 = s_att0 * normal3(truth);
  Mekf f(R0 * kt::expq(-dtheta0), Vec3::Zero(), P0, kGyro);
  const Mat3 R_nu = kTrackerSigma * kTrackerSigma * Mat3::Identity();
  RunResult out;
  const long steps = std::lround(seconds / kGyroDt), per_update = std::lround(kTrackerDt / kGyroDt);
  std::size_t next = 0;
  for (long i = 0; i < steps; ++i) {
    // Crassidis' discrete gyro: the interval's mean bias, and white noise of
    // variance sv^2/dt + su^2 dt/12.
    const Vec3 b_next = b + kGyro.sigma_u * std::sqrt(kGyroDt) * normal3(gyro);
    const double s_w = std::sqrt(kGyro.sigma_v * kGyro.sigma_v / kGyroDt + kGyro.sigma_u * kGyro.sigma_u * kGyroDt / 12.0);
    f.propagate(omega + 0.5 * (b + b_next) + s_w * normal3(gyro), kGyroDt);
    b = b_next;
    const double t = (i + 1) * kGyroDt;
    const Mat3 R = R0 * kt::expq(omega * t);
    if ((i + 1) % per_update == 0) f.update(R * kt::expq(kTrackerSigma * normal3(tracker)), R_nu);
    if (next < checkpoints.size() && std::abs(t - checkpoints[next]) < 1e-9) {
      Vec6 e;
      e.head<3>() = so3::log(f.attitude().transpose() * R);
      e.tail<3>() = b - f.bias();
      out.nees.push_back(e.dot(f.covariance().ldlt().solve(e)));
      ++next;
    }
  }
  out.bias_err = b - f.bias();
  out.bias_sigma = f.covariance().bottomRightCorner<3, 3>().diagonal().cwiseSqrt();
  return out;
}

}  // namespace

// Phi is the flow of d(dtheta)/dt = -w x dtheta - db over dt, against 2000
// classical Runge-Kutta steps of it.
TEST(Mekf, TransitionIsTheFlowOfTheErrorDynamics) {
  kt::Rng rng = kt::makeRng(1301);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const Vec3 w = kt::randomInBall(rng, 2.0);
    const double dt = kt::uniform(rng, 0.01, 1.0);
    Vec6 x;
    x << kt::randomInBall(rng, 1.0), kt::randomInBall(rng, 1.0);
    const auto f = [&](const Vec6& y) {
      Vec6 d = Vec6::Zero();
      d.head<3>() = -w.cross(y.head<3>()) - y.tail<3>();
      return d;
    };
    Vec6 y = x;
    const int n = 2000;
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {
      const Vec6 k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
      y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    worst = std::max(worst, (mekfTransition(w, dt) * x - y).norm());
  }
  kt::report("MEKF Phi vs integrated error flow", worst);
  EXPECT_LT(worst, 1e-12);
}

// Over 50 seeded runs the mean NEES at each checkpoint lies within the
// two-sided 95 % chi-square bounds of 6 x 50 degrees of freedom, and the
// bias error ends within 3 sigma on every axis of every run.
TEST(Mekf, IsConsistentOverFiftyRuns) {
  const std::vector<double> checkpoints = {10.0, 60.0, 120.0, 300.0};
  constexpr int kRuns = 50;
  std::vector<double> mean(checkpoints.size(), 0.0);
  int outside_3sigma = 0;
  for (int k = 0; k < kRuns; ++k) {
    const RunResult r = run(static_cast<std::uint64_t>(k), 300.0, checkpoints);
    ASSERT_EQ(r.nees.size(), checkpoints.size());
    for (std::size_t c = 0; c < checkpoints.size(); ++c) mean[c] += r.nees[c] / kRuns;
    for (int j = 0; j < 3; ++j) outside_3sigma += std::abs(r.bias_err[j]) > 3.0 * r.bias_sigma[j];
  }
  const double lo = chi2Quantile(6.0 * kRuns, -1.959964) / kRuns, hi = chi2Quantile(6.0 * kRuns, 1.959964) / kRuns;
  for (std::size_t c = 0; c < checkpoints.size(); ++c) {
    std::printf("[ accuracy ] MEKF mean NEES at t = %5.0f s: %.3f (95 %% bounds %.3f .. %.3f)\n", checkpoints[c],
                mean[c], lo, hi);
    EXPECT_GT(mean[c], lo) << "t = " << checkpoints[c];
    EXPECT_LT(mean[c], hi) << "t = " << checkpoints[c];
  }
  // 150 bias components, each outside 3 sigma with probability 0.27 %.
  EXPECT_LE(outside_3sigma, 2);
}

// Blind (no tracker), at rest: the covariance grows as the gyro model says,
// exactly, since Phi and Q are exact at zero rate.
TEST(Mekf, BlindTheCovarianceGrowsAsTheGyroModelPredicts) {
  const double s_a0 = 1e-4, s_b0 = 1e-6;  // [rad], [rad/s]
  Mat6 P0 = Mat6::Zero();
  P0.topLeftCorner<3, 3>() = s_a0 * s_a0 * Mat3::Identity();
  P0.bottomRightCorner<3, 3>() = s_b0 * s_b0 * Mat3::Identity();
  const GyroNoise g{1e-5, 1e-8};
  Mekf f(Mat3::Identity(), Vec3::Zero(), P0, g);
  double worst = 0.0;
  for (int i = 1; i <= 36000; ++i) {  // an hour at 10 Hz
    f.propagate(Vec3::Zero(), 0.1);
    if (i % 3600 != 0) continue;
    const double t = 0.1 * i;
    const double expect = s_a0 * s_a0 + s_b0 * s_b0 * t * t + g.sigma_v * g.sigma_v * t +
                          g.sigma_u * g.sigma_u * t * t * t / 3.0;
    worst = std::max(worst, std::abs(f.covariance()(0, 0) - expect) / expect);
    const double expect_b = s_b0 * s_b0 + g.sigma_u * g.sigma_u * t;
    worst = std::max(worst, std::abs(f.covariance()(3, 3) - expect_b) / expect_b);
  }
  kt::report("blind MEKF: P_aa, P_bb against the gyro model (relative)", worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(f.attitudeSigmaMax(), std::sqrt(f.covariance()(0, 0)), 1e-15);
}

// ---- the sensor models (dynamics/sensors.hpp) ----------------------------------

// The noise is what the data sheet says. Angle random walk: the angle a
// gyro at rest integrates over T has the standard deviation ARW sqrt(T);
// rate random walk: its bias moves by RRW sqrt(T). Over 1000 runs of 100 s
// at 10 Hz, 3000 axes, each estimate is within 3 of its own sampling
// errors, sqrt(1 / (2 n)) relative.
TEST(Sensors, TheGyroNoiseIsItsDataSheets) {
  const double arw = 0.15, rrw = 2.0;  // [deg/sqrt(h)], [deg/h/sqrt(h)]
  const GyroNoise noise = gyroNoiseFromSpec(arw, rrw);
  EXPECT_DOUBLE_EQ(noise.sigma_v, 0.15 * std::numbers::pi / 180.0 / 60.0);
  constexpr int kRuns = 1000, kSamples = 1000;
  const double dt = 0.1, T = kSamples * dt, hours = T / 3600.0;
  // RRW: the true bias after T.
  double angle_var = 0.0, bias_var = 0.0;
  for (int k = 0; k < kRuns; ++k) {
    RunRng rng(7, static_cast<std::uint64_t>(k), 1);
    GyroSim gyro(noise, Vec3::Zero(), dt);
    for (int i = 0; i < kSamples; ++i) gyro.sample(Vec3::Zero(), rng);
    bias_var += gyro.bias().squaredNorm() / (3.0 * kRuns);
  }
  const double rrw_measured = std::sqrt(bias_var) * 180.0 / std::numbers::pi * 3600.0 / std::sqrt(hours);  // [deg/h/sqrt(h)]
  std::printf("[ accuracy ] gyro RRW measured %.4f deg/h/sqrt(h), spec %.4f\n", rrw_measured, rrw);
  EXPECT_NEAR(rrw_measured / rrw, 1.0, 3.0 / std::sqrt(2.0 * 3 * kRuns));
  // ARW: the integrated angle of a gyro without bias, turning at 0.01 rad/s.
  const GyroNoise white = gyroNoiseFromSpec(arw, 0.0);
  for (int k = 0; k < kRuns; ++k) {
    RunRng rng(7, static_cast<std::uint64_t>(k), 2);
    GyroSim gyro(white, Vec3::Zero(), dt);
    Vec3 angle = Vec3::Zero();
    for (int i = 0; i < kSamples; ++i) angle += dt * gyro.sample(Vec3(0.01, 0, 0), rng);
    angle.x() -= 0.01 * T;  // the true rotation
    angle_var += angle.squaredNorm() / (3.0 * kRuns);
  }
  const double arw_measured = std::sqrt(angle_var) * 180.0 / std::numbers::pi / std::sqrt(hours);  // [deg/sqrt(h)]
  std::printf("[ accuracy ] gyro ARW measured %.4f deg/sqrt(h), spec %.4f\n", arw_measured, arw);
  EXPECT_NEAR(arw_measured / arw, 1.0, 3.0 / std::sqrt(2.0 * 3 * kRuns));
}

// The tracker's error, seen in its own frame, has the configured spreads
// across and about the boresight and the configured misalignment as its
// mean; within the Sun exclusion it gives nothing, and takes its draws
// all the same.
TEST(Sensors, TheTrackerNoiseIsItsSpecAndItGoesBlindNearTheSun) {
  StarTrackerSpec spec;
  spec.boresight_B = Vec3(0.0, 0.6, 0.8);
  spec.sigma_cross = 5.0 * kArcsec;
  spec.sigma_about = 40.0 * kArcsec;
  spec.bias_B = Vec3(2e-5, -1e-5, 0.0);
  spec.sun_exclusion = 30.0 * std::numbers::pi / 180.0;
  spec.sun_N = Vec3(1.0, 0.0, 0.0);
  const StarTrackerSim st(spec);
  const Mat3 R = kt::expq(Vec3(0.3, -0.2, 0.1));
  // The tracker's frame: z its boresight, x and y any two axes across it.
  const Vec3 g = spec.boresight_B, x = g.cross(Vec3::UnitX()).normalized(), y = g.cross(x);
  ASSERT_GT(std::acos((R * g).dot(spec.sun_N)), spec.sun_exclusion) << "the case must see";
  RunRng rng(3, 0, 0);
  constexpr int kN = 20000;
  Vec3 mean = Vec3::Zero();
  double var_x = 0.0, var_y = 0.0, var_z = 0.0;
  const Mat3 bias = kt::expq(spec.bias_B);
  for (int i = 0; i < kN; ++i) {
    const std::optional<Mat3> m = st.measure(R, rng);
    ASSERT_TRUE(m.has_value());
    mean += so3::log(R.transpose() * *m) / kN;
    const Vec3 nu = so3::log(bias.transpose() * R.transpose() * *m);
    var_x += nu.dot(x) * nu.dot(x) / kN, var_y += nu.dot(y) * nu.dot(y) / kN, var_z += nu.dot(g) * nu.dot(g) / kN;
  }
  const double tol = 3.0 * std::sqrt(2.0 / kN);  // relative, for a variance's square root: half of it, so generous
  EXPECT_NEAR(std::sqrt(var_x) / spec.sigma_cross, 1.0, tol);
  EXPECT_NEAR(std::sqrt(var_y) / spec.sigma_cross, 1.0, tol);
  EXPECT_NEAR(std::sqrt(var_z) / spec.sigma_about, 1.0, tol);
  EXPECT_LT((mean - spec.bias_B).norm(), 4.0 * spec.sigma_about / std::sqrt(kN));
  std::printf("[ accuracy ] tracker sigma across %.3f, %.3f and about %.3f arcsec (spec 5, 5, 40)\n",
              std::sqrt(var_x) / kArcsec, std::sqrt(var_y) / kArcsec, std::sqrt(var_z) / kArcsec);
  EXPECT_LT((st.noiseCovariance() - (spec.sigma_cross * spec.sigma_cross * (x * x.transpose() + y * y.transpose()) +
                                     spec.sigma_about * spec.sigma_about * g * g.transpose()))
                .norm(),
            1e-24);
  // Turned so that the boresight is 10 deg from the Sun: blind, and the
  // stream moves on as if it had measured.
  const Vec3 b = R * g;
  const Vec3 k = b.cross(spec.sun_N).normalized();
  const Mat3 near_sun = kt::expq((angleBetween(b, spec.sun_N) - 10.0 * std::numbers::pi / 180.0) * k) * R;
  RunRng a(5, 0, 0), c(5, 0, 0);
  EXPECT_FALSE(st.measure(near_sun, a).has_value());
  EXPECT_TRUE(st.measure(R, c).has_value());
  EXPECT_EQ(a.next(), c.next());
}
