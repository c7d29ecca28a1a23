#pragma once
// The nonsingular fixed-time sliding variable, eq. (sliding_surface):
//
//   S = e_w + beta1 f_p(e_r) + beta2 e_r |e_r|^(q-1)
//
//   f_p(e) = eps^(p-1) (2 - p - (1-p)|e|/eps) e     for |e| < eps
//          = e |e|^(p-1)                            for |e| >= eps   (C^1 at |e| = eps)
//
// and their derivatives along e_r, written as matrices so that
//   d f_p = M_p de        (D_p of the paper: D_p = M_p de_r/dt)
//   d(e |e|^(q-1)) = M_q de
//   M_p = eps^(p-1)(2-p-(1-p)|e|/eps) I - (1-p) eps^(p-2) e e^T/|e|   (|e| < eps)
//       = |e|^(p-1) (I + (p-1) e e^T/|e|^2)                           (|e| >= eps)
//       = (2-p) eps^(p-1) I                                           (e = 0)
//   M_q = |e|^(q-1) (I + (q-1) e e^T/|e|^2),  M_q(0) = 0 (q > 1).

#include <cmath>

#include "keepout/geometry/so3.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

struct SlidingGains {
  double beta1 = 0.05;    // [rad/s]
  double beta2 = 0.05;    // [rad/s]
  double p = 0.6;         // in (0, 1) [-]
  double q = 1.4;         // > 1 [-]
  double epsilon = 0.01;  // regularisation radius of f_p [-]
};

struct SlidingTerms {
  double r = 0.0;          // |e_r| [-]
  Vec3 f_p = Vec3::Zero();     // regularised |e|^(p-1) e [-]
  Vec3 q_term = Vec3::Zero();  // e |e|^(q-1) [-]
  Mat3 M_p = Mat3::Zero();     // d f_p / d e_r [-]
  Mat3 M_q = Mat3::Zero();     // d q_term / d e_r [-]
  double r_pow_q = 0.0;        // |e|^q, shared with rho [-]
  double r_pow_qm1 = 0.0;      // |e|^(q-1), shared with rho_dot [-]
};

/// Domain: e_r finite; gains with 0 < p < 1 < q, epsilon > 0.
/// |e|^(p-1) and |e|^(q-1) share one logarithm.
inline SlidingTerms slidingTerms(const Vec3& e_r, const SlidingGains& k, bool with_derivatives) {
  SlidingTerms t;
  const double r = e_r.norm();
  t.r = r;
  if (!(r > tol::kTinyNorm)) {  // e_r = 0: f_p = q_term = 0, M_q = 0
    if (with_derivatives) t.M_p = (2.0 - k.p) * std::pow(k.epsilon, k.p - 1.0) * Mat3::Identity();
    return t;
  }
  const double lr = std::log(r);
  const double r_qm1 = std::exp((k.q - 1.0) * lr);
  t.q_term = r_qm1 * e_r;
  t.r_pow_q = r_qm1 * r;
  t.r_pow_qm1 = r_qm1;
  const Vec3 u = e_r / r;
  const Mat3 uu = u * u.transpose();
  if (with_derivatives) t.M_q = r_qm1 * (Mat3::Identity() + (k.q - 1.0) * uu);
  if (r >= k.epsilon) {
    const double r_pm1 = std::exp((k.p - 1.0) * lr);
    t.f_p = r_pm1 * e_r;
    if (with_derivatives) t.M_p = r_pm1 * (Mat3::Identity() + (k.p - 1.0) * uu);
  } else {
    const double eps_pm1 = std::pow(k.epsilon, k.p - 1.0);
    const double coef = eps_pm1 * (2.0 - k.p - (1.0 - k.p) * r / k.epsilon);
    t.f_p = coef * e_r;
    // (1-p) eps^(p-2) e e^T / |e| = (1-p) eps^(p-2) |e| u u^T
    if (with_derivatives)
      t.M_p = coef * Mat3::Identity() - ((1.0 - k.p) * eps_pm1 / k.epsilon * r) * uu;
  }
  return t;
}

/// S = e_w + beta1 f_p + beta2 q_term [rad/s].
inline Vec3 slidingVariable(const Vec3& e_w, const SlidingTerms& t, const SlidingGains& k) {
  return e_w + k.beta1 * t.f_p + k.beta2 * t.q_term;
}

}  // namespace keepout
