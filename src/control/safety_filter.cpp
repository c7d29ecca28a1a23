#include "keepout/control/safety_filter.hpp"

#include <numbers>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "keepout/control/box_rows_qp.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// The part of cone i's approach (S1) that the filter's cheap bounds share
// with it: the axis in the body frame, g x y_B (|.| = sin phi) and g . y_B.
template <typename T>
struct ConeGeometry {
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

}  // namespace

template <typename T>
ConeApproachT<T> coneApproach(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                              std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x) {
  ConeGeometry<T> geo;
  coneGeometry<T>(cones_N, i, x, geo);
  return approachFrom<T>(cones_N, i, buffer_rad, x, geo);
}

template <typename T>
T stoppingAngle(const std::type_identity_t<Mat3T<T>>& inertia_B, const std::type_identity_t<Vec3T<T>>& omega_BN_B,
                const std::type_identity_t<BrakingEnvelopeT<T>>& env) {
  const T brake = env.guaranteedBrake();
  if (!(brake > T(0))) return std::numeric_limits<T>::infinity();
  if (!std::isfinite(brake)) return T(0);
  return T(0.5) * omega_BN_B.dot(inertia_B * omega_BN_B) / brake;  // E / (U_bar - d_bar)   (S3) [rad]
}

template <typename T>
T brakingBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                 const std::type_identity_t<BrakingEnvelopeT<T>>& env, std::type_identity_t<T> buffer_rad,
                 const std::type_identity_t<AttitudeStateT<T>>& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<T>::infinity();
  const T stop = stoppingAngle<T>(inertia_B, x.omega_BN_B, env);
  T best = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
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

namespace {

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
      detail::brakingAngleSeries(L, sin, cos);  // where L usually lies; a third of sincos's cost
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

template <typename T>
T directionalBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                     const std::type_identity_t<BrakingEnvelopeT<T>>& env, const std::type_identity_t<BrakeDriftT<T>>& drift,
                     std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x, int* cone) {
  if (cone) *cone = -1;
  if (cones_N.empty()) return std::numeric_limits<T>::infinity();
  const T L = stoppingAngle<T>(inertia_B, x.omega_BN_B, env);  // S3's braking distance [rad]
  const AngleSinCos<T> sc(L);
  const T w_norm = x.omega_BN_B.norm();
  T best = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
    const T h = directionalTerms<T>(coneApproach<T>(cones_N, i, buffer_rad, x), w_norm, drift, L, sc).h();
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
  const DirectionalTerms<T> t = directionalTerms<T>(coneApproach<T>(cones_N, i, buffer_rad, x), x.omega_BN_B.norm(),
                                                    drift, L, AngleSinCos<T>(L));
  return branchRate<T>(t, activeBranch(t), cones_N[i].g, x.omega_BN_B, inertia_B, Mat3T<T>(inertia_B.inverse()),
                       drift, env.guaranteedBrake());
}

