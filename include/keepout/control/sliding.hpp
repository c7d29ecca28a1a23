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

#include "keepout/platform.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/control/gain_table.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

// Defaults: the gain table (gain_table.hpp).
template <typename T>
struct SlidingGainsT {
  T beta1 = T(defaults::ftsmc::beta1);      // [rad/s]
  T beta2 = T(defaults::ftsmc::beta2);      // [rad/s]
  T p = T(defaults::ftsmc::p);              // in (0, 1) [-]
  T q = T(defaults::ftsmc::q);              // > 1 [-]
  T epsilon = T(defaults::ftsmc::epsilon);  // regularisation radius of f_p [-]

  template <typename U>
  SlidingGainsT<U> cast() const {
    return {static_cast<U>(beta1), static_cast<U>(beta2), static_cast<U>(p), static_cast<U>(q),
            static_cast<U>(epsilon)};
  }
};
using SlidingGains = SlidingGainsT<double>;

/// The sliding variable's terms at e_r. The derivative matrices are kept as
/// their two coefficients on I and u u^T (u = e_r/|e_r|), so that the law
/// applies them to de_r/dt without forming them (rateAlong).
template <typename T>
struct SlidingTermsT {
  using Mat = Mat3T<T>;
  T r = T(0);                          // |e_r| [-]
  T r2 = T(0);                         // |e_r|^2, shared with rho [-]
  Vec3T<T> u = Vec3T<T>::Zero();       // e_r/|e_r|, 0 at e_r = 0 [-]
  Vec3T<T> f_p = Vec3T<T>::Zero();     // regularised |e|^(p-1) e [-]
  Vec3T<T> q_term = Vec3T<T>::Zero();  // e |e|^(q-1) [-]
  T mp_I = T(0), mp_uu = T(0);         // M_p = mp_I I + mp_uu u u^T [-]
  T mq_I = T(0), mq_uu = T(0);         // M_q = mq_I I + mq_uu u u^T [-]
  T r_pow_q = T(0);                    // |e|^q, shared with rho [-]
  T r_pow_qm1 = T(0);                  // |e|^(q-1), shared with rho_dot [-]

  Mat M_p() const { return mp_I * Mat::Identity() + mp_uu * (u * u.transpose()); }  // d f_p / d e_r [-]
  Mat M_q() const { return mq_I * Mat::Identity() + mq_uu * (u * u.transpose()); }  // d q_term / d e_r [-]
  /// beta1 M_p v + beta2 M_q v [rad/s per unit of v]: the rate of the sliding
  /// terms along de_r/dt = v (D_p of the paper and its q counterpart).
  Vec3T<T> rateAlong(const Vec3T<T>& v, const SlidingGainsT<T>& k) const {
    return (k.beta1 * mp_I + k.beta2 * mq_I) * v + ((k.beta1 * mp_uu + k.beta2 * mq_uu) * u.dot(v)) * u;
  }
};
using SlidingTerms = SlidingTermsT<double>;

/// Domain: e_r finite; gains with 0 < p < 1 < q, epsilon > 0; eps_pm1 =
/// epsilon^(p-1), which a law computes once (slidingEpsPower).
/// |e|^(p-1) and |e|^(q-1) share one logarithm. In scalar T (double unless named).
/// Always inlined: the law waits on it, and its terms then stay in registers
/// instead of a returned struct (docs/performance.md).
template <typename T = double>
KEEPOUT_ALWAYS_INLINE SlidingTermsT<T> slidingTerms(const std::type_identity_t<Vec3T<T>>& e_r,
                                                            const std::type_identity_t<SlidingGainsT<T>>& k,
                                                            std::type_identity_t<T> eps_pm1) {
  SlidingTermsT<T> t;
  const T r2 = e_r.squaredNorm();
  const T r = std::sqrt(r2);
  t.r = r;
  t.r2 = r2;
  if (!(r > tol::Precision<T>::kTinyNorm)) {  // e_r = 0: f_p = q_term = 0, M_q = 0
    t.mp_I = (T(2) - k.p) * eps_pm1;
    return t;
  }
  // |e|^x = exp((x/2) ln |e|^2): the square root runs beside the logarithm,
  // not before it, on the law's chain of dependent calls, and the halving is
  // exact, so it is folded into the exponent (docs/performance.md).
  const T l2 = std::log(r2);  // ln |e|^2
  const T r_qm1 = std::exp(T(0.5) * (k.q - T(1)) * l2);
  t.q_term = r_qm1 * e_r;
  t.r_pow_q = r_qm1 * r;
  t.r_pow_qm1 = r_qm1;
  t.u = e_r / r;
  t.mq_I = r_qm1;
  t.mq_uu = r_qm1 * (k.q - T(1));
  if (r >= k.epsilon) {
    const T r_pm1 = std::exp(T(0.5) * (k.p - T(1)) * l2);
    t.f_p = r_pm1 * e_r;
    t.mp_I = r_pm1;
    t.mp_uu = r_pm1 * (k.p - T(1));
  } else {
    const T coef = eps_pm1 * (T(2) - k.p - (T(1) - k.p) * r / k.epsilon);
    t.f_p = coef * e_r;
    // (1-p) eps^(p-2) e e^T / |e| = (1-p) eps^(p-2) |e| u u^T
    t.mp_I = coef;
    t.mp_uu = -((T(1) - k.p) * eps_pm1 / k.epsilon * r);
  }
  return t;
}

/// epsilon^(p-1), the constant of f_p's inner branch [-].
template <typename T = double>
T slidingEpsPower(const std::type_identity_t<SlidingGainsT<T>>& k) {
  return std::pow(k.epsilon, k.p - T(1));
}

/// slidingTerms with epsilon^(p-1) computed here.
template <typename T = double>
SlidingTermsT<T> slidingTerms(const std::type_identity_t<Vec3T<T>>& e_r,
                              const std::type_identity_t<SlidingGainsT<T>>& k) {
  return slidingTerms<T>(e_r, k, slidingEpsPower<T>(k));
}

/// S = e_w + beta1 f_p + beta2 q_term [rad/s].
template <typename T = double>
Vec3T<T> slidingVariable(const std::type_identity_t<Vec3T<T>>& e_w, const std::type_identity_t<SlidingTermsT<T>>& t,
                         const std::type_identity_t<SlidingGainsT<T>>& k) {
  return e_w + k.beta1 * t.f_p + k.beta2 * t.q_term;
}

}  // namespace keepout
