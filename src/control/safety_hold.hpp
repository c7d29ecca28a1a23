#pragma once
// The filter's rows for one torque bound N (docs/safety.md, S5 and S9 "The
// hold margin"): S5's bounds over one control period for held torques of
// norm <= N, and each kept cone's rows with their margins. Private to
// src/control; the filter's step (safety_filter.cpp) calls them.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "keepout/control/safety_filter.hpp"
#include "keepout/limits.hpp"
#include "keepout/platform.hpp"

namespace keepout::detail {
// Internal linkage, as for the file-local helpers they are: each source
// that includes this header inlines them as its own.
namespace {

// S5's bounds over one period for held torques of norm <= N: |omega| <= Om,
// |d omega/dt| <= Dw. With wheels, |G h| grows by at most T (N + d_bar) (S8).
template <typename T>
struct HoldBound {
  T P, Om, Dw, reach;  // N + d_bar [N*m], [rad/s], [rad/s^2]; S3's H_i falls by at most reach in a period [rad]
  int iterations;      // of the w_up iteration, <= limits::kSafetyHoldIterations
  bool proven;         // Om >= |omega_k| + T Dw holds: the bounds are valid over the period
};

template <typename T>
KEEPOUT_ALWAYS_INLINE HoldBound<T> holdBound(const SafetyParamsT<T>& p, T wn, T h_w, T N) {
  HoldBound<T> hb{N + p.env.disturbance_bound, T(0), T(0), T(0), 0, false};
  const T h_up = p.env.stored_momentum ? h_w + p.period * hb.P : T(0);
  const auto accel = [&](T rate) { return (hb.P + p.half_spread * rate * rate + rate * h_up) * p.inv_lambda_min; };
  hb.Om = wn + T(2) * p.period * accel(wn);
  hb.Dw = accel(hb.Om);
  for (; hb.iterations < limits::kSafetyHoldIterations && wn + p.period * hb.Dw > hb.Om; ++hb.iterations) {
    hb.Om = wn + T(2) * p.period * hb.Dw;
    hb.Dw = accel(hb.Om);
  }
  hb.proven = std::isfinite(hb.Dw) && !(wn + p.period * hb.Dw > hb.Om);
  hb.reach = p.period * hb.Om * (T(1) + hb.P * p.inv_brake);
  return hb;
}

// S9's bounds over the period that every cone's rows share, from S5's.
template <typename T>
struct PeriodBounds {
  T Om, Dw, P, reach;  // S5's (HoldBound)
  T Pb;                // (N + d_bar) / (U_bar - d_bar) [-]
  T nu_energy;         // S5's margin's energy term T Dw Pb / 2 [rad/s]
  T L_up;              // L over the period [rad]
  T W_low;             // |omega| over the period >= W_low [rad/s]
  T Ldot;              // |dL/dt| [rad/s]
};

template <typename T>
KEEPOUT_ALWAYS_INLINE PeriodBounds<T> periodBounds(const SafetyParamsT<T>& p, const HoldBound<T>& hb, T L, T wn) {
  PeriodBounds<T> b{};
  b.Om = hb.Om;
  b.Dw = hb.Dw;
  b.P = hb.P;
  b.reach = hb.reach;
  b.Pb = b.P * p.inv_brake;
  b.nu_energy = T(0.5) * p.period * b.Dw * b.Pb;
  b.L_up = std::min(L + p.period * b.Om * b.Pb, p.kappa_L * b.Om * b.Om);
  b.W_low = wn - p.period * b.Dw;
  b.Ldot = b.Om * b.Pb;
  return b;
}

// What the rows need of one cone near enough to need one (S9, "The hold
// margin"): its terms and the rates of its branches H_0 and H_c, which do
// not depend on the torque bound N. No default initialisers: a step
// declares kMaxCones of them and fills each one it reads.
template <typename T>
struct KeptCone {  // NOLINT(cppcoreguidelines-pro-type-member-init): see above
  T delta, sin_phi, cos_phi, v;  // S1 [rad], [-], [-], [rad/s]
  T s, h0, hc, sin_hi, cos_hi;   // S9's s [-], H_0 and H_c [rad], of hi = phi + L [-]
  bool general;                  // S9's rows (defined, not on the S3 piece); else S3's row
  bool away;                     // s <= 0: H'_i = delta
  Vec3T<T> a0, ac;               // a_u (= a_d) of H_0 and H_c [rad/(N*m*s)]
  T b0, bc;                      // b of H_0 and H_c [rad/s]
};

// The rows of one step, a . u <= b, for one torque bound N. Only the first
// m entries are ever read, and add() writes each before m counts it, so the
// arrays are left uninitialised: zeroing kMax of them would cost every step.
template <typename T>
struct FilterRows {  // NOLINT(cppcoreguidelines-pro-type-member-init): see above
  static constexpr int kMax = limits::kSafetyRowsPerCone * kMaxCones;
  std::array<Vec3T<T>, kMax> a;
  std::array<T, kMax> b;
  int m = 0;
  bool held = true;  // S5's bounds were proven for N; else no row is valid

