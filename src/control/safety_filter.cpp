#include "keepout/control/safety_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// The geometry of one cone at one state (docs/safety.md, S1).
struct ConeKinematics {
  double phi = 0.0;        // angle from the boresight to the axis [rad]
  double delta = 0.0;      // phi - theta - beta [rad]
  double v = 0.0;          // closing speed -d(phi)/dt = omega . n [rad/s]
  Vec3 n_B = Vec3::Zero(); // unit normal of the great circle through g and y, body frame [-]
};

ConeKinematics coneKinematics(const ConeSet& cones_N, int i, double buffer_rad, const AttitudeState& x) {
  ConeKinematics k;
  const Cone& cone = cones_N[i];
  const Vec3& g = cones_N.boresight();
  const Vec3 y_B = x.R_NB.transpose() * cone.axis;
  const Vec3 c = g.cross(y_B);  // |c| = sin(phi)
  const double s = c.norm();
  k.phi = std::atan2(s, g.dot(y_B));
  k.delta = k.phi - cone.half_angle - buffer_rad;
  if (s > tol::kSafetyAxisSin) {
    k.n_B = c / s;
    k.v = x.omega_BN_B.dot(k.n_B);
  } else {
    // g is (anti)parallel to the axis: every direction leads toward the
    // edge, so the closing speed is the boresight's whole speed |omega x g|.
    const Vec3 w_perp = x.omega_BN_B - x.omega_BN_B.dot(g) * g;
    k.v = w_perp.norm();
    k.n_B = k.v > 0.0 ? Vec3(w_perp / k.v) : Vec3(g.unitOrthogonal());
  }
  return k;
}

double stoppingAngle(const Mat3& J_B, const Vec3& w_B, double brake) {
  return 0.5 * w_B.dot(J_B * w_B) / brake;  // E / (U_bar - d_bar)   (S3) [rad]
}

}  // namespace

double brakingBarrier(const ConeSet& cones_N, const Mat3& inertia_B, const BrakingEnvelope& env,
                      double buffer_rad, const AttitudeState& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<double>::infinity();
  const double brake = env.guaranteedBrake();
  double stop = 0.0;
  if (!(brake > 0.0)) stop = std::numeric_limits<double>::infinity();
  else if (std::isfinite(brake)) stop = stoppingAngle(inertia_B, x.omega_BN_B, brake);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
    const double h = coneKinematics(cones_N, i, buffer_rad, x).delta - stop;
    if (h < best || (cone && *cone < 0)) {
      best = h;
      if (cone) *cone = i;
    }
  }
  return best;
}

SafetyFilter SafetyFilter::make(const SafetyConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                const BrakingEnvelope& env, double control_period) {
  if (!env.max_torque_B.allFinite() || !(env.max_torque_B.minCoeff() > 0.0))
    throw std::invalid_argument(
        "the safety filter needs a finite torque box with every component > 0: set [actuator] max_torque");
  if (!(env.guaranteedBrake() > 0.0))
    throw std::invalid_argument("the safety filter needs min_k max_torque_k > disturbance.bound (the braking left "
                                "after the worst disturbance): raise [actuator] max_torque or lower "
                                "[disturbance] bound");
  if (!(control_period > 0.0)) throw std::invalid_argument("the safety filter needs control_period > 0");
  if (!(cfg.alpha > 0.0 && cfg.alpha * control_period <= 1.0))
    throw std::invalid_argument("safety.alpha must be in (0, 1/control_period]");
  if (!(cfg.buffer_rad >= 0.0)) throw std::invalid_argument("safety.buffer_deg must be >= 0");
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
    throw std::invalid_argument("the safety filter needs a symmetric positive-definite inertia");
  SafetyFilter f;
  f.cfg_ = cfg;
  f.cones_N_ = cones_N;
  f.J_B_ = inertia_B;
  f.J_inv_B_ = inertia_B.inverse();
  f.env_ = env;
  f.T_ = control_period;
  f.brake_ = env.guaranteedBrake();
  f.u_norm_ = env.max_torque_B.norm();
  f.lambda_min_ = eig.eigenvalues().minCoeff();
  f.half_spread_ = 0.5 * (eig.eigenvalues().maxCoeff() - f.lambda_min_);
  return f;
}

double SafetyFilter::barrier(const AttitudeState& x, int* cone) const {
  return brakingBarrier(cones_N_, J_B_, env_, cfg_.buffer_rad, x, cone);
}

