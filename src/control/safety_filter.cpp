#include "keepout/control/safety_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "keepout/tolerances.hpp"

namespace keepout {

ConeApproach coneApproach(const ConeSet& cones_N, int i, double buffer_rad, const AttitudeState& x) {
  ConeApproach k;
  const Cone& cone = cones_N[i];
  const Vec3& g = cones_N.boresight();
  const Vec3 y_B = x.R_NB.transpose() * cone.axis;
  const Vec3 c = g.cross(y_B);  // |c| = sin(phi)
  const double s = c.norm();
  k.cos_phi = g.dot(y_B);
  k.sin_phi = s;
  k.phi = std::atan2(s, k.cos_phi);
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

double stoppingAngle(const Mat3& inertia_B, const Vec3& omega_BN_B, const BrakingEnvelope& env) {
  const double brake = env.guaranteedBrake();
  if (!(brake > 0.0)) return std::numeric_limits<double>::infinity();
  if (!std::isfinite(brake)) return 0.0;
  return 0.5 * omega_BN_B.dot(inertia_B * omega_BN_B) / brake;  // E / (U_bar - d_bar)   (S3) [rad]
}

double brakingBarrier(const ConeSet& cones_N, const Mat3& inertia_B, const BrakingEnvelope& env,
                      double buffer_rad, const AttitudeState& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<double>::infinity();
  const double stop = stoppingAngle(inertia_B, x.omega_BN_B, env);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
    const double h = coneApproach(cones_N, i, buffer_rad, x).delta - stop;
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

namespace {

// argmin |u - u_nom|^2 over the box |u_k| <= U_k and w . u <= row (S6),
// given that clamp(u_nom) violates the row and the box's smallest power
// -U . |w| meets it. The minimiser is u(mu) = clamp(u_nom - mu w) for the
// mu > 0 where w . u(mu) = row: w . u(mu) is continuous, piecewise linear
// and non-increasing in mu, with its kinks where a component reaches a bound.
// The kinks and the power at each depend on u_nom, U and w only, so the
// filter's passes with tighter rows share them: they are formed once, and
// the powers as the walks first need them.
class BoxRowPath {
 public:
  BoxRowPath(const Vec3& u_nom, const Vec3& U, const Vec3& w) : u_nom_(u_nom), U_(U), w_(w) {
    for (int a = 0; a < 3; ++a) {
      if (w[a] == 0.0) continue;
      for (const double bound : {-U[a], U[a]}) {
        const double m = (u_nom[a] - bound) / w[a];
        if (!(m > 0.0)) continue;
        int j = ++n_mu_;  // insertion sort into mu_[1 .. 6]
        for (; j > 1 && mu_[static_cast<std::size_t>(j - 1)] > m; --j)
          mu_[static_cast<std::size_t>(j)] = mu_[static_cast<std::size_t>(j - 1)];
        mu_[static_cast<std::size_t>(j)] = m;
      }
    }
  }

  Vec3 project(double row) {
    // p is linear on each segment, so the crossing is the interpolation of
    // the segment's end values (p_lo > row >= p_hi).
    double m_lo = 0.0, p_lo = power(0);
    for (int j = 1; j <= n_mu_; ++j) {
      const double m_hi = mu_[static_cast<std::size_t>(j)];
      const double p_hi = power(j);
      if (p_hi <= row) return at(m_lo + (p_lo - row) * (m_hi - m_lo) / (p_lo - p_hi));
      m_lo = m_hi;
      p_lo = p_hi;
    }
    // Past the last kink every component with w_a != 0 is at its braking
    // bound: p is the box's smallest power, which meets the row.
    return at(m_lo);
  }

 private:
  Vec3 at(double m) const { return Vec3((u_nom_ - m * w_).cwiseMax(-U_).cwiseMin(U_)); }
  // w . u at mu_[j]: mu = 0 (j = 0) or the j-th kink, formed once.
  double power(int j) {
    while (n_p_ <= j) {
      p_[static_cast<std::size_t>(n_p_)] = w_.dot(at(mu_[static_cast<std::size_t>(n_p_)]));
      ++n_p_;
    }
    return p_[static_cast<std::size_t>(j)];
  }

  const Vec3 u_nom_, U_, w_;
  std::array<double, 7> mu_{};  // mu_[0] = 0, then the kinks in increasing order
  std::array<double, 7> p_{};
  int n_mu_ = 0, n_p_ = 0;
};

// argmin u^T H u / 2 + c^T u over the box |u_k| <= U_k, H symmetric
// positive-definite (S7). Exact: each component is free, at -U_k or at +U_k;
// the one pattern whose free part solves H u = -c inside the box, with the
// gradient H u + c pointing out of the box at every bound, is the minimiser.
// The patterns are tried in a fixed order, so ties resolve deterministically.
Vec3 minimiseOverBox(const Mat3& H, const Mat3& H_inv, const Vec3& c, const Vec3& U) {
  const auto kkt = [&](const Vec3& u) {
    const Vec3 Hu = H * u;
    const Vec3 grad = Hu + c;
    for (int a = 0; a < 3; ++a) {
      const bool lower = u[a] == -U[a], upper = u[a] == U[a];
      if ((lower && grad[a] < 0.0) || (upper && grad[a] > 0.0)) return false;
      if (!lower && !upper && std::abs(grad[a]) > 1e-12 * (std::abs(c[a]) + std::abs(Hu[a]))) return false;
    }
    return true;
  };
  // The clipped unconstrained minimiser is exact when H is diagonal (the
  // usual principal-axes inertia): try it before the patterns.
  const Vec3 clipped = (-(H_inv * c)).cwiseMax(-U).cwiseMin(U);
  if (kkt(clipped)) return clipped;
  Vec3 best = clipped;
  for (int code = 0; code < 27; ++code) {
    int state[3];  // 0 free, 1 at -U, 2 at +U
    for (int a = 0, r = code; a < 3; ++a, r /= 3) state[a] = r % 3;
    Vec3 u = Vec3::Zero();
    int free_idx[3], n_free = 0;
    for (int a = 0; a < 3; ++a) {
      if (state[a] == 0) free_idx[n_free++] = a;
      else u[a] = state[a] == 1 ? -U[a] : U[a];
    }
    if (n_free > 0) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> Hff(n_free, n_free);
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> rhs(n_free);
      for (int i = 0; i < n_free; ++i) {
        rhs[i] = -c[free_idx[i]];
        for (int a = 0; a < 3; ++a)
          if (state[a] != 0) rhs[i] -= H(free_idx[i], a) * u[a];
        for (int j = 0; j < n_free; ++j) Hff(i, j) = H(free_idx[i], free_idx[j]);
      }
      const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> uf = Hff.ldlt().solve(rhs);
      bool inside = true;
      for (int i = 0; i < n_free; ++i) {
        inside = inside && uf[i] >= -U[free_idx[i]] && uf[i] <= U[free_idx[i]];
        u[free_idx[i]] = uf[i];
      }
      if (!inside) continue;
    }
    const Vec3 grad = H * u + c;
    bool optimal = true;
    for (int a = 0; a < 3; ++a)
      optimal = optimal && (state[a] != 1 || grad[a] >= 0.0) && (state[a] != 2 || grad[a] <= 0.0);
    if (optimal) return u;
  }
  return best;  // rounding left no pattern exactly optimal: the clipped unconstrained minimiser
}

}  // namespace

void SafetyFilter::makeExact(ConeTerms& k, double stop) const {
  k.h = std::atan2(k.sin_phi, k.cos_phi) - k.half_angle - cfg_.buffer_rad - stop;
  k.exact = true;
}

double SafetyFilter::powerLimit(const AttitudeState& x, ConeTerms* cones, double torque_norm, double h_w,
                                double stop) const {
  const double wn = x.omega_BN_B.norm();
  const double d_bar = env_.disturbance_bound;
  // Bounds over one hold period with |u| <= torque_norm (S5): |omega|
  // stays below w_up and |d omega/dt| below wdot_up. With wheels, |G h|
  // grows by at most T (|u| + d_bar) over the period (S8).
  const double h_up = env_.stored_momentum ? h_w + T_ * (torque_norm + d_bar) : 0.0;
  const auto accel = [&](double rate) {
    return (torque_norm + d_bar + half_spread_ * rate * rate + rate * h_up) / lambda_min_;
  };
  double w_up = wn + 2.0 * T_ * accel(wn);
  double wdot_up = accel(w_up);
  for (int it = 0; it < 8 && wn + T_ * wdot_up > w_up; ++it) {
    w_up = wn + 2.0 * T_ * wdot_up;
    wdot_up = accel(w_up);
  }
  const double nu_energy = 0.5 * T_ * wdot_up * (torque_norm + d_bar) / brake_;
  // phi moves by at most r = T w_up in a period; |cot| over [phi - r, phi + r]
  // is largest at an end, and unbounded if the window reaches 0 or pi,
  // where the crude bound w_up - v takes over.
  const double r = T_ * w_up;
  double sr = 0.0, cr = 1.0;
  if (r < 1e-2) {
    // The series to r^5 and r^6: the next terms are below r^7 / 5040 < 2e-18,
    // under half an ulp of 1. Cheaper than sincos on the common step.
    const double r2 = r * r;
    sr = r * (1.0 - r2 / 6.0 * (1.0 - r2 / 20.0));
    cr = 1.0 - r2 / 2.0 * (1.0 - r2 / 12.0 * (1.0 - r2 / 30.0));
  } else {
    ::sincos(r, &sr, &cr);
  }
  double row = std::numeric_limits<double>::infinity();
  // The exact cones first, then the others: a cone whose term is bounded
  // below, brake (alpha H_lb - nu_energy - w_up) (nu <= nu_energy + w_up - v),
  // clear of the row so far cannot lower it and is skipped. The slack
  // covers the rounding of the two expressions, so the row is unchanged.
  for (int pass = 0; pass < 2; ++pass)
  for (int i = 0; i < cones_N_.size(); ++i) {
    ConeTerms& k = cones[i];
    if (k.exact != (pass == 0)) continue;
    if (!k.exact) {
      const double lb = brake_ * (cfg_.alpha * k.h - nu_energy - w_up);
      const double slack = 1e-12 * brake_ * (cfg_.alpha * std::abs(k.h) + nu_energy + w_up) + 1e-300;
      if (lb > row + slack) continue;
      makeExact(k, stop);
    }
    double cot_up = std::numeric_limits<double>::infinity();
    const double s_lo = k.sin_phi * cr - k.cos_phi * sr, s_hi = k.sin_phi * cr + k.cos_phi * sr;
    if (r < 0.5 * M_PI && s_lo > 0.0 && s_hi > 0.0)
      cot_up = std::max(std::abs(k.cos_phi * cr + k.sin_phi * sr) / s_lo, std::abs(k.cos_phi * cr - k.sin_phi * sr) / s_hi);
    const double vdot_up = wdot_up + w_up * w_up * (0.5 + cot_up);
    const double nu = nu_energy + std::min(0.5 * T_ * vdot_up, w_up - k.v);
    row = std::min(row, brake_ * (cfg_.alpha * k.h - k.v - nu));
  }
  return row - wn * d_bar;
}

SafetyStep SafetyFilter::apply(const AttitudeState& x, const Vec3& tau_nom_B, double h_w) const {
  SafetyStep out;
  const Vec3& U = env_.max_torque_B;
  const Vec3& w = x.omega_BN_B;
  const Vec3 u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);  // the box projection (S6, mu = 0)
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (cones_N_.empty()) return out;

  ConeTerms cones[kMaxCones];  // filled for i < cones_N_.size()
  const double stop = stoppingAngle(J_B_, w, env_);
  const Vec3& g = cones_N_.boresight();
  int lowest = 0;  // the cone of the smallest lower bound
  for (int i = 0; i < cones_N_.size(); ++i) {
    // coneApproach's geometry without its atan2 (S1).
    const Vec3 y_B = x.R_NB.transpose() * cones_N_[i].axis;
    const Vec3 c = g.cross(y_B);
    ConeTerms& k = cones[i];
    k.sin_phi = c.norm();
    k.cos_phi = g.dot(y_B);
    k.half_angle = cones_N_[i].half_angle;
    k.exact = false;
    if (k.sin_phi > tol::kSafetyAxisSin) {
      k.v = w.dot(Vec3(c / k.sin_phi));
      // phi >= asin(sin phi) >= sin phi below pi/2, and >= pi/2 above; the
      // relative slack keeps the bound below the computed H_i.
      const double phi_lb = k.cos_phi > 0.0 ? k.sin_phi : 0.5 * M_PI;
      const double off = k.half_angle + cfg_.buffer_rad + stop;
      k.h = (phi_lb - off) - 1e-12 * (phi_lb + std::abs(off)) - 1e-300;
    } else {
      k.v = coneApproach(cones_N_, i, cfg_.buffer_rad, x).v;
      makeExact(k, stop);
    }
    if (k.h < cones[lowest].h) lowest = i;
  }
  // h_min and its cone, exactly: every cone whose bound reaches the
  // smallest exact H_i so far is made exact (ties go to the lower index,
  // as in brakingBarrier).
  // cppcheck-suppress uninitvar ; the set is not empty (returned above), so the loop filled cones[0 .. size)
  if (!cones[lowest].exact) makeExact(cones[lowest], stop);
  out.h_min = cones[lowest].h;
  out.cone = lowest;
  for (int i = 0; i < cones_N_.size(); ++i) {
    ConeTerms& k = cones[i];
    if (!k.exact && k.h <= out.h_min) makeExact(k, stop);
    if (k.exact && (k.h < out.h_min || (k.h == out.h_min && i < out.cone))) {
      out.h_min = k.h;
      out.cone = i;
    }
  }
  // The row's margin nu depends on how large the held torque is (S5). Try
  // the bound |clamp(tau_nom)| first, then the candidate's norm, then the
  // box's largest torque, which always holds: each answer is kept only if
  // its norm is within the bound its row was built with.
  double bound = u0.norm();
  double row = powerLimit(x, cones, bound, h_w, stop);
  if (w.dot(u0) <= row) return out;  // nothing binds: u0 (= tau_nom_B unless clipped)
  out.active = true;
  const double p_min = -U.dot(w.cwiseAbs());  // the box's smallest power omega . u
  BoxRowPath path(tau_nom_B, U, w);
  for (int pass = 0; pass < 3; ++pass) {
    if (p_min > row) break;
    const Vec3 u = path.project(row);
    if (u.norm() <= bound || pass == 2) {
      out.tau_B = u;
      return out;
    }
    // 5 % headroom: the tighter row moves the answer a little further, so
    // the second pass usually holds and the third (the box's |U|) is rare.
    bound = pass == 0 ? std::min(u_norm_, 1.05 * u.norm()) : u_norm_;
    row = powerLimit(x, cones, bound, h_w, stop);
  }
  // S7: no torque keeps the row. Apply the best braking torque: the one in
  // the box that maximises the critical cone's barrier at the end of the
  // period, predicted to second order in T.
  out.infeasible = true;
  const Vec3 n = coneApproach(cones_N_, out.cone, cfg_.buffer_rad, x).n_B;
  const Vec3 c = w / T_ + 0.5 * brake_ * (J_inv_B_ * n);
  out.tau_B = minimiseOverBox(J_inv_B_, J_B_, c, U);
  return out;
}

}  // namespace keepout
