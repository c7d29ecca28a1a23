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
//           b_i = c_i/(alpha m_i), c_i = g_i x w_i, w_i = R_e^T y_i,
//           J_b,i = g_i^ w_i^/(alpha m_i) + c_i c_i^T/(alpha m_i^2)  docs/theory.md (T8), ERRATA E5
//           (formed as g^ w^ = w g^T - (g.w) I, summed over the cones)
//   each cone i on its own sensor's boresight g_i; a keep-in zone in its
//   keep-out form (constraints/cone.hpp, docs/constraints.md C2)
//   moving axes (E7): de_r/dt|_y = (a B^T + Psi_x sum_i J_b,i) nu,  dPsi/dt|_y = e_b . nu,
//           nu = R_e^T omega_d                                     docs/theory.md (T21)
//   e_b = Psi_x B: J_eb_wrt_dR = B a^T + Psi_x sum_i J_b,i, J_eb_wrt_dy = Psi_x sum_i J_b,i
//   turning axes (axis_rate, rho_i = R_DB^T w_i in the body frame): dw_i = w_i x (nu - rho_i) dt,
//           de_r/dt|_own = -(a sum_i b_i.rho_i + Psi_x sum_i J_b,i rho_i),
//           dPsi/dt|_own = -Psi_x sum_i b_i.rho_i                   docs/constraints.md (C7)
//   resizing cones (half_angle_rate theta_dot_i, s_i = sin(theta_i) theta_dot_i):
//           Z = sum_i (s_i/alpha)(1/(1+cos theta_i) - 1/m_i),  D = sum_i s_i c_i/(alpha m_i^2),
//           de_r/dt|_theta = -Z a + Psi_x D,  dPsi/dt|_theta = -Psi_x Z  docs/theory.md (T30-T33)
//
// The cone axes y_i are in the desired frame (ConeSet::inFrame(R_ND)).
// Numerics (ERRATA "numerical traps"): s^2 and d = 3 - tr R_e are formed from
// |v|^2 so that both stay accurate near the identity and near the antipode
// (s^2 d = |v|^2); Psi_x = d / (2 + s).

#include <limits>
#include <type_traits>