template <typename T>
Result<SafetyFilterT<T>> SafetyFilterT<T>::make(const SafetyConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                        const BrakingEnvelope& env, double control_period) {
  if (cones_N.moving())
    return Error{ErrorCode::InvalidArgument, "the safety filter's braking barrier holds for fixed cone axes only: no axis_rate"};
  if (!env.max_torque_B.allFinite() || !(env.max_torque_B.minCoeff() > 0.0))
    return Error{ErrorCode::InvalidArgument,
        "the safety filter needs a finite torque box with every component > 0: set [actuator] max_torque"};
  if (!(env.guaranteedBrake() > 0.0))
    return Error{ErrorCode::InvalidArgument, "the safety filter needs min_k max_torque_k > disturbance.bound (the braking left "
                                "after the worst disturbance): raise [actuator] max_torque or lower "
                                "[disturbance] bound"};
  if (!(control_period > 0.0)) return Error{ErrorCode::InvalidArgument, "the safety filter needs control_period > 0"};
  if (!(cfg.alpha > 0.0 && cfg.alpha * control_period <= 1.0))
    return Error{ErrorCode::InvalidArgument, "safety.alpha must be in (0, 1/control_period]"};
  if (!(cfg.buffer_rad >= 0.0)) return Error{ErrorCode::InvalidArgument, "safety.buffer_deg must be >= 0"};
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
    return Error{ErrorCode::InvalidArgument, "the safety filter needs a symmetric positive-definite inertia"};
  // Formed in double, then rounded to T once.
  const double lambda_min = eig.eigenvalues().minCoeff();
  SafetyFilterT f;
  f.buffer_rad_ = static_cast<T>(cfg.buffer_rad);
  f.alpha_ = static_cast<T>(cfg.alpha);
  f.cones_N_ = cones_N.cast<T>();
  f.J_B_ = inertia_B.cast<T>();
  f.J_inv_B_ = inertia_B.inverse().cast<T>();
  f.env_ = env.cast<T>();
  f.T_ = static_cast<T>(control_period);
  f.brake_ = static_cast<T>(env.guaranteedBrake());
  f.u_norm_ = static_cast<T>(env.max_torque_B.norm());
  f.inv_lambda_min_ = static_cast<T>(1.0 / lambda_min);
  f.inv_brake_ = static_cast<T>(1.0 / env.guaranteedBrake());
  f.kappa_L_ = static_cast<T>(eig.eigenvalues().maxCoeff() / (2.0 * env.guaranteedBrake()));
  f.half_spread_ = static_cast<T>(0.5 * (eig.eigenvalues().maxCoeff() - lambda_min));
  f.drift_ = BrakeDriftT<T>::make(inertia_B, env);
  return f;
}

template <typename T>
T SafetyFilterT<T>::barrier(const AttitudeStateT<T>& x, int* cone) const {
  return directionalBarrier<T>(cones_N_, J_B_, env_, drift_, buffer_rad_, x, cone);
}

namespace {

// argmin u^T H u / 2 + c^T u over the box |u_k| <= U_k, H symmetric
// positive-definite (S7). Exact: each component is free, at -U_k or at +U_k;
// the one pattern whose free part solves H u = -c inside the box, with the
// gradient H u + c pointing out of the box at every bound, is the minimiser.
// The patterns are tried in a fixed order, so ties resolve deterministically.
template <typename T>
Vec3T<T> minimiseOverBox(const Mat3T<T>& H, const Mat3T<T>& H_inv, const Vec3T<T>& c, const Vec3T<T>& U) {
  using Vec = Vec3T<T>;
  const auto kkt = [&](const Vec& u) {
    const Vec Hu = H * u;
    const Vec grad = Hu + c;
    for (int a = 0; a < 3; ++a) {
      const bool lower = u[a] == -U[a], upper = u[a] == U[a];
      if ((lower && grad[a] < T(0)) || (upper && grad[a] > T(0))) return false;
      if (!lower && !upper &&
          std::abs(grad[a]) > tol::Precision<T>::kBoxStationarity * (std::abs(c[a]) + std::abs(Hu[a])))
        return false;
    }
    return true;
  };
  // The clipped unconstrained minimiser is exact when H is diagonal (the
  // usual principal-axes inertia): try it before the patterns.
  const Vec clipped = (-(H_inv * c)).cwiseMax(-U).cwiseMin(U);
  if (kkt(clipped)) return clipped;
  Vec best = clipped;
  for (int code = 0; code < 27; ++code) {
    int state[3];  // 0 free, 1 at -U, 2 at +U
    for (int a = 0, r = code; a < 3; ++a, r /= 3) state[a] = r % 3;
    Vec u = Vec::Zero();
    int free_idx[3], n_free = 0;
    for (int a = 0; a < 3; ++a) {
      if (state[a] == 0) free_idx[n_free++] = a;
      else u[a] = state[a] == 1 ? -U[a] : U[a];
    }
    if (n_free > 0) {
      Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> Hff(n_free, n_free);
      Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 3, 1> rhs(n_free);
      for (int i = 0; i < n_free; ++i) {
        rhs[i] = -c[free_idx[i]];
        for (int a = 0; a < 3; ++a)
          if (state[a] != 0) rhs[i] -= H(free_idx[i], a) * u[a];
        for (int j = 0; j < n_free; ++j) Hff(i, j) = H(free_idx[i], free_idx[j]);
      }
      const Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 3, 1> uf = Hff.ldlt().solve(rhs);
      bool inside = true;
      for (int i = 0; i < n_free; ++i) {
        inside = inside && uf[i] >= -U[free_idx[i]] && uf[i] <= U[free_idx[i]];
        u[free_idx[i]] = uf[i];
      }
      if (!inside) continue;
    }
    const Vec grad = H * u + c;
    bool optimal = true;
    for (int a = 0; a < 3; ++a)
      optimal = optimal && (state[a] != 1 || grad[a] >= T(0)) && (state[a] != 2 || grad[a] <= T(0));
    if (optimal) return u;
  }
  return best;  // rounding left no pattern exactly optimal: the clipped unconstrained minimiser
}

// What the rows need of one cone near enough to need one (S9, "The hold
// margin"): its terms and the rates of its branches H_0 and H_c, which do
// not depend on the torque bound N. No default initialisers: a step
// declares kMaxCones of them and fills each one it reads.
template <typename T>
struct KeptCone {
  T delta, sin_phi, cos_phi, v;  // S1 [rad], [-], [-], [rad/s]
  T s, h0, hc, sin_hi, cos_hi;   // S9's s [-], H_0 and H_c [rad], of hi = phi + L [-]
  bool general;                  // S9's rows (defined, not on the S3 piece); else S3's row
  bool away;                     // s <= 0: H'_i = delta
  Vec3T<T> a0, ac;               // a_u (= a_d) of H_0 and H_c [rad/(N*m*s)]
  T b0, bc;                      // b of H_0 and H_c [rad/s]
};

}  // namespace

