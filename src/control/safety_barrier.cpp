// The barrier functions of safety_filter.hpp (docs/safety.md, S1 to S3 and
// S9): each cone's approach, S3's braking barrier and S9's direction-aware
// barrier with its rate. The filter's step (safety_filter.cpp) forms the
// same terms through safety_terms.hpp.

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "safety_terms.hpp"

namespace keepout {

template <typename T>
ConeApproachT<T> coneApproach(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                              std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x) {
  detail::ConeGeometry<T> geo;
  detail::coneGeometry<T>(cones_N, i, x, geo);
  return detail::approachFrom<T>(cones_N, i, buffer_rad, x, geo);
}

template <typename T>
T brakingBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                 const std::type_identity_t<BrakingEnvelopeT<T>>& env, std::type_identity_t<T> buffer_rad,
                 const std::type_identity_t<AttitudeStateT<T>>& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<T>::infinity();
  const T stop = stoppingAngle<T>(inertia_B, x.omega_BN_B, env);
  T best = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {  // at most kMaxCones
    const T h = coneApproach<T>(cones_N, i, buffer_rad, x).delta - stop;
    if (h < best || (cone && *cone < 0)) {
      best = h;
      if (cone) *cone = i;
    }
  }
  return best;
}

template <typename T>
BrakeDriftT<T> BrakeDriftT<T>::make(const Mat3& inertia_B, const BrakingEnvelope& env) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  const double l_min = eig.eigenvalues().minCoeff(), l_max = eig.eigenvalues().maxCoeff();
  const double brake = env.guaranteedBrake();
  const double U_bar = env.max_torque_B.minCoeff();
  const double c_J = 0.5 * (1.0 / l_min - 1.0 / l_max);  // |P J^-1 w_hat| <= c_J   (S9, step 3) [1/(kg*m^2)]
  BrakeDriftT d;
  d.c_g = static_cast<T>(0.5 * (l_max - l_min) / l_min);
  // With wheels, omega x G h adds to the drift of c_i a term that m_B does not
  // bound (S8): the factor is 1 there, S3's barrier.
  d.m_B = brake > 0.0 && std::isfinite(U_bar) && !env.stored_momentum
              ? static_cast<T>(l_max * (U_bar * c_J + env.disturbance_bound / l_min) / (2.0 * brake))
              : std::numeric_limits<T>::infinity();
  return d;
}

template <typename T>
T directionalBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                     const std::type_identity_t<BrakingEnvelopeT<T>>& env, const std::type_identity_t<BrakeDriftT<T>>& drift,
                     std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<T>::infinity();
  const T L = stoppingAngle<T>(inertia_B, x.omega_BN_B, env);  // S3's braking distance [rad]
  const detail::AngleSinCos<T> sc(L);
  const T w_norm = x.omega_BN_B.norm();
  T best = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {  // at most kMaxCones
    const T h = detail::directionalTerms<T>(coneApproach<T>(cones_N, i, buffer_rad, x), w_norm, drift, L, sc).h();
    if (h < best || (cone && *cone < 0)) {
      best = h;
      if (cone) *cone = i;
    }
  }
  return best;
}

template <typename T>
BarrierRateT<T> directionalBarrierRate(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                                       const std::type_identity_t<Mat3T<T>>& inertia_B,
                                       const std::type_identity_t<BrakingEnvelopeT<T>>& env,
                                       const std::type_identity_t<BrakeDriftT<T>>& drift, std::type_identity_t<T> buffer_rad,
                                       const std::type_identity_t<AttitudeStateT<T>>& x) {
  const T L = stoppingAngle<T>(inertia_B, x.omega_BN_B, env);
  const detail::DirectionalTerms<T> t = detail::directionalTerms<T>(
      coneApproach<T>(cones_N, i, buffer_rad, x), x.omega_BN_B.norm(), drift, L, detail::AngleSinCos<T>(L));
  return detail::branchRate<T>(t, detail::activeBranch(t), cones_N[i].g, x.omega_BN_B, inertia_B,
                               Mat3T<T>(inertia_B.inverse()), drift, env.guaranteedBrake());
}

// The two scalars of the control path (docs/precision.md).
#define KEEPOUT_SAFETY_INSTANTIATE(T)                                                                            \
  template ConeApproachT<T> coneApproach<T>(const ConeSetT<T>&, int, T, const AttitudeStateT<T>&);             \
  template T stoppingAngle<T>(const Mat3T<T>&, const Vec3T<T>&, const BrakingEnvelopeT<T>&);                    \
  template T brakingBarrier<T>(const ConeSetT<T>&, const Mat3T<T>&, const BrakingEnvelopeT<T>&, T,              \
                               const AttitudeStateT<T>&, int*);                                               \
  template struct BrakeDriftT<T>;                                                                              \
  template T directionalBarrier<T>(const ConeSetT<T>&, const Mat3T<T>&, const BrakingEnvelopeT<T>&,            \
                                   const BrakeDriftT<T>&, T, const AttitudeStateT<T>&, int*);                  \
  template BarrierRateT<T> directionalBarrierRate<T>(const ConeSetT<T>&, int, const Mat3T<T>&,                 \
                                                     const BrakingEnvelopeT<T>&, const BrakeDriftT<T>&, T,     \
                                                     const AttitudeStateT<T>&);
KEEPOUT_SAFETY_INSTANTIATE(double)
KEEPOUT_SAFETY_INSTANTIATE(float)
#undef KEEPOUT_SAFETY_INSTANTIATE

}  // namespace keepout
