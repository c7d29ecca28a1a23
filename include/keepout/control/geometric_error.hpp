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

#include "keepout/geometry/so3.hpp"

namespace keepout {

struct GeometricError {
  double A = 0.0;           // attractive potential [-]
  Vec3 e_RA = Vec3::Zero(); // its body-frame gradient [-]
  double tr = 3.0;          // tr R_e [-]
};

/// Domain: R_e in SO(3), g > 0 componentwise.
inline GeometricError geometricError(const Mat3& R_DB, const Vec3& g) {
  GeometricError out;
  out.tr = R_DB.trace();
  const Mat3 GR = g.asDiagonal() * R_DB;
  out.e_RA = 0.5 * veeAntisym(GR);  // (G R_e)^T = R_e^T G
  if (out.tr >= 0.0) {
    const Vec3 v = veeAntisym(R_DB);
    const double trG = g.sum();
    out.A = (trG * v.squaredNorm() - v.dot(g.cwiseProduct(v))) / (4.0 * (1.0 + out.tr));
  } else {
    out.A = 0.5 * (g.x() * (1.0 - R_DB(0, 0)) + g.y() * (1.0 - R_DB(1, 1)) + g.z() * (1.0 - R_DB(2, 2)));
  }
  return out;
}

/// The tracking feed-forward of the geometric laws (Lee, ACC 2012):
/// -J (Omega^ R_e^T Omega_d - R_e^T Omega_d_dot) [N*m], with Omega_d,
/// Omega_d_dot in the desired frame. Zero for a constant R_d.
inline Vec3 trackingFeedForward(const Mat3& J, const Vec3& omega_B, const Mat3& R_DB, const Vec3& omega_d_D,
                                const Vec3& omega_dot_d_D) {
  return -J * (omega_B.cross(R_DB.transpose() * omega_d_D) - R_DB.transpose() * omega_dot_d_D);
}

}  // namespace keepout
