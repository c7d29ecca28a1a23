#include "keepout/control/safety_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "keepout/control/box_rows_qp.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

template <typename T>
ConeApproachT<T> coneApproach(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                              std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x) {
  using Vec = Vec3T<T>;
  ConeApproachT<T> k;
  const ConeT<T>& cone = cones_N[i];
  const Vec& g = cones_N.boresight();
  const Vec y_B = x.R_NB.transpose() * cone.axis;
  const Vec c = g.cross(y_B);  // |c| = sin(phi)
  const T s = c.norm();
  k.cos_phi = g.dot(y_B);
  k.sin_phi = s;
  k.phi = std::atan2(s, k.cos_phi);
  k.delta = k.phi - cone.half_angle - buffer_rad;
  if (s > tol::Precision<T>::kSafetyAxisSin) {
    k.n_B = c / s;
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

void sinCos(double r, double& s, double& c) { ::sincos(r, &s, &c); }
void sinCos(float r, float& s, float& c) { ::sincosf(r, &s, &c); }

// sin and cos of S3's braking distance L, shared by the cones' windows.
template <typename T>
struct AngleSinCos {
  T sin = T(0), cos = T(1);
  explicit AngleSinCos(T L) {
    if (std::isfinite(L)) sinCos(L, sin, cos);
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
DirectionalTerms<T> directionalTerms(const ConeSetT<T>& cones_N, int i, const BrakeDriftT<T>& drift, T buffer_rad,
                                     const AttitudeStateT<T>& x, T L, const AngleSinCos<T>& sc) {
  using D = DirectionalTerms<T>;
  D t;
  t.k = coneApproach<T>(cones_N, i, buffer_rad, x);
  t.L = L;
  t.w_norm = x.omega_BN_B.norm();
  t.c = t.w_norm > T(0) ? t.k.v / t.w_norm : T(0);
  // The factor is 1 (S3's H_i) where n is undefined, where hi reaches pi
  // (cot unbounded) and without guaranteed braking (m_B infinite).
  if (!(std::isfinite(L) && std::isfinite(drift.m_B) && t.k.sin_phi > tol::Precision<T>::kSafetyAxisSin &&
        t.k.phi + L < T(M_PI)))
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
  const Vec dL = w / brake;                          // dL/dt = omega . (u + d) / (U_bar - d_bar)   (S2)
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
  T gain = t.c + drift.m_B + L * (drift.c_g + T(0.5));  // of dL/dt
  r.b += -l * W * (Jq.dot(gamma) + geo);
  if (br == Branch::Hc) {
    // + d/dt (L^2 / 2) cot(hi) = L cot(hi) dL/dt - (L^2 / 2) csc^2(hi) (dL/dt - v)
    const T csc2 = T(1) / (t.sin_hi * t.sin_hi);
    gain += -L * t.cos_hi / t.sin_hi + T(0.5) * L * L * csc2;
    r.b += T(0.5) * L * L * csc2 * t.k.v;
  }
  r.a_u = r.a_d = -gain * dL - l * W * Jq;
  return r;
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
  T best = std::numeric_limits<T>::infinity();
  for (int i = 0; i < cones_N.size(); ++i) {
    const T h = directionalTerms<T>(cones_N, i, drift, buffer_rad, x, L, sc).h();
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
  const DirectionalTerms<T> t = directionalTerms<T>(cones_N, i, drift, buffer_rad, x, L, AngleSinCos<T>(L));
  return branchRate<T>(t, activeBranch(t), cones_N.boresight(), x.omega_BN_B, inertia_B, Mat3T<T>(inertia_B.inverse()),
                       drift, env.guaranteedBrake());
}

template <typename T>
SafetyFilterT<T> SafetyFilterT<T>::make(const SafetyConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                        const BrakingEnvelope& env, double control_period) {
  if (!env.max_torque_B.allFinite() || !(env.max_torque_B.minCoeff() > 0.0))
    throw std::invalid_argument(
        "the safety filter needs a finite torque box with every component > 0: set [actuator] max_torque");
  if (!(env.guaranteedBrake() > 0.0))
    throw std::invalid_argument("the safety filter needs min_k max_torque_k > disturbance.bound (the braking left "
                                "after the worst disturbance): raise [actuator] max_torque or lower "
                                "[disturbance] bound");
  if (!(control_period > 0.0)) throw std::invalid_argument("the safety filter needs control_period > 0");
  if (!(cfg.alpha > 0.0 && cfg.alpha * control_period <= 1.0))
    throw std::invalid_argument("safety.alpha must be in (0, 1/control_period]");
  if (!(cfg.buffer_rad >= 0.0)) throw std::invalid_argument("safety.buffer_deg must be >= 0");
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
    throw std::invalid_argument("the safety filter needs a symmetric positive-definite inertia");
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
  f.lambda_min_ = static_cast<T>(lambda_min);
  f.half_spread_ = static_cast<T>(0.5 * (eig.eigenvalues().maxCoeff() - lambda_min));
  f.drift_ = BrakeDriftT<T>::make(inertia_B, env);
  return f;
}

template <typename T>
T SafetyFilterT<T>::barrier(const AttitudeStateT<T>& x, int* cone) const {
  return brakingBarrier<T>(cones_N_, J_B_, env_, buffer_rad_, x, cone);
}

namespace {

// argmin |u - u_nom|^2 over the box |u_k| <= U_k and w . u <= row (S6),
// given that clamp(u_nom) violates the row and the box's smallest power
// -U . |w| meets it. The minimiser is u(mu) = clamp(u_nom - mu w) for the
// mu > 0 where w . u(mu) = row: w . u(mu) is continuous, piecewise linear
// and non-increasing in mu, with its kinks where a component reaches a bound.
// The kinks and the power at each depend on u_nom, U and w only, so the
// filter's passes with tighter rows share them: they are formed once, and
// the powers as the walks first need them.
template <typename T>
class BoxRowPath {
  using Vec = Vec3T<T>;

 public:
  BoxRowPath(const Vec& u_nom, const Vec& U, const Vec& w) : u_nom_(u_nom), U_(U), w_(w) {
    for (int a = 0; a < 3; ++a) {
      if (w[a] == T(0)) continue;
      for (const T bound : {-U[a], U[a]}) {
        const T m = (u_nom[a] - bound) / w[a];
        if (!(m > T(0))) continue;
        int j = ++n_mu_;  // insertion sort into mu_[1 .. 6]
        for (; j > 1 && mu_[static_cast<std::size_t>(j - 1)] > m; --j)
          mu_[static_cast<std::size_t>(j)] = mu_[static_cast<std::size_t>(j - 1)];
        mu_[static_cast<std::size_t>(j)] = m;
      }
    }
  }

  Vec project(T row) {
    // p is linear on each segment, so the crossing is the interpolation of
    // the segment's end values (p_lo > row >= p_hi).
    T m_lo = T(0), p_lo = power(0);
    for (int j = 1; j <= n_mu_; ++j) {
      const T m_hi = mu_[static_cast<std::size_t>(j)];
      const T p_hi = power(j);
      if (p_hi <= row) return at(m_lo + (p_lo - row) * (m_hi - m_lo) / (p_lo - p_hi));
      m_lo = m_hi;
      p_lo = p_hi;
    }
    // Past the last kink every component with w_a != 0 is at its braking
    // bound: p is the box's smallest power, which meets the row.
    return at(m_lo);
  }

 private:
  Vec at(T m) const { return Vec((u_nom_ - m * w_).cwiseMax(-U_).cwiseMin(U_)); }
  // w . u at mu_[j]: mu = 0 (j = 0) or the j-th kink, formed once.
  T power(int j) {
    while (n_p_ <= j) {
      p_[static_cast<std::size_t>(n_p_)] = w_.dot(at(mu_[static_cast<std::size_t>(n_p_)]));
      ++n_p_;
    }
    return p_[static_cast<std::size_t>(j)];
  }

  const Vec u_nom_, U_, w_;
  std::array<T, 7> mu_{};  // mu_[0] = 0, then the kinks in increasing order
  std::array<T, 7> p_{};
  int n_mu_ = 0, n_p_ = 0;
};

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

}  // namespace

// apply() declares its ConeTerms uninitialised and fills cones[0 .. size)
// before any read (the set is not empty there); GCC cannot follow that
// through the inlined powerLimit, so its maybe-uninitialized warning is off
// for these three functions only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

template <typename T>
void SafetyFilterT<T>::makeExact(ConeTerms& k, T stop) const {
  k.h = std::atan2(k.sin_phi, k.cos_phi) - k.half_angle - buffer_rad_ - stop;
  k.exact = true;
}

template <typename T>
T SafetyFilterT<T>::powerLimit(const AttitudeStateT<T>& x, ConeTerms* cones, T torque_norm, T h_w, T stop) const {
  using P = tol::Precision<T>;
  const T wn = x.omega_BN_B.norm();
  const T d_bar = env_.disturbance_bound;
  // Bounds over one hold period with |u| <= torque_norm (S5): |omega|
  // stays below w_up and |d omega/dt| below wdot_up. With wheels, |G h|
  // grows by at most T (|u| + d_bar) over the period (S8).
  const T h_up = env_.stored_momentum ? h_w + T_ * (torque_norm + d_bar) : T(0);
  const auto accel = [&](T rate) {
    return (torque_norm + d_bar + half_spread_ * rate * rate + rate * h_up) / lambda_min_;
  };
  T w_up = wn + T(2) * T_ * accel(wn);
  T wdot_up = accel(w_up);
  for (int it = 0; it < 8 && wn + T_ * wdot_up > w_up; ++it) {
    w_up = wn + T(2) * T_ * wdot_up;
    wdot_up = accel(w_up);
  }
  const T nu_energy = T(0.5) * T_ * wdot_up * (torque_norm + d_bar) / brake_;
  // phi moves by at most r = T w_up in a period; |cot| over [phi - r, phi + r]
  // is largest at an end, and unbounded if the window reaches 0 or pi,
  // where the crude bound w_up - v takes over.
  const T r = T_ * w_up;
  T sr = T(0), cr = T(1);
  if (r < T(1e-2)) {
    // The series to r^5 and r^6: the next terms are below r^7 / 5040 < 2e-18,
    // under half an ulp of 1. Cheaper than sincos on the common step.
    const T r2 = r * r;
    sr = r * (T(1) - r2 / T(6) * (T(1) - r2 / T(20)));
    cr = T(1) - r2 / T(2) * (T(1) - r2 / T(12) * (T(1) - r2 / T(30)));
  } else {
    sinCos(r, sr, cr);
  }
  T row = std::numeric_limits<T>::infinity();
  // The exact cones first, then the others: a cone whose term is bounded
  // below, brake (alpha H_lb - nu_energy - w_up) (nu <= nu_energy + w_up - v),
  // clear of the row so far cannot lower it and is skipped. The slack
  // covers the rounding of the two expressions, so the row is unchanged.
  for (int pass = 0; pass < 2; ++pass)
  for (int i = 0; i < cones_N_.size(); ++i) {
    ConeTerms& k = cones[i];
    if (k.exact != (pass == 0)) continue;
    if (!k.exact) {
      const T lb = brake_ * (alpha_ * k.h - nu_energy - w_up);
      const T slack = P::kSafetySlack * brake_ * (alpha_ * std::abs(k.h) + nu_energy + w_up) + P::kSafetyFloor;
      if (lb > row + slack) continue;
      makeExact(k, stop);
    }
    T cot_up = std::numeric_limits<T>::infinity();
    const T s_lo = k.sin_phi * cr - k.cos_phi * sr, s_hi = k.sin_phi * cr + k.cos_phi * sr;
    if (r < T(0.5 * M_PI) && s_lo > T(0) && s_hi > T(0))
      cot_up = std::max(std::abs(k.cos_phi * cr + k.sin_phi * sr) / s_lo, std::abs(k.cos_phi * cr - k.sin_phi * sr) / s_hi);
    const T vdot_up = wdot_up + w_up * w_up * (T(0.5) + cot_up);
    const T nu = nu_energy + std::min(T(0.5) * T_ * vdot_up, w_up - k.v);
    row = std::min(row, brake_ * (alpha_ * k.h - k.v - nu));
  }
  return row - wn * d_bar;
}

template <typename T>
SafetyStepT<T> SafetyFilterT<T>::applyDirectional(const AttitudeStateT<T>& x, const Vec& tau_nom_B, T h_w) const {
  SafetyStepT<T> out;
  const Vec& U = env_.max_torque_B;
  const Vec& w = x.omega_BN_B;
  const Vec u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (cones_N_.empty()) return out;
  const T d_bar = env_.disturbance_bound;
  // S5's bounds over the period with the box's largest torque N: |omega| <= Om, |d omega/dt| <= Dw.
  const T wn = w.norm();
  const T N = u_norm_, P = N + d_bar, bk = brake_;
  const T h_up = env_.stored_momentum ? h_w + T_ * (N + d_bar) : T(0);
  const auto accel = [&](T rate) { return (N + d_bar + half_spread_ * rate * rate + rate * h_up) / lambda_min_; };
  T Om = wn + T(2) * T_ * accel(wn);
  T Dw = accel(Om);
  for (int it = 0; it < 8 && wn + T_ * Dw > Om; ++it) {
    Om = wn + T(2) * T_ * Dw;
    Dw = accel(Om);
  }
  const T nu_energy = T(0.5) * T_ * Dw * P / bk;
  const T kappa_L = (lambda_min_ + T(2) * half_spread_) / (T(2) * bk);  // L / |omega|^2 <= lambda_max / (2 (U_bar - d_bar))
  const T c_g = drift_.c_g, m_B = drift_.m_B, a0 = c_g + T(0.5);
  const T L = stoppingAngle<T>(J_B_, w, env_);
  const T L_up = std::min(L + T_ * Om * P / bk, kappa_L * Om * Om);  // L over the period [rad]
  const T W_low = wn - T_ * Dw;                                      // |omega| over the period >= W_low
  constexpr int kRows = 2 * kMaxCones;
  std::array<Vec, kRows> a{};
  std::array<T, kRows> b{};
  int m = 0;
  bool binds = false;
  // A row  rate(u) - d_bar |a_d| >= -alpha value + nu  as  (-a_u) . u <= b - d_bar |a_d| + alpha value - nu.
  const auto row = [&](const BarrierRateT<T>& r, T value, T nu) {
    a[static_cast<std::size_t>(m)] = -r.a_u;
    b[static_cast<std::size_t>(m)] = r.b - d_bar * r.a_d.norm() + alpha_ * value - nu;
    binds = binds || a[static_cast<std::size_t>(m)].dot(u0) > b[static_cast<std::size_t>(m)];
    ++m;
  };
  out.h_min = std::numeric_limits<T>::infinity();
  const Vec& g = cones_N_.boresight();
  using D = DirectionalTerms<T>;
  // Cheap lower bounds of S3's H_i <= H'_i first (phi >= sin phi below pi/2,
  // >= pi/2 above, with the slack of the exact filter): a cone whose bound
  // clears both the smallest H' so far and, by one period's fall, max(H', 0)
  // is neither the minimum nor in need of a row, and is skipped. Smallest
  // bound first, so that the minimum is found early.
  const T reach = T_ * Om * (T(1) + P / bk);  // S3's H_i falls by at most this in a period [rad]
  std::array<T, kMaxCones> lb{};
  int first = 0;
  for (int i = 0; i < cones_N_.size(); ++i) {
    const Vec y_B = x.R_NB.transpose() * cones_N_[i].axis;
    const T sin_phi = g.cross(y_B).norm(), cos_phi = g.dot(y_B);
    const T phi_lb = cos_phi > T(0) ? sin_phi : T(0.5 * M_PI);
    const T off = cones_N_[i].half_angle + buffer_rad_ + L;
    T& l_i = lb[static_cast<std::size_t>(i)];
    l_i = (phi_lb - off) - tol::Precision<T>::kSafetySlack * (phi_lb + std::abs(off)) - tol::Precision<T>::kSafetyFloor;
    if (l_i < lb[static_cast<std::size_t>(first)]) first = i;
  }
  const AngleSinCos<T> sc(L);
  for (int j = 0; j < cones_N_.size(); ++j) {
    const int i = j == 0 ? first : (j <= first ? j - 1 : j);
    const T l_i = lb[static_cast<std::size_t>(i)];
    if (l_i > out.h_min && l_i - reach > std::max(out.h_min, T(0))) continue;
    const D t = directionalTerms<T>(cones_N_, i, drift_, buffer_rad_, x, L, sc);
    const T h = t.h();
    if (h < out.h_min || (h == out.h_min && i < out.cone)) {
      out.h_min = h;
      out.cone = i;
    }
    // Far: H'_i >= H_i, which stays above max(H', 0) over the period.
    const T h_s3 = t.k.delta - L;
    if (h_s3 - reach > std::max(out.h_min, T(0))) continue;
    // phi over the period: sin(phi) >= sin_lo, |cot(phi)| <= cot_up.
    const T r_ang = T_ * Om;
    const T sin_lo = t.k.sin_phi - r_ang;
    const T cot_up = sin_lo > T(0) ? (std::abs(t.k.cos_phi) + r_ang) / sin_lo : std::numeric_limits<T>::infinity();
    const T vdot_up = Dw + Om * Om * (T(0.5) + cot_up);  // |dv/dt|   (S5)
    const T nu_s3 = nu_energy + std::min(T(0.5) * T_ * vdot_up, Om - t.k.v);
    const auto rate = [&](Branch br) { return branchRate<T>(t, br, g, w, J_B_, J_inv_B_, drift_, bk); };
    // hi = phi + L over the period: sin(hi) >= sin_hi_lo, |cot hi| <= C1, csc^2 hi <= C2.
    const T r_hi = reach;
    const T sin_hi_lo = t.sin_hi - r_hi;
    if (!t.defined || t.piece == D::Piece::S3 || !(sin_lo > T(0)) || !(sin_hi_lo > T(0)) || env_.stored_momentum) {
      // H'_i >= H_S3 always, and it is H'_i on the S3 piece: S3's row and margin (S5).
      row(rate(Branch::S3), h_s3, nu_s3);
      continue;
    }
    const T isp = T(1) / sin_lo;
    const T G = std::min(isp, T(0.5) + cot_up);  // |w_g w_e - w_e^2 cot phi| <= G |omega|^2
    const T C1 = (std::abs(t.cos_hi) + r_hi) / sin_hi_lo, C2 = T(1) / (sin_hi_lo * sin_hi_lo);
    // s's change over the period: |ds/dt| <= |dc/dt| + (|dL/dt| A + L |dA/dt|) / 2.
    const T sdot_up = W_low > T(0) ? Om * isp + Dw / W_low + T(0.5) * (Om * P / bk * (a0 + C1) + L_up * C2 * Om * (T(1) + P / bk))
                                   : std::numeric_limits<T>::infinity();
    const bool delta_row = t.piece == D::Piece::Away || t.s < T_ * sdot_up;
    const bool int_rows = t.piece == D::Piece::Interior || t.s > -T_ * sdot_up;
    if (delta_row) row(rate(Branch::Delta), t.k.delta, T(0.5) * T_ * vdot_up);
    if (!int_rows) continue;
    // The hold margin of H_0: nu = T K / 2 with K >= (N + d_bar) |d a_u/dt| + |db/dt| over the period.
    const T Ldot = Om * P / bk;                                      // |dL/dt|
    const T Wldot = P / bk + T(2) * kappa_L * Dw;                    // | |omega| dl/dt |
    const T Wqdot = T(2) * Om * Om * isp + T(2) * Dw;                // |omega| |dq/dt|
    const T A1 = (Om * Om * isp + Dw + Om * Ldot * a0 + (T(1) + m_B + L_up * a0) * Dw) / bk +
                 (Wldot + kappa_L * Dw + kappa_L * Wqdot) / lambda_min_;
    const T Z_up = Om * Om * (c_g + G);
    const T geodot = Dw * Om + Om * (Dw + Om * Om * isp) * (T(1) + T(2) * cot_up) + Om * Om * Om * isp * isp;
    const T Zdot = c_g * (T(2) * Om * Om * Om * isp + T(2) * Dw * Om) + T(2) * c_g * Om * Dw + geodot;
    const T B1 = vdot_up + (Wldot + kappa_L * Dw) * Z_up + kappa_L * Om * Zdot;
    const T K0 = P * A1 + B1;
    row(rate(Branch::H0), t.h0, T(0.5) * T_ * K0);
    if (t.cos_hi - r_hi < T(0)) {
      // H_c where cot(hi) can turn negative in the period: its extra terms.
      const T hidot = Om * (T(1) + P / bk);
      const T A2 = (Om * (Ldot * C1 + L_up * C2 * hidot + L_up * Ldot * C2 + L_up * L_up * C1 * C2 * hidot) +
                    (L_up * C1 + T(0.5) * L_up * L_up * C2) * Dw) / bk;
      const T B2 = L_up * Ldot * C2 * Om + L_up * L_up * C2 * C1 * hidot * Om + T(0.5) * L_up * L_up * C2 * vdot_up;
      row(rate(Branch::Hc), t.hc(), T(0.5) * T_ * (K0 + P * A2 + B2));
    }
  }
  if (!binds) return out;
  out.active = true;
  const BoxRowsQpResult<T> q = solveBoxRowsQp<T, kRows>(tau_nom_B, U, a, b, m, T(1e-12));
  if (q.feasible) {
    out.tau_B = q.u.cwiseMax(-U).cwiseMin(U);
    return out;
  }
  out.infeasible = true;
  const Vec n = coneApproach<T>(cones_N_, out.cone, buffer_rad_, x).n_B;
  const Vec c = w / T_ + T(0.5) * brake_ * (J_inv_B_ * n);
  out.tau_B = minimiseOverBox<T>(J_inv_B_, J_B_, c, U);
  return out;
}

template <typename T>
SafetyStepT<T> SafetyFilterT<T>::apply(const AttitudeStateT<T>& x, const Vec& tau_nom_B, T h_w) const {
  if (std::getenv("KEEPOUT_S9")) return applyDirectional(x, tau_nom_B, h_w);
  using P = tol::Precision<T>;
  SafetyStepT<T> out;
  const Vec& U = env_.max_torque_B;
  const Vec& w = x.omega_BN_B;
  const Vec u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);  // the box projection (S6, mu = 0)
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (cones_N_.empty()) return out;

  ConeTerms cones[kMaxCones];  // filled for i < cones_N_.size()
  const T stop = stoppingAngle<T>(J_B_, w, env_);
  const Vec& g = cones_N_.boresight();
  int lowest = 0;  // the cone of the smallest lower bound
  for (int i = 0; i < cones_N_.size(); ++i) {
    // coneApproach's geometry without its atan2 (S1).
    const Vec y_B = x.R_NB.transpose() * cones_N_[i].axis;
    const Vec c = g.cross(y_B);
    ConeTerms& k = cones[i];
    k.sin_phi = c.norm();
    k.cos_phi = g.dot(y_B);
    k.half_angle = cones_N_[i].half_angle;
    k.exact = false;
    if (k.sin_phi > P::kSafetyAxisSin) {
      k.v = w.dot(Vec(c / k.sin_phi));
      // phi >= asin(sin phi) >= sin phi below pi/2, and >= pi/2 above; the
      // relative slack keeps the bound below the computed H_i.
      const T phi_lb = k.cos_phi > T(0) ? k.sin_phi : T(0.5 * M_PI);
      const T off = k.half_angle + buffer_rad_ + stop;
      k.h = (phi_lb - off) - P::kSafetySlack * (phi_lb + std::abs(off)) - P::kSafetyFloor;
    } else {
      k.v = coneApproach<T>(cones_N_, i, buffer_rad_, x).v;
      makeExact(k, stop);
    }
    if (k.h < cones[lowest].h) lowest = i;
  }
  // h_min and its cone, exactly: every cone whose bound reaches the
  // smallest exact H_i so far is made exact (ties go to the lower index,
  // as in brakingBarrier).
  // cppcheck-suppress uninitvar ; the set is not empty (returned above), so the loop filled cones[0 .. size)
  if (!cones[lowest].exact) makeExact(cones[lowest], stop);
  out.h_min = cones[lowest].h;
  out.cone = lowest;
  for (int i = 0; i < cones_N_.size(); ++i) {
    ConeTerms& k = cones[i];
    if (!k.exact && k.h <= out.h_min) makeExact(k, stop);
    if (k.exact && (k.h < out.h_min || (k.h == out.h_min && i < out.cone))) {
      out.h_min = k.h;
      out.cone = i;
    }
  }
  // The row's margin nu depends on how large the held torque is (S5). Try
  // the bound |clamp(tau_nom)| first, then the candidate's norm, then the
  // box's largest torque, which always holds: each answer is kept only if
  // its norm is within the bound its row was built with.
  T bound = u0.norm();
  T row = powerLimit(x, cones, bound, h_w, stop);
  if (w.dot(u0) <= row) return out;  // nothing binds: u0 (= tau_nom_B unless clipped)
  out.active = true;
  const T p_min = -U.dot(w.cwiseAbs());  // the box's smallest power omega . u
  BoxRowPath<T> path(tau_nom_B, U, w);
  for (int pass = 0; pass < 3; ++pass) {
    if (p_min > row) break;
    const Vec u = path.project(row);
    if (u.norm() <= bound || pass == 2) {
      out.tau_B = u;
      return out;
    }
    // 5 % headroom: the tighter row moves the answer a little further, so
    // the second pass usually holds and the third (the box's |U|) is rare.
    bound = pass == 0 ? std::min(u_norm_, T(1.05) * u.norm()) : u_norm_;
    row = powerLimit(x, cones, bound, h_w, stop);
  }
  // S7: no torque keeps the row. Apply the best braking torque: the one in
  // the box that maximises the critical cone's barrier at the end of the
  // period, predicted to second order in T.
  out.infeasible = true;
  const Vec n = coneApproach<T>(cones_N_, out.cone, buffer_rad_, x).n_B;
  const Vec c = w / T_ + T(0.5) * brake_ * (J_inv_B_ * n);
  out.tau_B = minimiseOverBox<T>(J_inv_B_, J_B_, c, U);
  return out;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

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