  // rate(u) - d_bar |a_u| >= -alpha value + nu  as  (-a_u) . u <= b - d_bar |a_u| + alpha value - nu
  void add(const SafetyParamsT<T>& p, const Vec3T<T>& a_u, T b_r, T value, T nu) {
    a[static_cast<std::size_t>(m)] = -a_u;
    b[static_cast<std::size_t>(m)] = b_r - p.env.disturbance_bound * a_u.norm() + p.alpha * value - nu;
    ++m;
  }
  bool meets(const Vec3T<T>& u) const {
    for (int j = 0; j < m; ++j)
      if (a[static_cast<std::size_t>(j)].dot(u) > b[static_cast<std::size_t>(j)]) return false;
    return true;
  }
};

// phi over the period: sin(phi) >= sin_lo, 1/sin(phi) <= isp (where
// sin_lo > 0), |cot(phi)| <= cot_up; and |dv/dt| <= vdot_up (S5).
template <typename T>
struct PhiWindow {
  T sin_lo, isp, cot_up, vdot_up;
};

template <typename T>
KEEPOUT_ALWAYS_INLINE PhiWindow<T> phiWindow(const SafetyParamsT<T>& p, const PeriodBounds<T>& pb,
                                             const KeptCone<T>& t) {
  PhiWindow<T> f{};
  const T r_ang = p.period * pb.Om;
  f.sin_lo = t.sin_phi - r_ang;
  f.isp = T(1) / f.sin_lo;
  f.cot_up = f.sin_lo > T(0) ? (std::abs(t.cos_phi) + r_ang) * f.isp : std::numeric_limits<T>::infinity();
  f.vdot_up = pb.Dw + pb.Om * pb.Om * (T(0.5) + f.cot_up);
  return f;
}

// H_0's K >= (N + d_bar) |d a_u/dt| + |db/dt| over the period; its margin is T K / 2.
template <typename T>
KEEPOUT_ALWAYS_INLINE T h0Rate(const SafetyParamsT<T>& p, const PeriodBounds<T>& pb, const PhiWindow<T>& f) {
  const T Om = pb.Om, Dw = pb.Dw, isp = f.isp, cot_up = f.cot_up, L_up = pb.L_up, Ldot = pb.Ldot;
  const T c_g = p.drift.c_g, m_B = p.drift.m_B, a0 = c_g + T(0.5), kappa_L = p.kappa_L;
  const T G = std::min(isp, T(0.5) + cot_up);          // |w_g w_e - w_e^2 cot phi| <= G |omega|^2
  const T Wldot = pb.Pb + T(2) * kappa_L * Dw;         // | |omega| dl/dt |
  const T Wqdot = T(2) * Om * Om * isp + T(2) * Dw;  // |omega| |dq/dt|
  const T A1 = (Om * Om * isp + Dw + Om * Ldot * a0 + (T(1) + m_B + L_up * a0) * Dw) * p.inv_brake +
               (Wldot + kappa_L * Dw + kappa_L * Wqdot) * p.inv_lambda_min;
  const T Z_up = Om * Om * (c_g + G);
  const T geodot = Dw * Om + Om * (Dw + Om * Om * isp) * (T(1) + T(2) * cot_up) + Om * Om * Om * isp * isp;
  const T Zdot = c_g * (T(2) * Om * Om * Om * isp + T(2) * Dw * Om) + T(2) * c_g * Om * Dw + geodot;
  const T B1 = f.vdot_up + (Wldot + kappa_L * Dw) * Z_up + kappa_L * Om * Zdot;
  return pb.P * A1 + B1;
}

// H_c's K, where cot(hi) can turn negative in the period: H_0's K0 and the
// extra terms of L cot(hi), (L^2 / 2) csc^2(hi) and (L^2 / 2) csc^2(hi) v;
// |cot hi| <= C1, csc^2 hi <= C2, |d hi/dt| <= hidot.
template <typename T>
KEEPOUT_ALWAYS_INLINE T hcRate(const SafetyParamsT<T>& p, const PeriodBounds<T>& pb, const PhiWindow<T>& f, T K0, T C1,
                               T C2, T hidot) {
  const T Om = pb.Om, L_up = pb.L_up, Ldot = pb.Ldot;
  const T A2 = (Om * (Ldot * C1 + L_up * C2 * hidot + L_up * Ldot * C2 + L_up * L_up * C1 * C2 * hidot) +
                (L_up * C1 + T(0.5) * L_up * L_up * C2) * pb.Dw) * p.inv_brake;
  const T B2 = L_up * Ldot * C2 * Om + L_up * L_up * C2 * C1 * hidot * Om + T(0.5) * L_up * L_up * C2 * f.vdot_up;
  return K0 + pb.P * A2 + B2;
}

// Cone t's rows for the bound N (the table of S9, "The hold margin"); none
// when S3's H_i cannot fall below h_floor = max(H', 0) in the period.
template <typename T>
KEEPOUT_ALWAYS_INLINE void coneRows(const SafetyParamsT<T>& p, const PeriodBounds<T>& pb, const KeptCone<T>& t,
                                    T h_floor, T L, const Vec3T<T>& w, FilterRows<T>& rows) {
  using Vec = Vec3T<T>;
  const T h_s3 = t.delta - L;
  if (h_s3 - pb.reach > h_floor) return;  // far: H'_i >= H_i stays above
  const PhiWindow<T> f = phiWindow(p, pb, t);
  // hi = phi + L over the period: sin(hi) >= sin_hi_lo, |cot hi| <= C1, csc^2 hi <= C2.
  const T sin_hi_lo = t.sin_hi - pb.reach;
  if (!t.general || !(f.sin_lo > T(0)) || !(sin_hi_lo > T(0))) {
    // H'_i >= H_S3 always, and it is H'_i on the S3 piece: S3's row and margin (S5).
    rows.add(p, Vec(-p.inv_brake * w), -t.v, h_s3,
             pb.nu_energy + std::min(T(0.5) * p.period * f.vdot_up, pb.Om - t.v));
    return;
  }
  const T ish = T(1) / sin_hi_lo;
  const T C1 = (std::abs(t.cos_hi) + pb.reach) * ish, C2 = ish * ish;
  const T hidot = pb.Om * (T(1) + pb.Pb);  // |d hi/dt|
  // s over the period: |ds/dt| <= |dn/dt| + |d omega_hat/dt| + (|dL/dt| A + L |dA/dt|) / 2.
  const T a0 = p.drift.c_g + T(0.5);
  const T sdot_up = pb.W_low > T(0) ? pb.Om * f.isp + pb.Dw / pb.W_low +
                                          T(0.5) * (pb.Ldot * (a0 + C1) + pb.L_up * C2 * hidot)
                                    : std::numeric_limits<T>::infinity();
  if (t.away || t.s < p.period * sdot_up) rows.add(p, Vec::Zero(), -t.v, t.delta, T(0.5) * p.period * f.vdot_up);
  if (t.away && !(t.s > -p.period * sdot_up)) return;  // d delta/dt = -v: delta's row alone
  const T K0 = h0Rate(p, pb, f);
  rows.add(p, t.a0, t.b0, t.h0, T(0.5) * p.period * K0);
  if (t.cos_hi - pb.reach < T(0)) rows.add(p, t.ac, t.bc, t.hc, T(0.5) * p.period * hcRate(p, pb, f, K0, C1, C2, hidot));
}

}  // namespace
}  // namespace keepout::detail