#include "keepout/constraints/cone.hpp"
#include "keepout/geometry/so3.hpp"
#include "keepout/platform.hpp"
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
  // The parts the Jacobians are made of (JB only with_jacobian):
  T s = T(0);             // sqrt(1 + tr R_e) [-]
  Vec v = Vec::Zero();    // (R_e - R_e^T)^vee [-]
  Vec a = Vec::Zero();    // v / (2 s) = grad Psi_x [-]
  Vec B = Vec::Zero();    // sum_i b_i [-]
  Mat JB = Mat::Zero();   // sum_i J_b,i [1/rad]
  // Turning axes' sums (only with_jacobian, and only when some axis turns;
  // rho_i = R_DB^T axis_rate_i, body frame [rad/s]), docs/constraints.md C7:
  T B_rho = T(0);            // sum_i b_i . rho_i [rad/s]
  Vec K_rho = Vec::Zero();   // sum_i J_b,i rho_i [1/s]
  Vec KT_rho = Vec::Zero();  // sum_i J_b,i^T rho_i [1/s]
  T rho_J_rho = T(0);        // sum_i rho_i^T J_b,i rho_i [rad/s^2]
  Vec b_x_rho = Vec::Zero(); // sum_i b_i x rho_i [rad/s]
  // Resizing cones' and accelerating axes' sums (the same condition; zero
  // for fixed cones and constantly turning axes), docs/theory.md T30-T34,
  // with s_i = sin(theta_i) theta_dot_i [rad/s], n_i = 1 + cos theta_i:
  T Z = T(0);                // sum_i (s_i/alpha)(1/n_i - 1/m_i) = dPsi_y/dt at a fixed state [1/s]
  Vec D = Vec::Zero();       // sum_i s_i c_i / (alpha m_i^2) = sum_i (s_i/m_i) b_i [1/s]
  T D_rho = T(0);            // sum_i s_i c_i . rho_i / (alpha m_i^2) [1/s^2]
  T Z_dot_own = T(0);        // sum_i (1/alpha)(s_dot_i (1/n_i - 1/m_i) + s_i^2 (1/n_i^2 - 1/m_i^2)) [1/s^2]
  T B_rho_dot = T(0);        // sum_i b_i . R_e^T (d axis_rate_i/dt) [rad/s^2]

  /// J_a = (s^2 I + v^) / (4 s): d a = J_a d [1/rad].
  Mat J_a() const { return (s2 * Mat::Identity() + hat(v)) / (T(4) * s); }
  /// d e_r = J d for a body-frame perturbation d [1/rad].
  Mat J_er_wrt_dR() const { return J_er_wrt_dy() + B * a.transpose() + (T(1) - psi_y) * J_a(); }
  /// The part of J that comes from the cone axes w_i = R_e^T y_i alone: when
  /// the desired frame turns (axes y_i = R_d(t)^T y'_i move), dw_i = w_i x nu dt
  /// with nu = R_e^T omega_d, and  de_r/dt|_y = J_er_wrt_dy nu,
  /// dPsi/dt|_y = e_b . nu  (ERRATA E7). docs/theory.md T21. [1/rad]
  Mat J_er_wrt_dy() const { return a * B.transpose() + J_eb_wrt_dy(); }
  /// Jacobians of the barrier part e_b = Psi_x B: d e_b = J_eb_wrt_dR d for a
  /// body-frame perturbation, d e_b|_y = J_eb_wrt_dy nu for moving axes. [1/rad]
  Mat J_eb_wrt_dR() const { return B * a.transpose() + J_eb_wrt_dy(); }
  Mat J_eb_wrt_dy() const { return psi_x * JB; }

  // The same Jacobians applied to a rate, without forming them (the law's
  // path). Each is the matrix product above, regrouped.
  /// de_r/dt = J_er_wrt_dR e_w [1/s].
  Vec erRate(const Vec& e_w) const {
    const Vec Ja_ew = (s2 * e_w + v.cross(e_w)) / (T(4) * s);
    return a * B.dot(e_w) + B * a.dot(e_w) + psi_x * (JB * e_w) + (T(1) - psi_y) * Ja_ew;
  }
  /// J_er_wrt_dy nu [1/s].
  Vec erRateAxes(const Vec& nu) const { return a * B.dot(nu) + psi_x * (JB * nu); }
  /// de_b/dt = J_eb_wrt_dR e_w + J_eb_wrt_dy nu [1/s].
  Vec ebRate(const Vec& e_w, const Vec& nu) const { return B * a.dot(e_w) + psi_x * (JB * Vec(e_w + nu)); }
  /// What the axes' own turning adds to de_r/dt [1/s] and dPsi/dt [1/s]
  /// (zero when no axis turns), with the half-angles' rates (T31, T32).
  Vec erRateOwnAxes() const { return -(a * (B_rho + Z) + psi_x * (K_rho - D)); }
  T psiRateOwnAxes() const { return -psi_x * (B_rho + Z); }
};
using PotentialEval = PotentialEvalT<double>;

