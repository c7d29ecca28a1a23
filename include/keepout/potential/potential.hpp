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

#include <limits>
#include <type_traits>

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

template <typename T>
struct PotentialEvalT {
  using Vec = Vec3T<T>;
  using Mat = Mat3T<T>;
  DomainStatus status = DomainStatus::Ok;
  int worst_cone = -1;  // cone of smallest m_i (when status == InsideCone, the offender)
  T s2 = T(0);          // 1 + tr R_e [-]
  T d = T(0);           // 3 - tr R_e [-]
  T psi_x = T(0);       // attractive potential [-]
  T psi_y = T(0);       // barrier sum (<= 0) [-]
  T psi = T(0);         // Psi (= Psi_x without cones) [-]
  Vec e_r = Vec::Zero();  // grad Psi, body frame [-]
  Vec e_b = Vec::Zero();  // barrier part Psi_x sum b_i of e_r (ERRATA E7) [-]
  Mat J_er_wrt_dR = Mat::Zero();  // d e_r = J d (body-frame perturbation) [1/rad]
  // The part of J that comes from the cone axes w_i = R_e^T y_i alone: when
  // the desired frame turns (axes y_i = R_d(t)^T y'_i move), dw_i = w_i x nu dt
  // with nu = R_e^T omega_d, and  de_r/dt|_y = J_er_wrt_dy nu,
  // dPsi/dt|_y = e_b . nu  (ERRATA E7). docs/theory.md T21. [1/rad]
  Mat J_er_wrt_dy = Mat::Zero();
  // Jacobians of the barrier part e_b = Psi_x B: d e_b = J_eb_wrt_dR d for a
  // body-frame perturbation, d e_b|_y = J_eb_wrt_dy nu for moving axes. [1/rad]
  Mat J_eb_wrt_dR = Mat::Zero();
  Mat J_eb_wrt_dy = Mat::Zero();
};
using PotentialEval = PotentialEvalT<double>;

/// Evaluates Psi, e_r and (if with_jacobian) J at R_e, in scalar T (double
/// unless named: evaluatePotential<float>(...)).
/// cones_D: the keep-out cones with axes in the desired frame; an empty set
/// (or barrier == false) gives Psi = Psi_x, the constraint-free potential.
/// Domain: R_e in SO(3), alpha > 0. Outside the admissible set the status
/// says why and the numeric fields are not meaningful (never NaN-propagated
/// into a torque: callers check status). The guards are tol::Precision<T>'s.
template <typename T = double>
PotentialEvalT<T> evaluatePotential(const std::type_identity_t<Mat3T<T>>& R_DB,
                                    const std::type_identity_t<ConeSetT<T>>& cones_D, std::type_identity_t<T> alpha,
                                    bool barrier, bool with_jacobian) {
  using Vec = Vec3T<T>;
  using Mat = Mat3T<T>;
  using P = tol::Precision<T>;
  PotentialEvalT<T> out;
  const Vec v = veeAntisym(R_DB);
  const T v2 = v.squaredNorm();
  const T tr = R_DB.trace();
  if (tr >= T(0)) {
    out.s2 = T(1) + tr;
    out.d = v2 / out.s2;
  } else {
    out.d = T(3) - tr;
    out.s2 = v2 / out.d;
  }
  if (!(out.s2 > P::kMinS2)) {
    out.status = std::isfinite(tr) ? DomainStatus::Antipodal : DomainStatus::NonFinite;
    return out;
  }
  const T s = std::sqrt(out.s2);
  out.psi_x = out.d / (T(2) + s);
  const Vec a = v / (T(2) * s);  // grad Psi_x, = sin(phi/2) u

  Vec B = Vec::Zero();      // sum_i b_i
  Mat JB = Mat::Zero();     // sum_i J_b,i
  T psi_y = T(0);
  if (barrier) {
    const Vec& g = cones_D.boresight();
    T worst = std::numeric_limits<T>::infinity();
    for (int i = 0; i < cones_D.size(); ++i) {
      const ConeT<T>& c = cones_D[i];
      const Vec w = R_DB.transpose() * c.axis;  // y_i in the body frame
      const T m = c.cos_half - g.dot(w);
      if (m < worst) {
        worst = m;
        out.worst_cone = i;
      }
      if (!(m > P::kMinMargin)) {
        out.status = std::isfinite(m) ? DomainStatus::InsideCone : DomainStatus::NonFinite;
        return out;
      }
      const Vec cg = g.cross(w);
      const T inv_am = T(1) / (alpha * m);
      psi_y += (std::log(m) - c.log_norm) / alpha;
      B += inv_am * cg;
      if (with_jacobian) JB += inv_am * (hat(g) * hat(w) + (T(1) / m) * (cg * cg.transpose()));
    }
  }
  out.psi_y = psi_y;
  const T one_m_psiy = T(1) - psi_y;
  out.psi = out.psi_x * one_m_psiy;
  out.e_b = out.psi_x * B;
  out.e_r = one_m_psiy * a + out.e_b;
  if (with_jacobian) {
    const Mat Ja = (out.s2 * Mat::Identity() + hat(v)) / (T(4) * s);
    out.J_eb_wrt_dy = out.psi_x * JB;
    out.J_eb_wrt_dR = B * a.transpose() + out.J_eb_wrt_dy;
    out.J_er_wrt_dy = a * B.transpose() + out.J_eb_wrt_dy;
    out.J_er_wrt_dR = out.J_er_wrt_dy + B * a.transpose() + one_m_psiy * Ja;
  }
  if (!out.e_r.allFinite()) out.status = DomainStatus::NonFinite;
  return out;
}

}  // namespace keepout
