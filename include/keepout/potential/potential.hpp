#pragma once
// The barrier potential of the paper and its body-frame gradient and Jacobian.
//
//   Psi_x = 2 - sqrt(1 + tr R_e)                                   eq. (psi_x)
//   Psi_y = sum_i (1/alpha) ln( m_i / (1 + cos theta_i) )          eq. (psi)
//   Psi   = Psi_x (1 - Psi_y)                                      eq. (psi)
//   e_r   = (1 - Psi_y) v / (2 s) + Psi_x sum_i (g x R_e^T y_i) / (alpha m_i)
//           with v = (R_e - R_e^T)^vee, s = sqrt(1 + tr R_e)       eq. (e_r), ERRATA E3
//   dPsi/dt = e_r . e_w  (constant R_d)                            eq. (4)
//   de_r/dt = J e_w,  J = a B^T + B a^T + (1 - Psi_y) J_a + Psi_x sum_i J_b,i
//           a = v/(2s), J_a = (s^2 I + v^)/(4 s),
//           b_i = c_i/(alpha m_i), c_i = g x w_i, w_i = R_e^T y_i,
//           J_b,i = g^ w_i^/(alpha m_i) + c_i c_i^T/(alpha m_i^2)  docs/theory.md (T8), ERRATA E5
//   moving axes (E7): de_r/dt|_y = (a B^T + Psi_x sum_i J_b,i) nu,  dPsi/dt|_y = e_b . nu,
//           nu = R_e^T omega_d                                     docs/theory.md (T21)
//   e_b = Psi_x B: J_eb_wrt_dR = B a^T + Psi_x sum_i J_b,i, J_eb_wrt_dy = Psi_x sum_i J_b,i
//
// The cone axes y_i are in the desired frame (ConeSet::inFrame(R_ND)).
// Numerics (ERRATA "numerical traps"): s^2 and d = 3 - tr R_e are formed from
// |v|^2 so that both stay accurate near the identity and near the antipode
// (s^2 d = |v|^2); Psi_x = d / (2 + s).

#include "keepout/constraints/cone.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

/// Why a state is outside the domain of the law (or Ok).
enum class DomainStatus {
  Ok = 0,
  Antipodal,       // tr R_e = -1 (s^2 <= tol::kMinS2): e_r undefined
  InsideCone,      // some m_i <= tol::kMinMargin: barrier undefined
  PsiMaxReached,   // Psi >= Psi_max: rho may vanish, gamma undefined
  NonFinite,       // a non-finite input (state or reference)
};

inline const char* toString(DomainStatus s) {
  switch (s) {
    case DomainStatus::Ok: return "ok";
    case DomainStatus::Antipodal: return "antipodal";
    case DomainStatus::InsideCone: return "inside_cone";
    case DomainStatus::PsiMaxReached: return "psi_max_reached";
    case DomainStatus::NonFinite: return "non_finite";
  }
  return "unknown";
}

struct PotentialEval {
  DomainStatus status = DomainStatus::Ok;
  int worst_cone = -1;  // cone of smallest m_i (when status == InsideCone, the offender)
  double s2 = 0.0;      // 1 + tr R_e [-]
  double d = 0.0;       // 3 - tr R_e [-]
  double psi_x = 0.0;   // attractive potential [-]
  double psi_y = 0.0;   // barrier sum (<= 0) [-]
  double psi = 0.0;     // Psi (= Psi_x without cones) [-]
  Vec3 e_r = Vec3::Zero();  // grad Psi, body frame [-]
  Vec3 e_b = Vec3::Zero();  // barrier part Psi_x sum b_i of e_r (ERRATA E7) [-]
  Mat3 J_er_wrt_dR = Mat3::Zero();  // d e_r = J d (body-frame perturbation) [1/rad]
  // The part of J that comes from the cone axes w_i = R_e^T y_i alone: when
  // the desired frame turns (axes y_i = R_d(t)^T y'_i move), dw_i = w_i x nu dt
  // with nu = R_e^T omega_d, and  de_r/dt|_y = J_er_wrt_dy nu,
  // dPsi/dt|_y = e_b . nu  (ERRATA E7). docs/theory.md T21. [1/rad]
  Mat3 J_er_wrt_dy = Mat3::Zero();
  // Jacobians of the barrier part e_b = Psi_x B: d e_b = J_eb_wrt_dR d for a
  // body-frame perturbation, d e_b|_y = J_eb_wrt_dy nu for moving axes. [1/rad]
  Mat3 J_eb_wrt_dR = Mat3::Zero();
  Mat3 J_eb_wrt_dy = Mat3::Zero();
};