template <typename T>
SafetyStepT<T> SafetyFilterT<T>::apply(const AttitudeStateT<T>& x, const Vec& tau_nom_B, T h_w) const {
  using P_ = tol::Precision<T>;
  using D = DirectionalTerms<T>;
  SafetyStepT<T> out;
  const Vec& U = env_.max_torque_B;
  const Vec& w = x.omega_BN_B;
  const Vec u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);  // the box projection (S6)
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (cones_N_.empty()) return out;
  const T d_bar = env_.disturbance_bound, bk = brake_;
  const T wn = w.norm();
  // S5's bounds over one period for held torques of norm <= N: |omega| <= Om,
  // |d omega/dt| <= Dw. With wheels, |G h| grows by at most T (N + d_bar) (S8).
  struct Hold {
    T P, Om, Dw, reach;  // N + d_bar [N*m], [rad/s], [rad/s^2], [rad]
  };
  const auto hold = [&](T N) {
    Hold hb{N + d_bar, T(0), T(0), T(0)};
    const T h_up = env_.stored_momentum ? h_w + T_ * hb.P : T(0);
    const auto accel = [&](T rate) { return (hb.P + half_spread_ * rate * rate + rate * h_up) * inv_lambda_min_; };
    hb.Om = wn + T(2) * T_ * accel(wn);
    hb.Dw = accel(hb.Om);
    for (int it = 0; it < 8 && wn + T_ * hb.Dw > hb.Om; ++it) {
      hb.Om = wn + T(2) * T_ * hb.Dw;
      hb.Dw = accel(hb.Om);
    }
    hb.reach = T_ * hb.Om * (T(1) + hb.P * inv_brake_);  // S3's H_i falls by at most this in a period [rad]
    return hb;
  };
  const T L = stoppingAngle<T>(J_B_, w, env_);
  // Cheap lower bounds of S3's H_i <= H'_i first (from bounds of asin,
  // lowered by kSafetySlack): a cone whose bound clears both the smallest H'
  // so far and, by one period's fall at the box's largest torque, max(H', 0)
  // is neither the minimum nor in need of a row, and its angle phi is never
  // formed. Smallest bound first, so that the minimum comes early.
  const T reach_max = hold(u_norm_).reach;
  std::array<T, kMaxCones> lb;
  std::array<ConeGeometry<T>, kMaxCones> geo;  // kept for the cones whose terms are formed
  int first = 0;
  for (int i = 0; i < cones_N_.size(); ++i) {
    ConeGeometry<T>& gi = geo[static_cast<std::size_t>(i)];
    coneGeometry<T>(cones_N_, i, x, gi);
    const T sin_phi = gi.sin_phi, cos_phi = gi.cos_phi;
    // asin(s) >= s + s^3 / 6 (its series has no negative term); asin(s) <= s pi / 2 (it is convex).
    const T phi_lb =
        cos_phi > T(0) ? sin_phi * (T(1) + sin_phi * sin_phi * T(1.0 / 6.0)) : T(std::numbers::pi) - T(0.5 * std::numbers::pi) * sin_phi;
    const T off = cones_N_[i].half_angle + buffer_rad_ + L;
    lb[static_cast<std::size_t>(i)] = (phi_lb - off) - P_::kSafetySlack * (phi_lb + std::abs(off)) - P_::kSafetyFloor;
    if (lb[static_cast<std::size_t>(i)] < lb[static_cast<std::size_t>(first)]) first = i;
  }
  const AngleSinCos<T> sc(L);
  KeptCone<T> kept[kMaxCones];  // filled for k < n_kept
  int n_kept = 0;
  Vec n_min = Vec::Zero();  // n of out.cone (S1), for S7's braking
  out.h_min = std::numeric_limits<T>::infinity();
  for (int j = 0; j < cones_N_.size(); ++j) {
    const int i = j == 0 ? first : (j <= first ? j - 1 : j);
    const T l_i = lb[static_cast<std::size_t>(i)];
    if (l_i > out.h_min && l_i - reach_max > std::max(out.h_min, T(0))) continue;
    const D t = directionalTerms<T>(approachFrom<T>(cones_N_, i, buffer_rad_, x, geo[static_cast<std::size_t>(i)]), wn,
                                    drift_, L, sc);
    const T h = t.h();
    if (h < out.h_min || (h == out.h_min && i < out.cone)) {
      out.h_min = h;
      out.cone = i;
      n_min = t.k.n_B;
    }
    if (t.k.delta - L - reach_max > std::max(out.h_min, T(0))) continue;  // no row at any N
    KeptCone<T>& kc = kept[n_kept++];
    kc.delta = t.k.delta;
    kc.sin_phi = t.k.sin_phi;
    kc.cos_phi = t.k.cos_phi;
    kc.v = t.k.v;
    kc.s = t.s;
    kc.h0 = t.h0;
    kc.sin_hi = t.sin_hi;
    kc.cos_hi = t.cos_hi;
    kc.general = t.defined && t.piece != D::Piece::S3;
    kc.away = t.piece == D::Piece::Away;
    if (!kc.general) continue;
    const BarrierRateT<T> r0 = branchRate<T>(t, Branch::H0, cones_N_[i].g, w, J_B_, J_inv_B_, drift_, bk);
    kc.a0 = r0.a_u;
    kc.b0 = r0.b;
    if (t.cos_hi - reach_max < T(0)) {
      const BarrierRateT<T> rc = hcFromH0<T>(t, r0, w, bk);
      kc.ac = rc.a_u;
      kc.bc = rc.b;
      kc.hc = t.hc();
    }
  }
  // The rows for held torques of norm <= N (S9, "The hold margin").
  constexpr int kRows = 2 * kMaxCones;
  std::array<Vec, kRows> a;
  std::array<T, kRows> b;
  int m = 0;
  const T c_g = drift_.c_g, m_B = drift_.m_B, a0 = c_g + T(0.5);
  const auto rows = [&](T N) {
    const Hold hb = hold(N);
    const T Om = hb.Om, Dw = hb.Dw, P = hb.P;
    const T Pb = P * inv_brake_;  // (N + d_bar) / (U_bar - d_bar) [-]
    const T nu_energy = T(0.5) * T_ * Dw * Pb;
    const T L_up = std::min(L + T_ * Om * Pb, kappa_L_ * Om * Om);  // L over the period [rad]
    const T W_low = wn - T_ * Dw;                                  // |omega| over the period >= W_low
    const T Ldot = Om * Pb;                                        // |dL/dt|
    m = 0;
    // rate(u) - d_bar |a_u| >= -alpha value + nu  as  (-a_u) . u <= b - d_bar |a_u| + alpha value - nu
    const auto row = [&](const Vec& a_u, T b_r, T value, T nu) {
      a[static_cast<std::size_t>(m)] = -a_u;
      b[static_cast<std::size_t>(m)] = b_r - d_bar * a_u.norm() + alpha_ * value - nu;
      ++m;
    };
    for (int k = 0; k < n_kept; ++k) {
      const KeptCone<T>& t = kept[k];
      const T h_s3 = t.delta - L;
      if (h_s3 - hb.reach > std::max(out.h_min, T(0))) continue;  // far: H'_i >= H_i stays above
      // phi over the period: sin(phi) >= sin_lo, |cot(phi)| <= cot_up.
      const T r_ang = T_ * Om;
      const T sin_lo = t.sin_phi - r_ang;
      const T isp = T(1) / sin_lo;  // csc(phi) over the period, where sin_lo > 0
      const T cot_up = sin_lo > T(0) ? (std::abs(t.cos_phi) + r_ang) * isp : std::numeric_limits<T>::infinity();
      const T vdot_up = Dw + Om * Om * (T(0.5) + cot_up);  // |dv/dt|   (S5)
      // hi = phi + L over the period: sin(hi) >= sin_hi_lo, |cot hi| <= C1, csc^2 hi <= C2.
      const T sin_hi_lo = t.sin_hi - hb.reach;
      if (!t.general || !(sin_lo > T(0)) || !(sin_hi_lo > T(0))) {
        // H'_i >= H_S3 always, and it is H'_i on the S3 piece: S3's row and margin (S5).
        row(Vec(-inv_brake_ * w), -t.v, h_s3, nu_energy + std::min(T(0.5) * T_ * vdot_up, Om - t.v));
        continue;
      }
      const T G = std::min(isp, T(0.5) + cot_up);  // |w_g w_e - w_e^2 cot phi| <= G |omega|^2
      const T ish = T(1) / sin_hi_lo;
      const T C1 = (std::abs(t.cos_hi) + hb.reach) * ish, C2 = ish * ish;
      const T hidot = Om * (T(1) + Pb);  // |d hi/dt|
      // s over the period: |ds/dt| <= |dn/dt| + |d omega_hat/dt| + (|dL/dt| A + L |dA/dt|) / 2.
      const T sdot_up = W_low > T(0) ? Om * isp + Dw / W_low + T(0.5) * (Ldot * (a0 + C1) + L_up * C2 * hidot)
                                     : std::numeric_limits<T>::infinity();
      if (t.away || t.s < T_ * sdot_up) row(Vec::Zero(), -t.v, t.delta, T(0.5) * T_ * vdot_up);  // d delta/dt = -v
      if (t.away && !(t.s > -T_ * sdot_up)) continue;
      // H_0: nu = T K / 2 with K >= (N + d_bar) |d a_u/dt| + |db/dt| over the period.
      const T Wldot = Pb + T(2) * kappa_L_ * Dw;           // | |omega| dl/dt |
      const T Wqdot = T(2) * Om * Om * isp + T(2) * Dw;   // |omega| |dq/dt|
      const T A1 = (Om * Om * isp + Dw + Om * Ldot * a0 + (T(1) + m_B + L_up * a0) * Dw) * inv_brake_ +
                   (Wldot + kappa_L_ * Dw + kappa_L_ * Wqdot) * inv_lambda_min_;
      const T Z_up = Om * Om * (c_g + G);
      const T geodot = Dw * Om + Om * (Dw + Om * Om * isp) * (T(1) + T(2) * cot_up) + Om * Om * Om * isp * isp;
      const T Zdot = c_g * (T(2) * Om * Om * Om * isp + T(2) * Dw * Om) + T(2) * c_g * Om * Dw + geodot;
      const T B1 = vdot_up + (Wldot + kappa_L_ * Dw) * Z_up + kappa_L_ * Om * Zdot;
      const T K0 = P * A1 + B1;
      row(t.a0, t.b0, t.h0, T(0.5) * T_ * K0);
      if (t.cos_hi - hb.reach < T(0)) {
        // H_c, where cot(hi) can turn negative in the period: its extra terms.
        const T A2 = (Om * (Ldot * C1 + L_up * C2 * hidot + L_up * Ldot * C2 + L_up * L_up * C1 * C2 * hidot) +
                      (L_up * C1 + T(0.5) * L_up * L_up * C2) * Dw) * inv_brake_;
        const T B2 = L_up * Ldot * C2 * Om + L_up * L_up * C2 * C1 * hidot * Om + T(0.5) * L_up * L_up * C2 * vdot_up;
        row(t.ac, t.bc, t.hc, T(0.5) * T_ * (K0 + P * A2 + B2));
      }
    }
  };
  const auto meets = [&](const Vec& u) {
    for (int j = 0; j < m; ++j)
      if (a[static_cast<std::size_t>(j)].dot(u) > b[static_cast<std::size_t>(j)]) return false;
    return true;
  };
  // The margins depend on how large the held torque is (S5). Try the bound
  // |clamp(tau_nom)| first, then the answer's norm, then the box's largest
  // torque, which always holds: each answer is kept only if its norm is
  // within the bound its rows were built with. A larger bound only tightens
  // every row, so an empty polyhedron stays empty.
  T bound = u0.norm();
  rows(bound);
  if (meets(u0)) return out;  // nothing binds: u0 (= tau_nom_B unless clipped)
  out.active = true;
  int pass = 0;
  if (m == 1 && !out.clipped) {
    // One row and tau_nom in the box: where u0 moved onto the row's plane is
    // in the box too, it is the first pass's answer (solveBoxRowsQp's closed
    // form). When its norm exceeds the bound, the first pass would fail and
    // set the second's bound from it: start there, and solve once, not twice.
    const Vec& a1 = a[0];
    const T a2 = a1.squaredNorm(), viol = a1.dot(u0) - b[0], tol = P_::kSafetyProjection;
    if (a2 > T(0) && viol * viol > tol * tol * a2) {  // else the first pass keeps u0
      const Vec p = u0 - (viol / a2) * a1;
      if ((p.cwiseAbs().array() <= U.array()).all() && p.squaredNorm() > bound * bound) {
        bound = std::min(u_norm_, T(1.05) * p.norm());
        rows(bound);
        pass = 1;
      }
    }
  }
  for (; pass < 3; ++pass) {
    const BoxRowsQpResult<T> q = solveBoxRowsQp<T, kRows>(tau_nom_B, U, a, b, m, P_::kSafetyProjection);
    if (!q.feasible) break;
    const Vec u = q.u.cwiseMax(-U).cwiseMin(U);
    if (u.squaredNorm() <= bound * bound || pass == 2) {
      out.tau_B = u;
      return out;
    }
    // 5 % headroom: the tighter rows move the answer a little further, so
    // the second pass usually holds and the third (the box's |U|) is rare.
    bound = pass == 0 ? std::min(u_norm_, T(1.05) * u.norm()) : u_norm_;
    rows(bound);
  }
  // S7: no torque keeps the rows. Apply the best braking torque: the one in
  // the box that maximises the critical cone's barrier at the end of the
  // period, predicted to second order in T.
  out.infeasible = true;
  const Vec c = w / T_ + T(0.5) * brake_ * (J_inv_B_ * n_min);
  out.tau_B = minimiseOverBox<T>(J_inv_B_, J_B_, c, U);
  return out;
}

// The two scalars of the control path (docs/precision.md).
template class SafetyFilterT<double>;
template class SafetyFilterT<float>;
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
