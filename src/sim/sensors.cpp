#include "keepout/dynamics/sensors.hpp"

#include <numbers>
#include <cmath>

namespace keepout {

GyroNoise gyroNoiseFromSpec(double arw_deg_per_sqrt_h, double rrw_deg_per_h_per_sqrt_h) {
  constexpr double kRad = std::numbers::pi / 180.0;
  // deg/sqrt(h) = (pi/180) rad / 60 sqrt(s); deg/h/sqrt(h) = (pi/180) rad / 3600 s / 60 sqrt(s).
  return {arw_deg_per_sqrt_h * kRad / 60.0, rrw_deg_per_h_per_sqrt_h * kRad / (3600.0 * 60.0)};
}

Vec3 GyroSim::sample(const Vec3& mean_omega_BN_B, RunRng& rng) {
  const double sv = noise_.sigma_v, su = noise_.sigma_u;
  const Vec3 white(rng.normal(), rng.normal(), rng.normal());
  const Vec3 step(rng.normal(), rng.normal(), rng.normal());
  const Vec3 next = bias_B_ + (su * std::sqrt(dt_)) * step;
  Vec3 out = mean_omega_BN_B + 0.5 * (bias_B_ + next) + std::sqrt(sv * sv / dt_ + su * su * dt_ / 12.0) * white;
  bias_B_ = next;
  return out;
}

StarTrackerSim::StarTrackerSim(const StarTrackerSpec& spec) : spec_(spec), bias_(so3::exp(spec.bias_B)) {
  const Vec3 g = spec.boresight_B;
  // Any axis across g: the unit vector least aligned with it, made orthogonal.
  int k = 0;
  g.cwiseAbs().minCoeff(&k);
  const Vec3 a = (Vec3::Unit(k) - g[k] * g).normalized();
  C_B_.col(0) = a;
  C_B_.col(1) = g.cross(a);
  C_B_.col(2) = g;
  const Vec3 var(spec.sigma_cross * spec.sigma_cross, spec.sigma_cross * spec.sigma_cross,
                 spec.sigma_about * spec.sigma_about);
  R_nu_B_ = C_B_ * var.asDiagonal() * C_B_.transpose();
}

std::optional<Mat3> StarTrackerSim::measure(const Mat3& R_NB, RunRng& rng) const {
  const Vec3 n(rng.normal(), rng.normal(), rng.normal());
  const Vec3 nu = C_B_ * Vec3(spec_.sigma_cross * n.x(), spec_.sigma_cross * n.y(), spec_.sigma_about * n.z());
  if (spec_.sun_exclusion > 0.0 && angleBetween(Vec3(R_NB * spec_.boresight_B), spec_.sun_N) < spec_.sun_exclusion)
    return std::nullopt;
  return Mat3(R_NB * bias_ * so3::exp(nu));
}

}  // namespace keepout
