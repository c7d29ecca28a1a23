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
#include <type_traits>

#include "keepout/geometry/so3.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

template <typename T>
struct SlidingGainsT {
  T beta1 = T(0.05);    // [rad/s]
  T beta2 = T(0.05);    // [rad/s]
  T p = T(0.6);         // in (0, 1) [-]
  T q = T(1.4);         // > 1 [-]
  T epsilon = T(0.01);  // regularisation radius of f_p [-]

  template <typename U>
  SlidingGainsT<U> cast() const {
    return {static_cast<U>(beta1), static_cast<U>(beta2), static_cast<U>(p), static_cast<U>(q),
            static_cast<U>(epsilon)};
  }
};
using SlidingGains = SlidingGainsT<double>;

template <typename T>
struct SlidingTermsT {
  T r = T(0);                        // |e_r| [-]
  Vec3T<T> f_p = Vec3T<T>::Zero();     // regularised |e|^(p-1) e [-]
  Vec3T<T> q_term = Vec3T<T>::Zero();  // e |e|^(q-1) [-]
  Mat3T<T> M_p = Mat3T<T>::Zero();     // d f_p / d e_r [-]
  Mat3T<T> M_q = Mat3T<T>::Zero();     // d q_term / d e_r [-]
  T r_pow_q = T(0);                  // |e|^q, shared with rho [-]
  T r_pow_qm1 = T(0);                // |e|^(q-1), shared with rho_dot [-]
};
using SlidingTerms = SlidingTermsT<double>;

/// Domain: e_r finite; gains with 0 < p < 1 < q, epsilon > 0.
/// |e|^(p-1) and |e|^(q-1) share one logarithm. In scalar T (double unless named).
template <typename T = double>
SlidingTermsT<T> slidingTerms(const std::type_identity_t<Vec3T<T>>& e_r,
                              const std::type_identity_t<SlidingGainsT<T>>& k, bool with_derivatives) {
  using Mat = Mat3T<T>;
  SlidingTermsT<T> t;
  const T r = e_r.norm();
  t.r = r;
  if (!(r > tol::Precision<T>::kTinyNorm)) {  // e_r = 0: f_p = q_term = 0, M_q = 0
    if (with_derivatives) t.M_p = (T(2) - k.p) * std::pow(k.epsilon, k.p - T(1)) * Mat::Identity();
    return t;
  }
  const T lr = std::log(r);
  const T r_qm1 = std::exp((k.q - T(1)) * lr);
  t.q_term = r_qm1 * e_r;
  t.r_pow_q = r_qm1 * r;
  t.r_pow_qm1 = r_qm1;
  const Vec3T<T> u = e_r / r;
  const Mat uu = u * u.transpose();
  if (with_derivatives) t.M_q = r_qm1 * (Mat::Identity() + (k.q - T(1)) * uu);
  if (r >= k.epsilon) {
    const T r_pm1 = std::exp((k.p - T(1)) * lr);
    t.f_p = r_pm1 * e_r;
    if (with_derivatives) t.M_p = r_pm1 * (Mat::Identity() + (k.p - T(1)) * uu);
  } else {
    const T eps_pm1 = std::pow(k.epsilon, k.p - T(1));
    const T coef = eps_pm1 * (T(2) - k.p - (T(1) - k.p) * r / k.epsilon);
    t.f_p = coef * e_r;
    // (1-p) eps^(p-2) e e^T / |e| = (1-p) eps^(p-2) |e| u u^T
    if (with_derivatives)
      t.M_p = coef * Mat::Identity() - ((T(1) - k.p) * eps_pm1 / k.epsilon * r) * uu;
  }
  return t;
}

/// S = e_w + beta1 f_p + beta2 q_term [rad/s].
template <typename T = double>
Vec3T<T> slidingVariable(const std::type_identity_t<Vec3T<T>>& e_w, const std::type_identity_t<SlidingTermsT<T>>& t,
                         const std::type_identity_t<SlidingGainsT<T>>& k) {
  return e_w + k.beta1 * t.f_p + k.beta2 * t.q_term;
}

}  // namespace keepout
