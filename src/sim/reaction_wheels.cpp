// The wheel model and its limit chain (dynamics/reaction_wheels.hpp).

#include "keepout/dynamics/reaction_wheels.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace keepout {

namespace {

double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

void check(bool ok, int i, const char* what) {
  if (!ok) throw std::invalid_argument(fmt::format("wheel {}: {}", i + 1, what));
}

}  // namespace

WheelArray WheelArray::make(const std::vector<WheelSpec>& wheels) {
  const int n = static_cast<int>(wheels.size());
  if (n < 1 || n > kMaxWheels)
    throw std::invalid_argument(fmt::format("a wheel set has 1 to {} wheels, not {}", kMaxWheels, n));
  WheelArray w;
  w.n_ = n;
  w.spec_ = wheels;
  w.G_.resize(3, n);
  w.P_.setZero(n, 3);
  w.n_null_.setZero(n);
  for (int i = 0; i < n; ++i) {
    const WheelSpec& s = wheels[static_cast<std::size_t>(i)];
    check(std::abs(s.axis_B.norm() - 1.0) <= tol::kUnitNorm, i, "the spin axis must be a unit vector");
    check(s.spin_inertia > 0.0 && std::isfinite(s.spin_inertia), i, "spin_inertia must be > 0");
    check(s.max_torque > 0.0 && std::isfinite(s.max_torque), i, "max_torque must be > 0");
    check(s.max_speed > 0.0 && std::isfinite(s.max_speed), i, "max_speed must be > 0");
    check(s.min_torque >= 0.0 && s.min_torque < s.max_torque, i, "min_torque must be in [0, max_torque)");
    check(s.max_power > 0.0, i, "max_power must be > 0");
    check(s.viscous >= 0.0 && s.coulomb >= 0.0 && s.stribeck >= 0.0, i, "friction coefficients must be >= 0");
    check(s.stribeck_speed > 0.0, i, "stribeck_speed must be > 0");
    check(std::abs(s.initial_speed) <= s.max_speed, i, "|initial_speed| must be <= max_speed");
    w.G_.col(i) = s.axis_B;
    if (!s.failed) ++w.working_;
  }
  // The working axes: G_a (failed columns zero) must span R^3.
  WheelAxes Ga = w.G_;
  for (int i = 0; i < n; ++i)
    if (wheels[static_cast<std::size_t>(i)].failed) Ga.col(i).setZero();
  const Mat3 GGt = Ga * Ga.transpose();
  const double eig_min = Eigen::SelfAdjointEigenSolver<Mat3>(GGt, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (!(eig_min > tol::kWheelSpan))
    throw std::invalid_argument(fmt::format(
        "the working wheels' spin axes do not span 3-D space (smallest eigenvalue of G G^T = {:.3g}, needs > {:g}): "
        "add a wheel off their plane, or fail fewer",
        eig_min, tol::kWheelSpan));
  w.P_ = Ga.transpose() * GGt.inverse();
  // One redundant working wheel: the null vector from the cofactors of G_a.
  if (w.working_ == 4) {
    int cols[4], k = 0;
    for (int i = 0; i < n; ++i)
      if (!wheels[static_cast<std::size_t>(i)].failed) cols[k++] = i;
    for (int j = 0; j < 4; ++j) {
      Mat3 m;
      for (int c = 0, d = 0; c < 4; ++c)
        if (c != j) m.col(d++) = Ga.col(cols[c]);
      w.n_null_[cols[j]] = ((j % 2 == 0) ? 1.0 : -1.0) * m.determinant();
    }
    w.n_null_.normalize();
  }
  return w;
}

Mat3 WheelArray::spinInertiaB() const {
  Mat3 m = Mat3::Zero();
  for (int i = 0; i < n_; ++i) m += wheel(i).spin_inertia * G_.col(i) * G_.col(i).transpose();
  return m;
}

WheelVec WheelArray::momentum(const WheelVec& Omega, const Vec3& omega_B) const {
  WheelVec h(n_);
  for (int i = 0; i < n_; ++i) h[i] = wheel(i).spin_inertia * (G_.col(i).dot(omega_B) + Omega[i]);
  return h;
}

WheelVec WheelArray::speed(const WheelVec& h, const Vec3& omega_B) const {
  WheelVec Om(n_);
  for (int i = 0; i < n_; ++i) Om[i] = h[i] / wheel(i).spin_inertia - G_.col(i).dot(omega_B);
  return Om;
}

WheelVec WheelArray::initialSpeed() const {
  WheelVec Om(n_);
  for (int i = 0; i < n_; ++i) Om[i] = wheel(i).initial_speed;
  return Om;
}

WheelVec WheelArray::friction(const WheelVec& Omega, double T) const {
  WheelVec f(n_);
  for (int i = 0; i < n_; ++i) {
    const WheelSpec& s = wheel(i);
    const double Om = Omega[i];
    const double x = Om / s.stribeck_speed;
    const double mag = s.viscous * std::abs(Om) + s.coulomb + s.stribeck * std::exp(-x * x);
    const double cap = s.spin_inertia * std::abs(Om) / T;
    f[i] = -sgn(Om) * std::min(mag, cap);
  }
  return f;
}

double WheelArray::torqueBound(int i, double Omega_i) const {
  const WheelSpec& s = wheel(i);
  return std::isfinite(s.max_power) && Omega_i != 0.0 ? std::min(s.max_torque, s.max_power / std::abs(Omega_i))
                                                      : s.max_torque;
}

void WheelArray::speedBounds(int i, double Omega_i, double f_i, double T, double& u_lo, double& u_hi) const {
  const WheelSpec& s = wheel(i);
  u_hi = s.spin_inertia * (s.max_speed - Omega_i) / T - f_i;
  u_lo = -s.spin_inertia * (s.max_speed + Omega_i) / T - f_i;
}

void WheelArray::motorInterval(int i, double Omega_i, double f_i, double T, double& lo, double& hi) const {
  if (wheel(i).failed) {
    lo = hi = 0.0;
    return;
  }
  const double m = torqueBound(i, Omega_i);
  // The speed at the end of the hold, Omega + (u + f) T / J_s, kept within
  // +-max_speed. A wheel the body's rotation has carried past the limit is
  // braked back (u_hi < 0), within the torque limit.
  double u_lo = 0.0, u_hi = 0.0;  // set by speedBounds
  speedBounds(i, Omega_i, f_i, T, u_lo, u_hi);
  hi = std::clamp(u_hi, -m, m);
  lo = std::clamp(u_lo, -m, m);
}

WheelVec WheelArray::limit(const WheelVec& u_cmd, const WheelVec& Omega, const WheelVec& f, double T,
                           WheelLimitFlags* flags) const {
  WheelVec u(n_);
  WheelLimitFlags fl;
  for (int i = 0; i < n_; ++i) {
    const WheelSpec& s = wheel(i);
    if (s.failed) {
      u[i] = 0.0;
      continue;
    }
    double x = u_cmd[i];
    // 1. the torque limit
    if (std::abs(x) > s.max_torque) {
      x = std::clamp(x, -s.max_torque, s.max_torque);
      fl.torque = true;
    }
    // 2. the dead band
    if (std::abs(x) < s.min_torque) x = 0.0;
    // 3. the power limit
    if (std::abs(x * Omega[i]) > s.max_power) {
      x = sgn(x) * s.max_power / std::abs(Omega[i]);
      fl.torque = true;
    }
    // 4. the speed cut (motorInterval's speed bounds), within the torque limit
    double u_lo = 0.0, u_hi = 0.0;  // set by speedBounds
    speedBounds(i, Omega[i], f[i], T, u_lo, u_hi);
    if (x > u_hi) {
      x = std::max(u_hi, -s.max_torque);
      fl.speed = true;
    } else if (x < u_lo) {
      x = std::min(u_lo, s.max_torque);
      fl.speed = true;
    }
    u[i] = x;
  }
  if (flags) *flags = fl;
  return u;
}

}  // namespace keepout