/// Evaluates Psi, e_r and (if with_jacobian) J at R_e.
/// cones_D: the keep-out cones with axes in the desired frame; an empty set
/// (or barrier == false) gives Psi = Psi_x, the constraint-free potential.
/// Domain: R_e in SO(3), alpha > 0. Outside the admissible set the status
/// says why and the numeric fields are not meaningful (never NaN-propagated
/// into a torque: callers check status).
inline PotentialEval evaluatePotential(const Mat3& R_DB, const ConeSet& cones_D, double alpha,
                                       bool barrier, bool with_jacobian) {
  PotentialEval out;
  const Vec3 v = veeAntisym(R_DB);
  const double v2 = v.squaredNorm();
  const double tr = R_DB.trace();
  if (tr >= 0.0) {
    out.s2 = 1.0 + tr;
    out.d = v2 / out.s2;
  } else {
    out.d = 3.0 - tr;
    out.s2 = v2 / out.d;
  }
  if (!(out.s2 > tol::kMinS2)) {
    out.status = std::isfinite(tr) ? DomainStatus::Antipodal : DomainStatus::NonFinite;
    return out;
  }
  const double s = std::sqrt(out.s2);
  out.psi_x = out.d / (2.0 + s);
  const Vec3 a = v / (2.0 * s);  // grad Psi_x, = sin(phi/2) u

  Vec3 B = Vec3::Zero();      // sum_i b_i
  Mat3 JB = Mat3::Zero();     // sum_i J_b,i
  double psi_y = 0.0;
  if (barrier) {
    const Vec3& g = cones_D.boresight();
    double worst = INFINITY;
    for (int i = 0; i < cones_D.size(); ++i) {
      const Cone& c = cones_D[i];
      const Vec3 w = R_DB.transpose() * c.axis;  // y_i in the body frame
      const double m = c.cos_half - g.dot(w);
      if (m < worst) {
        worst = m;
        out.worst_cone = i;
      }
      if (!(m > tol::kMinMargin)) {
        out.status = std::isfinite(m) ? DomainStatus::InsideCone : DomainStatus::NonFinite;
        return out;
      }
      const Vec3 cg = g.cross(w);
      const double inv_am = 1.0 / (alpha * m);
      psi_y += (std::log(m) - c.log_norm) / alpha;
      B += inv_am * cg;
      if (with_jacobian) JB += inv_am * (hat(g) * hat(w) + (1.0 / m) * (cg * cg.transpose()));
    }
  }
  out.psi_y = psi_y;
  const double one_m_psiy = 1.0 - psi_y;
  out.psi = out.psi_x * one_m_psiy;
  out.e_b = out.psi_x * B;
  out.e_r = one_m_psiy * a + out.e_b;
  if (with_jacobian) {
    const Mat3 Ja = (out.s2 * Mat3::Identity() + hat(v)) / (4.0 * s);
    out.J_eb_wrt_dy = out.psi_x * JB;
    out.J_eb_wrt_dR = B * a.transpose() + out.J_eb_wrt_dy;
    out.J_er_wrt_dy = a * B.transpose() + out.J_eb_wrt_dy;
    out.J_er_wrt_dR = out.J_er_wrt_dy + B * a.transpose() + one_m_psiy * Ja;
  }
  if (!out.e_r.allFinite()) out.status = DomainStatus::NonFinite;
  return out;
}

}  // namespace keepout