SafetyStep SafetyFilter::apply(const AttitudeState& x, const Vec3& tau_nom_B) const {
  SafetyStep out;
  const Vec3& U = env_.max_torque_B;
  const Vec3& w = x.omega_BN_B;
  const Vec3 u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);  // the box projection (S6, mu = 0)
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (cones_N_.empty()) return out;

  const double wn = w.norm();
  const double d_bar = env_.disturbance_bound;
  const double stop = stoppingAngle(J_B_, w, brake_);
  // Bounds over one hold period (S5): the rate stays below w_up, the rate's
  // derivative below wdot_up.
  const auto accel = [&](double rate) { return (u_norm_ + d_bar + half_spread_ * rate * rate) / lambda_min_; };
  double w_up = wn + 2.0 * T_ * accel(wn);
  double wdot_up = accel(w_up);
  for (int it = 0; it < 8 && wn + T_ * wdot_up > w_up; ++it) {
    w_up = wn + 2.0 * T_ * wdot_up;
    wdot_up = accel(w_up);
  }
  const double nu_energy = 0.5 * T_ * wdot_up * (u_norm_ + d_bar) / brake_;

  double row = std::numeric_limits<double>::infinity();  // omega . u <= row   (S4)
  out.h_min = std::numeric_limits<double>::infinity();
  Vec3 n_crit = Vec3::Zero();
  for (int i = 0; i < cones_N_.size(); ++i) {
    const ConeKinematics k = coneKinematics(cones_N_, i, cfg_.buffer_rad, x);
    const double h = k.delta - stop;
    if (h < out.h_min || out.cone < 0) {
      out.h_min = h;
      out.cone = i;
      n_crit = k.n_B;
    }
    // |cot| over the angles phi can reach in one period; unbounded if that
    // window reaches 0 or pi, where the crude bound w_up - v takes over.
    const double reach = T_ * w_up;
    double cot_up = std::numeric_limits<double>::infinity();
    if (k.phi - reach > 0.0 && k.phi + reach < M_PI)
      cot_up = std::max(std::abs(1.0 / std::tan(k.phi - reach)), std::abs(1.0 / std::tan(k.phi + reach)));
    const double vdot_up = wdot_up + w_up * w_up * (0.5 + cot_up);
    const double nu = nu_energy + std::min(0.5 * T_ * vdot_up, w_up - k.v);
    row = std::min(row, brake_ * (cfg_.alpha * h - k.v - nu));
  }
  row -= wn * d_bar;

  const double p0 = w.dot(u0);
  if (p0 <= row) return out;  // nothing binds: u0 (= tau_nom_B unless clipped)
  out.active = true;

  // u(mu) = clamp(u0 - mu w) (S6): omega . u(mu) is continuous, piecewise
  // linear and non-increasing in mu; its minimum over the box is p_min.
  const double p_min = -U.dot(w.cwiseAbs());
  if (p_min > row) {
    // S7: no torque keeps the row. Apply the box vertex that maximises the
    // barrier's gain over the period to second order, for the critical cone.
    out.infeasible = true;
    const Vec3 c = T_ * w + 0.5 * T_ * T_ * brake_ * (J_inv_B_ * n_crit);
    for (int a = 0; a < 3; ++a) out.tau_B[a] = c[a] > 0.0 ? -U[a] : (c[a] < 0.0 ? U[a] : u0[a]);
    return out;
  }
  // The breakpoints of u(mu): where a component reaches its bound.
  std::array<double, 6> mu{};
  int n_mu = 0;
  for (int a = 0; a < 3; ++a) {
    if (w[a] == 0.0) continue;
    for (const double bound : {-U[a], U[a]}) {
      const double m = (tau_nom_B[a] - bound) / w[a];
      if (!(m > 0.0)) continue;
      int j = n_mu++;  // insertion sort: at most six values
      for (; j > 0 && mu[static_cast<std::size_t>(j - 1)] > m; --j)
        mu[static_cast<std::size_t>(j)] = mu[static_cast<std::size_t>(j - 1)];
      mu[static_cast<std::size_t>(j)] = m;
    }
  }
  const auto u_at = [&](double m) { return Vec3((tau_nom_B - m * w).cwiseMax(-U).cwiseMin(U)); };
  // Walk the segments; p is linear on each, so the crossing is the
  // interpolation of its end values (p_lo > row >= p_hi).
  double m_lo = 0.0, p_lo = p0;
  for (int j = 0; j < n_mu; ++j) {
    const double m_hi = mu[static_cast<std::size_t>(j)];
    const double p_hi = w.dot(u_at(m_hi));
    if (p_hi <= row) {
      out.tau_B = u_at(m_lo + (p_lo - row) * (m_hi - m_lo) / (p_lo - p_hi));
      return out;
    }
    m_lo = m_hi;
    p_lo = p_hi;
  }
  // Past the last breakpoint every component with w_a != 0 is at its
  // braking bound, so p = p_min <= row was met above; this is not reached.
  out.tau_B = u_at(m_lo);
  return out;
}

}  // namespace keepout