namespace detail {

// The per-cone sums of evaluatePotential. hat(g) hat(w) = w g^T - (g.w) I,
// so the sum of the J_b,i needs only WG, gw and C, with no 3x3 product per
// cone: sum_i J_b,i = WG - gw I + C.
template <typename T>
struct BarrierSums {
  Vec3T<T> B = Vec3T<T>::Zero();   // sum_i b_i = sum_i c_i / (alpha m_i)
  Mat3T<T> WG = Mat3T<T>::Zero();  // sum_i w_i g_i^T / (alpha m_i), with several sensors
  Vec3T<T> W = Vec3T<T>::Zero();   // sum_i w_i / (alpha m_i), with one: WG = W g^T, formed once
  T gw = T(0);                     // sum_i (g_i . w_i) / (alpha m_i)
  Mat3T<T> C = Mat3T<T>::Zero();   // sum_i c_i c_i^T / (alpha m_i^2)
  // Psi_y = (ln prod_i m_i - sum_i ln(1 + cos theta_i)) / alpha: one
  // logarithm for the whole set. The product is folded into log_m whenever
  // it falls below P::kLogProductFloor, so that it never leaves the normal
  // range (docs/performance.md).
  T prod = T(1), log_m = T(0), log_norm = T(0);
};

// Psi_x and its gradient a into out; false (with out.status) at the
// antipode. s^2 and d = 3 - tr R_e from |v|^2, accurate at both ends.
template <typename T>
KEEPOUT_ALWAYS_INLINE bool attractivePart(const Mat3T<T>& R_DB, PotentialEvalT<T>& out) {
  const Vec3T<T> v = veeAntisym(R_DB);
  const T v2 = v.squaredNorm();
  const T tr = R_DB.trace();
  if (tr >= T(0)) {
    out.s2 = T(1) + tr;
    out.d = v2 / out.s2;
  } else {
    out.d = T(3) - tr;
    out.s2 = v2 / out.d;
  }
  if (!(out.s2 > tol::Precision<T>::kMinS2)) {
    out.status = std::isfinite(tr) ? DomainStatus::Antipodal : DomainStatus::NonFinite;
    return false;
  }
  const T s = std::sqrt(out.s2);
  out.s = s;
  out.v = v;
  out.psi_x = out.d / (T(2) + s);
  out.a = v / (T(2) * s);  // grad Psi_x, = sin(phi/2) u
  return true;
}

// What a turning axis (axis_rate) adds to the sums of out (docs/constraints.md, C7).
template <typename T>
KEEPOUT_ALWAYS_INLINE void turningAxisSums(const Vec3T<T>& rho, const Vec3T<T>& g, const Vec3T<T>& w,
                                           const Vec3T<T>& cg, T g_w, T inv_am, const Vec3T<T>& cs,
                                           PotentialEvalT<T>& out) {
  // J_b,i rho = (w (g.rho) - (g.w) rho) / (alpha m) + c (c.rho) / (alpha m^2), and its transpose
  const T g_rho = g.dot(rho), w_rho = w.dot(rho), c_rho = cg.dot(rho);
  const Vec3T<T> b = inv_am * cg;
  out.B_rho += b.dot(rho);
  out.K_rho += inv_am * (g_rho * w - g_w * rho) + c_rho * cs;
  out.KT_rho += inv_am * (w_rho * g - g_w * rho) + c_rho * cs;
  out.rho_J_rho += inv_am * (w_rho * g_rho - g_w * rho.squaredNorm()) + c_rho * cs.dot(rho);
  out.b_x_rho += b.cross(rho);
}

// What a resizing cone (half_angle_rate, half_angle_accel) and an
// accelerating axis (axis_rate_dot) add to the sums of out, docs/theory.md
// T30-T34. rho: the axis's rate in the body frame (zero for a fixed axis).
template <typename T>
KEEPOUT_NOINLINE void resizingSums(const ConeT<T>& c, const Mat3T<T>& R_DB, const Vec3T<T>& rho, const Vec3T<T>& cg,
                                   T m, T inv_am, T alpha, PotentialEvalT<T>& out) {
  if (c.axis_rate_dot != Vec3T<T>::Zero()) out.B_rho_dot += inv_am * cg.dot(R_DB.transpose() * c.axis_rate_dot);
  if (c.half_angle_rate == T(0) && c.half_angle_accel == T(0)) return;
  const T sn = std::sin(c.half_angle);
  const T s = sn * c.half_angle_rate;  // -d cos(theta)/dt [rad/s]
  const T s_dot = c.cos_half * c.half_angle_rate * c.half_angle_rate + sn * c.half_angle_accel;
  const T inv_n = T(1) / (T(1) + c.cos_half), inv_m = T(1) / m, inv_alpha = T(1) / alpha;
  const T s_am2 = s * inv_am * inv_m;  // s_i / (alpha m_i^2)
  out.Z += s * inv_alpha * (inv_n - inv_m);
  out.D += s_am2 * cg;
  out.D_rho += s_am2 * cg.dot(rho);
  out.Z_dot_own += inv_alpha * (s_dot * (inv_n - inv_m) + s * s * (inv_n * inv_n - inv_m * inv_m));
}

// The loop over the cones (at most kMaxCones) in one of four forms, chosen
// once per call: one sensor or several, turning axes or none (the common
// case pays for neither). False (with out.status) outside the admissible set.
template <bool kOneSensor, bool kTurning, typename T>
KEEPOUT_ALWAYS_INLINE bool barrierSums(const Mat3T<T>& R_DB, const ConeSetT<T>& cones_D, T alpha, bool with_jacobian,
                                       BarrierSums<T>& sums, PotentialEvalT<T>& out) {
  using Vec = Vec3T<T>;
  using P = tol::Precision<T>;
  T worst = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_D.size(); ++i) {
    const ConeT<T>& c = cones_D[i];
    const Vec& g = kOneSensor ? cones_D.boresight() : c.g;
    const Vec w = R_DB.transpose() * c.axis;  // y_i in the body frame
    const T g_w = g.dot(w);
    const T m = c.cos_half - g_w;
    if (m < worst) {
      worst = m;
      out.worst_cone = i;
    }
    if (!(m > P::kMinMargin)) {
      out.status = std::isfinite(m) ? DomainStatus::InsideCone : DomainStatus::NonFinite;
      return false;
    }
    if (sums.prod < P::kLogProductFloor) {
      sums.log_m += std::log(sums.prod);
      sums.prod = T(1);
    }
    sums.prod *= m;
    sums.log_norm += c.log_norm;
    const Vec cg = g.cross(w);
    const T inv_am = T(1) / (alpha * m);
    sums.B += inv_am * cg;
    if (with_jacobian) {
      const Vec ws = inv_am * w;
      sums.gw += inv_am * g_w;
      // Column by column: Eigen's temporary for the outer product is
      // stored in halves and read back whole, a store-forwarding stall
      // that cost more than the rest of the loop.
      const Vec cs = (inv_am / m) * cg;
      if constexpr (kOneSensor) sums.W += ws;
      for (int j = 0; j < 3; ++j) {
        if constexpr (!kOneSensor) sums.WG.col(j) += g(j) * ws;
        sums.C.col(j) += cg(j) * cs;
      }
      if constexpr (kTurning) {
        if (c.axis_rate != Vec::Zero()) turningAxisSums<T>(R_DB.transpose() * c.axis_rate, g, w, cg, g_w, inv_am, cs, out);
        if (c.axis_rate_dot != Vec::Zero() || c.half_angle_rate != T(0) || c.half_angle_accel != T(0)) {
          const Vec rho = c.axis_rate != Vec::Zero() ? Vec(R_DB.transpose() * c.axis_rate) : Vec(Vec::Zero());
          resizingSums<T>(c, R_DB, rho, cg, m, inv_am, alpha, out);
        }
      }
    }
  }
  sums.log_m += std::log(sums.prod);
  return true;
}

}  // namespace detail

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
  PotentialEvalT<T> out;
  if (!detail::attractivePart<T>(R_DB, out)) return out;
  detail::BarrierSums<T> sums;
  // 1/alpha, taken before the loop: Psi_y multiplies by it, so that no
  // division waits on the barrier's logarithm (the law's critical path).
  const T inv_alpha = T(1) / alpha;
  const bool one_sensor = cones_D.oneSensor();
  if (barrier) {
    const bool turning = with_jacobian && cones_D.moving();
    const bool ok = one_sensor ? (turning ? detail::barrierSums<true, true, T>(R_DB, cones_D, alpha, with_jacobian, sums, out)
                                          : detail::barrierSums<true, false, T>(R_DB, cones_D, alpha, with_jacobian, sums, out))
                               : (turning ? detail::barrierSums<false, true, T>(R_DB, cones_D, alpha, with_jacobian, sums, out)
                                          : detail::barrierSums<false, false, T>(R_DB, cones_D, alpha, with_jacobian, sums, out));
    if (!ok) return out;
  }
  const T psi_y = (sums.log_m - sums.log_norm) * inv_alpha;
  out.psi_y = psi_y;
  const T one_m_psiy = T(1) - psi_y;
  out.psi = out.psi_x * one_m_psiy;
  out.e_b = out.psi_x * sums.B;
  out.e_r = one_m_psiy * out.a + out.e_b;
  out.B = sums.B;
  if (with_jacobian) {
    // Column by column into out.JB, as the loop's sums: a temporary W g^T
    // was stored in halves and read back whole (a store-forwarding stall,
    // 13 % of the function).
    if (one_sensor) {
      const Vec& g = cones_D.boresight();
      for (int j = 0; j < 3; ++j) out.JB.col(j) = g(j) * sums.W + sums.C.col(j);
    } else {
      out.JB = sums.WG + sums.C;
    }
    out.JB.diagonal().array() -= sums.gw;
  }
  if (!out.e_r.allFinite()) out.status = DomainStatus::NonFinite;
  return out;
}

}  // namespace keepout
