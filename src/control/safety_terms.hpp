#pragma once
// The terms of the filter's barrier, shared by the public barrier functions
// (safety_barrier.cpp) and the filter's step (safety_filter.cpp): the
// approach to one cone (S1), S3's stopping angle, and one cone's terms of
// S9's direction-aware barrier with the rates of its branches
// (docs/safety.md). Private to src/control.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "keepout/control/safety_filter.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

template <typename T>
T stoppingAngle(const std::type_identity_t<Mat3T<T>>& inertia_B, const std::type_identity_t<Vec3T<T>>& omega_BN_B,
                const std::type_identity_t<BrakingEnvelopeT<T>>& env) {
  const T brake = env.guaranteedBrake();
  if (!(brake > T(0))) return std::numeric_limits<T>::infinity();
  if (!std::isfinite(brake)) return T(0);
  return T(0.5) * omega_BN_B.dot(inertia_B * omega_BN_B) / brake;  // E / (U_bar - d_bar)   (S3) [rad]
}

namespace detail {
// Internal linkage, as for the file-local helpers they are: each source
// that includes this header inlines them as its own.
namespace {

// The part of cone i's approach (S1) that the filter's cheap bounds share
// with it: the axis in the body frame, g x y_B (|.| = sin phi) and g . y_B.
// Left uninitialised on purpose: coneGeometry writes every field before
// any read, and zeroing the step's array of them would add kMaxCones
// records of stores to the filter's first loop.
template <typename T>
struct ConeGeometry {  // NOLINT(cppcoreguidelines-pro-type-member-init): see above
  Vec3T<T> c;   // g x y_B [-]
  T sin_phi;    // |c| [-]
  T cos_phi;    // g . y_B [-]
};

// Written in place: a returned copy is reloaded in wider pieces than it was
// stored in, which stalls the filter's first loop on store forwarding.
template <typename T>
void coneGeometry(const ConeSetT<T>& cones_N, int i, const AttitudeStateT<T>& x, ConeGeometry<T>& out) {
  const Vec3T<T>& g = cones_N[i].g;
  const Vec3T<T> y_B = x.R_NB.transpose() * cones_N[i].axis;
  out.c = g.cross(y_B);
  out.sin_phi = out.c.norm();
  out.cos_phi = g.dot(y_B);
}

template <typename T>
ConeApproachT<T> approachFrom(const ConeSetT<T>& cones_N, int i, T buffer_rad, const AttitudeStateT<T>& x,
                              const ConeGeometry<T>& geo) {
  using Vec = Vec3T<T>;
  ConeApproachT<T> k;
  const Vec& g = cones_N[i].g;
  const T s = geo.sin_phi;
  k.cos_phi = geo.cos_phi;
  k.sin_phi = s;
  // phi = atan2(s, cos phi), through whichever of asin and acos is well
  // conditioned: each argument stays below 0.7072 in magnitude, away from
  // the ends where their slopes blow up, and both cost a third of atan2.
  const T c = k.cos_phi;
  k.phi = std::abs(c) <= s ? std::acos(c) : (c > T(0) ? std::asin(s) : T(std::numbers::pi) - std::asin(s));
  k.delta = k.phi - cones_N[i].half_angle - buffer_rad;
  if (s > tol::Precision<T>::kSafetyAxisSin) {
    k.n_B = geo.c / s;
    k.v = x.omega_BN_B.dot(k.n_B);
  } else {
    // g is (anti)parallel to the axis: every direction leads toward the
    // edge, so the closing speed is the boresight's whole speed |omega x g|.
    const Vec w_perp = x.omega_BN_B - x.omega_BN_B.dot(g) * g;
    k.v = w_perp.norm();
    k.n_B = k.v > T(0) ? Vec(w_perp / k.v) : Vec(g.unitOrthogonal());
  }
  return k;
}

// Both from one argument: g++ (and clang) join the pair into one sincos call
// where the C library has it (glibc's gives the same values as sin and cos),
// and the code stays standard C++.
template <typename T>
void sinCos(T r, T& s, T& c) {
  s = std::sin(r);
  c = std::cos(r);
}

// sin and cos of S3's braking distance L, shared by the cones' windows.
template <typename T>
struct AngleSinCos {
  T sin = T(0), cos = T(1);
  explicit AngleSinCos(T L) {
    if (L >= T(0) && L <= T(tol::kSafetySeriesAngle)) {
      brakingAngleSeries(L, sin, cos);  // where L usually lies; a third of sincos's cost
    } else if (std::isfinite(L)) {
      sinCos(L, sin, cos);
    }
  }
};

// One cone's terms of S9 at x: H'_i, its branches and their rates.
//   H'_i = min(delta, max(H_int, H_S3)),  H_int = min(H_0, H_c)          (S9)
//   H_0  = delta - L (c + m_B) - L^2 (c_g + 1/2) / 2,  H_c = H_0 + (L^2 / 2) cot(hi),  H_S3 = delta - L
// with hi = phi + L; the identity holds because A = c_g + 1/2 + max(0, -cot hi).
template <typename T>
struct DirectionalTerms {
  ConeApproachT<T> k;
  T L = T(0);          // S3's braking distance E / (U_bar - d_bar) [rad]
  T w_norm = T(0);     // |omega| [rad/s]
  T c = T(0);          // v / |omega| [-]
  T s = T(1);          // c + m_B + A L / 2 [-]
  T h0 = T(0);         // H_0 [rad]
  T sin_hi = T(0), cos_hi = T(-1);  // of hi = phi + L [-]
  bool defined = false;  // n, hi < pi and the braking are defined; else the factor is 1
  enum class Piece { Away, Interior, S3 } piece = Piece::S3;  // s <= 0, 0 < s < 1, s >= 1 (or undefined)
  T hc() const { return h0 + T(0.5) * L * L * cos_hi / sin_hi; }
  T h() const {
    if (!(L > T(0))) return k.delta;
    if (piece == Piece::S3) return k.delta - L;
    if (piece == Piece::Away) return k.delta;
    return cos_hi < T(0) ? std::min(h0, hc()) : h0;  // = delta - L s
  }
};

template <typename T>
DirectionalTerms<T> directionalTerms(const ConeApproachT<T>& k, T w_norm, const BrakeDriftT<T>& drift, T L,
                                     const AngleSinCos<T>& sc) {
  using D = DirectionalTerms<T>;
  D t;
  t.k = k;
  t.L = L;
  t.w_norm = w_norm;
  t.c = t.w_norm > T(0) ? t.k.v / t.w_norm : T(0);
  // The factor is 1 (S3's H_i) where n is undefined, where hi reaches pi
  // (cot unbounded) and without guaranteed braking (m_B infinite).
  if (!(std::isfinite(L) && std::isfinite(drift.m_B) && t.k.sin_phi > tol::Precision<T>::kSafetyAxisSin &&
        t.k.phi + L < T(std::numbers::pi)))
    return t;
  // sin and cos of phi + L from those of phi and L.
  const T sL = sc.sin, cL = sc.cos;
  t.sin_hi = t.k.sin_phi * cL + t.k.cos_phi * sL;
  t.cos_hi = t.k.cos_phi * cL - t.k.sin_phi * sL;
  if (!(t.sin_hi > T(0))) return t;
  t.defined = true;
  const T A = drift.c_g + T(0.5) + std::max(T(0), -t.cos_hi / t.sin_hi);
  t.s = t.c + drift.m_B + T(0.5) * A * L;
  t.h0 = t.k.delta - L * (t.c + drift.m_B) - T(0.5) * L * L * (drift.c_g + T(0.5));
  t.piece = t.s <= T(0) ? D::Piece::Away : (t.s < T(1) ? D::Piece::Interior : D::Piece::S3);
  return t;
}

enum class Branch { Delta, H0, Hc, S3 };

// H_c's rate from H_0's: H_c = H_0 + (L^2 / 2) cot(hi) adds
// L cot(hi) dL/dt - (L^2 / 2) csc^2(hi) (dL/dt - v).
template <typename T>
BarrierRateT<T> hcFromH0(const DirectionalTerms<T>& t, BarrierRateT<T> r, const Vec3T<T>& w, T brake) {
  if (!(t.w_norm > T(0))) return r;  // at rest L = 0
  const T L = t.L, csc2 = T(1) / (t.sin_hi * t.sin_hi);
  r.a_u += (L * t.cos_hi / t.sin_hi - T(0.5) * L * L * csc2) / brake * w;
  r.a_d = r.a_u;
  r.b += T(0.5) * L * L * csc2 * t.k.v;
  return r;
}

// d/dt of one branch of H'_i (S9) as an affine function of the held torque
// and the disturbance: a_u . u + a_d . d + b (a_d = a_u).
template <typename T>
BarrierRateT<T> branchRate(const DirectionalTerms<T>& t, Branch br, const Vec3T<T>& g, const Vec3T<T>& w,
                           const Mat3T<T>& inertia_B, const Mat3T<T>& J_inv, const BrakeDriftT<T>& drift, T brake) {
  using Vec = Vec3T<T>;
  BarrierRateT<T> r;
  r.b = -t.k.v;  // d delta/dt = -v   (S1)
  const T W = t.w_norm;
  if (br == Branch::Delta || !(W > T(0))) return r;  // at rest L, its rate and L dc/dt vanish
  const Vec dL = (T(1) / brake) * w;                 // dL/dt = omega . (u + d) / (U_bar - d_bar)   (S2)
  if (br == Branch::S3) {
    r.a_u = r.a_d = -dL;
    return r;
  }
  // dH_0/dt = -v - (c + m_B + L (c_g + 1/2)) dL/dt - L dc/dt, and with l = L / |omega|^2, q = n - c w_hat:
  //   L dc/dt = l |omega| (q . J^-1 (u + d + gamma) + w_g w_e - w_e^2 cot phi),  gamma = -omega x J omega.
  const T L = t.L;
  const T l = L / (W * W);
  const Vec& n = t.k.n_B;
  const Vec e = n.cross(g);  // the unit of y_B normal to g: n = g x e
  const Vec q = n - (t.c / W) * w;
  const Vec Jq = J_inv * q;
  const T w_g = w.dot(g), w_e = w.dot(e);
  const T geo = w_g * w_e - w_e * w_e * t.k.cos_phi / t.k.sin_phi;
  const Vec gamma = -w.cross(inertia_B * w);
  const T gain = t.c + drift.m_B + L * (drift.c_g + T(0.5));  // of dL/dt
  r.b += -l * W * (Jq.dot(gamma) + geo);
  r.a_u = r.a_d = -gain * dL - l * W * Jq;
  return br == Branch::Hc ? hcFromH0(t, r, w, brake) : r;
}

// The rate of the branch that is H'_i at x.
template <typename T>
Branch activeBranch(const DirectionalTerms<T>& t) {
  using D = DirectionalTerms<T>;
  if (t.piece == D::Piece::S3) return Branch::S3;
  if (t.piece == D::Piece::Away) return Branch::Delta;
  return t.cos_hi < T(0) && t.hc() < t.h0 ? Branch::Hc : Branch::H0;
}

}  // namespace
}  // namespace detail
}  // namespace keepout
