#pragma once
// The weighted attitude error of the geometric baselines (Lee; Kulumani & Lee):
//
//   A    = 1/2 tr[G (I - R_e)],          R_e = R_d^T R, G = diag(g), g_k > 0
//   e_RA = 1/2 (G R_e - R_e^T G)^vee,    dA = e_RA . d for R -> R exp(d^)
//
// Numerics: near the identity 1/2 sum g_k (1 - R_e,kk) loses all relative
// precision (each 1 - R_kk ~ theta^2 is a difference of O(1) numbers). On
// SO(3), with v = (R_e - R_e^T)^vee = 2 sin(theta) u and 1 + tr R_e =
// 2 (1 + cos theta), 1 - R_kk = (1 - cos theta)(1 - u_k^2) gives
//   A = v^T (tr(G) I - G) v / (4 (1 + tr R_e)),
// a quotient of non-negative terms (tr(G) - g_k > 0), used when tr R_e >= 0.
// Below that A is O(1) and the direct trace is accurate.

#include <type_traits>

#include "keepout/geometry/so3.hpp"

namespace keepout {

template <typename T>
struct GeometricErrorT {
  T A = T(0);                         // attractive potential [-]
  Vec3T<T> e_RA = Vec3T<T>::Zero();   // its body-frame gradient [-]
  T tr = T(3);                        // tr R_e [-]
};
using GeometricError = GeometricErrorT<double>;

/// Domain: R_e in SO(3), g > 0 componentwise. T: float or double (double unless named).
template <typename T = double>
GeometricErrorT<T> geometricError(const std::type_identity_t<Mat3T<T>>& R_DB, const std::type_identity_t<Vec3T<T>>& g) {
  GeometricErrorT<T> out;
  out.tr = R_DB.trace();
  const Mat3T<T> GR = g.asDiagonal() * R_DB;
  out.e_RA = T(0.5) * veeAntisym(GR);  // (G R_e)^T = R_e^T G
  if (out.tr >= T(0)) {
    const Vec3T<T> v = veeAntisym(R_DB);
    const T trG = g.sum();
    out.A = (trG * v.squaredNorm() - v.dot(g.cwiseProduct(v))) / (T(4) * (T(1) + out.tr));
  } else {
    out.A = T(0.5) * (g.x() * (T(1) - R_DB(0, 0)) + g.y() * (T(1) - R_DB(1, 1)) + g.z() * (T(1) - R_DB(2, 2)));
  }
  return out;
}

/// The tracking feed-forward of the geometric laws (Lee, ACC 2012):
/// -J (Omega^ R_e^T Omega_d - R_e^T Omega_d_dot) [N*m], with Omega_d,
/// Omega_d_dot in the desired frame. Zero for a constant R_d.
template <typename T = double>
Vec3T<T> trackingFeedForward(const std::type_identity_t<Mat3T<T>>& J, const std::type_identity_t<Vec3T<T>>& omega_B,
                             const std::type_identity_t<Mat3T<T>>& R_DB,
                             const std::type_identity_t<Vec3T<T>>& omega_d_D,
                             const std::type_identity_t<Vec3T<T>>& omega_dot_d_D) {
  return -J * (omega_B.cross(R_DB.transpose() * omega_d_D) - R_DB.transpose() * omega_dot_d_D);
}

}  // namespace keepout
