// The filter's step (docs/safety.md), in named stages:
//   1. the box projection u0 of the law's torque (S6);
//   2. screenCones: cheap lower bounds of every cone's H_i;
//   3. keepCones: S9's terms of the cones the bounds do not clear, the
//      barrier min_i H'_i and the cones that need rows;
//   4. buildRows: the rows for a torque bound N (S5, S9 "The hold margin");
//   5. solvePasses: the box-and-rows projection for up to
//      limits::kSafetyHoldPasses bounds N;
//   6. brakingTorque: S7's best braking when no torque keeps the rows.
// The terms are safety_terms.hpp's, the rows safety_hold.hpp's and the
// braking safety_braking.hpp's. Every loop has a bound of limits.hpp.
// The stages called once are always inlined, and buildRows (three callers)
// is left to the compiler: inlining it too measured more instructions
// (docs/performance.md, "The worst case in instructions").

#include "keepout/control/safety_filter.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "keepout/control/box_rows_qp.hpp"
#include "keepout/limits.hpp"
#include "keepout/platform.hpp"
#include "keepout/tolerances.hpp"
#include "safety_braking.hpp"
#include "safety_hold.hpp"
#include "safety_terms.hpp"

namespace keepout {

template <typename T>
Result<SafetyFilterT<T>> SafetyFilterT<T>::make(const SafetyConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                                const BrakingEnvelope& env, double control_period) {
  if (cones_N.moving())
    return Error{ErrorCode::Unsupported,
                 "the safety filter's braking barrier holds for fixed cone axes only: every axis_rate must be zero"};
  if (!env.max_torque_B.allFinite() || !(env.max_torque_B.minCoeff() > 0.0))
    return Error{ErrorCode::InvalidArgument,
                 "the safety filter needs a finite torque box with every component > 0: set [actuator] max_torque"};
  if (!(env.guaranteedBrake() > 0.0))
    return Error{ErrorCode::InvalidArgument,
                 "the safety filter needs min_k max_torque_k > disturbance.bound (the braking left after the worst "
                 "disturbance): raise [actuator] max_torque or lower [disturbance] bound"};
  if (!(control_period > 0.0))
    return Error{ErrorCode::InvalidArgument, "the safety filter needs control_period > 0"};
  if (!(cfg.alpha > 0.0 && cfg.alpha * control_period <= 1.0))
    return Error{ErrorCode::InvalidArgument, "safety.alpha must be in (0, 1/control_period]"};
  if (!(cfg.buffer_rad >= 0.0)) return Error{ErrorCode::InvalidArgument, "safety.buffer_deg must be >= 0"};
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia_B);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0))
    return Error{ErrorCode::InvalidArgument, "the safety filter needs a symmetric positive-definite inertia"};
  // Formed in double, then rounded to T once.
  const double lambda_min = eig.eigenvalues().minCoeff();
  SafetyFilterT f;
  detail::SafetyParamsT<T>& p = f.p_;
  p.buffer_rad = static_cast<T>(cfg.buffer_rad);
  p.alpha = static_cast<T>(cfg.alpha);
  p.cones_N = cones_N.cast<T>();
  p.J_B = inertia_B.cast<T>();
  p.J_inv_B = inertia_B.inverse().cast<T>();
  p.env = env.cast<T>();
  p.period = static_cast<T>(control_period);
  p.brake = static_cast<T>(env.guaranteedBrake());
  p.u_norm = static_cast<T>(env.max_torque_B.norm());
  p.inv_lambda_min = static_cast<T>(1.0 / lambda_min);
  p.inv_brake = static_cast<T>(1.0 / env.guaranteedBrake());
  p.kappa_L = static_cast<T>(eig.eigenvalues().maxCoeff() / (2.0 * env.guaranteedBrake()));
  p.half_spread = static_cast<T>(0.5 * (eig.eigenvalues().maxCoeff() - lambda_min));
  p.drift = BrakeDriftT<T>::make(inertia_B, env);
  return f;
}

template <typename T>
T SafetyFilterT<T>::barrier(const AttitudeStateT<T>& x, int* cone) const {
  return directionalBarrier<T>(p_.cones_N, p_.J_B, p_.env, p_.drift, p_.buffer_rad, x, cone);
}

namespace detail {
namespace {

// The counts of SafetyWork. apply()'s NoWork compiles every one away.
struct NoWork {
  template <typename H>
  void hold(const H&) {}
  void formed() {}
  void kept() {}
  void rows(int) {}
  template <typename Q>
  void qp(const Q&) {}
  void braking(int) {}
};

struct CountWork {
  SafetyWork& w;
  template <typename H>
  void hold(const H& hb) {
    ++w.hold_bounds;
    w.hold_iterations = std::max(w.hold_iterations, hb.iterations);
    w.hold_unproven = w.hold_unproven || !hb.proven;
  }
  void formed() { ++w.cones_formed; }
  void kept() { ++w.cones_kept; }
  void rows(int m) {
    ++w.rows_builds;
    w.rows = std::max(w.rows, m);
  }
  template <typename Q>
  void qp(const Q& q) {
    ++w.qp_solves;
    w.qp_iterations += q.iterations;
    w.qp_additions = std::max(w.qp_additions, q.additions);
  }
  void braking(int patterns) { w.braking_patterns = patterns; }
};

// What every stage reads of the step's state.
template <typename T>
struct StepState {
  const AttitudeStateT<T>& x;
  T wn;   // |omega| [rad/s]
  T L;    // S3's braking distance E / (U_bar - d_bar) [rad]
  T h_w;  // |G h|, the wheels' momentum [N*m*s]
};

// Stage 2's bounds: cone i's lower bound lb of S3's H_i <= H'_i, its
// geometry (kept for the cones whose terms are formed), and the cone of the
// smallest bound.
// lb is left uninitialised, as ConeGeometry is (safety_terms.hpp): stage 2
// writes cone i's bound before any read, for every cone of the set.
template <typename T>
struct ConeScreen {  // NOLINT(cppcoreguidelines-pro-type-member-init): see above
  std::array<T, kMaxCones> lb;
  std::array<ConeGeometry<T>, kMaxCones> geo;
  int first = 0;
};

// Cheap lower bounds of S3's H_i (from bounds of asin, lowered by
// kSafetySlack): stage 3 skips a cone whose bound clears its decisions, and
// never forms its angle phi.
template <typename T>
KEEPOUT_ALWAYS_INLINE void screenCones(const SafetyParamsT<T>& p, const StepState<T>& st, ConeScreen<T>& sc) {
  using P_ = tol::Precision<T>;
  sc.first = 0;
  for (int i = 0; i < p.cones_N.size(); ++i) {  // at most kMaxCones
    const std::size_t iu = static_cast<std::size_t>(i);
    ConeGeometry<T>& gi = sc.geo[iu];
    coneGeometry<T>(p.cones_N, i, st.x, gi);
    const T sin_phi = gi.sin_phi, cos_phi = gi.cos_phi;
    // asin(s) >= s + s^3 / 6 (its series has no negative term); asin(s) <= s pi / 2 (it is convex).
    const T phi_lb = cos_phi > T(0) ? sin_phi * (T(1) + sin_phi * sin_phi * T(1.0 / 6.0))
                                    : T(std::numbers::pi) - T(0.5 * std::numbers::pi) * sin_phi;
    const T off = p.cones_N[i].half_angle + p.buffer_rad + st.L;
    sc.lb[iu] = (phi_lb - off) - P_::kSafetySlack * (phi_lb + std::abs(off)) - P_::kSafetyFloor;
    if (sc.lb[iu] < sc.lb[static_cast<std::size_t>(sc.first)]) sc.first = i;
  }
}

// Stage 3's result: the cones that need rows, and n of the critical cone.
template <typename T>
struct KeptCones {
  KeptCone<T> cone[kMaxCones];  // filled for k < n
  int n = 0;
  Vec3T<T> n_min = Vec3T<T>::Zero();  // n of out.cone (S1), for S7's braking
};

// Cone i's KeptCone from its terms t, with the rates of H_0 and (where
// cot(hi) can turn negative within reach_max) H_c.
template <typename T>
KEEPOUT_ALWAYS_INLINE void keepCone(const SafetyParamsT<T>& p, const StepState<T>& st, int i,
                                    const DirectionalTerms<T>& t, T reach_max, KeptCone<T>& kc) {
  using D = DirectionalTerms<T>;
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
  if (!kc.general) return;
  const Vec3T<T>& w = st.x.omega_BN_B;
  const BarrierRateT<T> r0 = branchRate<T>(t, Branch::H0, p.cones_N[i].g, w, p.J_B, p.J_inv_B, p.drift, p.brake);
  kc.a0 = r0.a_u;
  kc.b0 = r0.b;
  if (t.cos_hi - reach_max < T(0)) {
    const BarrierRateT<T> rc = hcFromH0<T>(t, r0, w, p.brake);
    kc.ac = rc.a_u;
    kc.bc = rc.b;
    kc.hc = t.hc();
  }
}

// The barrier min_i H'_i into out (h_min, cone) and the cones that need
// rows. Smallest bound first, so that the minimum comes early: a cone whose
// bound clears both the smallest H' so far and, by one period's fall at the
// box's largest torque (reach_max), max(H', 0) is neither the minimum nor
// in need of a row.
template <typename T, typename Work>
KEEPOUT_ALWAYS_INLINE void keepCones(const SafetyParamsT<T>& p, const StepState<T>& st, const ConeScreen<T>& sc,
                                     T reach_max, SafetyStepT<T>& out, KeptCones<T>& kept, Work& work) {
  const AngleSinCos<T> sin_cos_L(st.L);
  out.h_min = std::numeric_limits<T>::infinity();
  for (int j = 0; j < p.cones_N.size(); ++j) {  // at most kMaxCones
    const int i = j == 0 ? sc.first : (j <= sc.first ? j - 1 : j);
    const T l_i = sc.lb[static_cast<std::size_t>(i)];
    if (l_i > out.h_min && l_i - reach_max > std::max(out.h_min, T(0))) continue;
    work.formed();
    const DirectionalTerms<T> t = directionalTerms<T>(
        approachFrom<T>(p.cones_N, i, p.buffer_rad, st.x, sc.geo[static_cast<std::size_t>(i)]), st.wn, p.drift, st.L,
        sin_cos_L);
    const T h = t.h();
    if (h < out.h_min || (h == out.h_min && i < out.cone)) {
      out.h_min = h;
      out.cone = i;
      kept.n_min = t.k.n_B;
    }
    if (t.k.delta - st.L - reach_max > std::max(out.h_min, T(0))) continue;  // no row at any N
    work.kept();
    keepCone(p, st, i, t, reach_max, kept.cone[kept.n++]);
  }
}

// Stage 4: the rows for held torques of norm <= N. Not held (no row valid)
// where S5's hold bound is not proven.
template <typename T, typename Work>
void buildRows(const SafetyParamsT<T>& p, const StepState<T>& st, const KeptCones<T>& kept, T h_min, T N,
               FilterRows<T>& rows, Work& work) {
  const HoldBound<T> hb = holdBound(p, st.wn, st.h_w, N);
  work.hold(hb);
  rows.m = 0;
  rows.held = hb.proven;
  if (!hb.proven) return;
  const PeriodBounds<T> pb = periodBounds(p, hb, st.L, st.wn);
  const T h_floor = std::max(h_min, T(0));
  for (int k = 0; k < kept.n; ++k) coneRows(p, pb, kept.cone[k], h_floor, st.L, st.x.omega_BN_B, rows);
  work.rows(rows.m);
}

// One row and tau_nom in the box: where u0 moved onto the row's plane is in
// the box too, it is the first pass's answer (solveBoxRowsQp's closed form).
// When its norm exceeds the bound, the first pass would fail and set the
// second's bound from it: true, with that bound, to start there and solve
// once, not twice.
template <typename T>
KEEPOUT_ALWAYS_INLINE bool oneRowSecondBound(const SafetyParamsT<T>& p, const Vec3T<T>& u0, const FilterRows<T>& rows,
                                             T& bound) {
  const Vec3T<T>& a1 = rows.a[0];
  const T a2 = a1.squaredNorm(), viol = a1.dot(u0) - rows.b[0], tol = tol::Precision<T>::kSafetyProjection;
  if (!(a2 > T(0) && viol * viol > tol * tol * a2)) return false;  // the first pass keeps u0
  const Vec3T<T> u_row = u0 - (viol / a2) * a1;
  if (!((u_row.cwiseAbs().array() <= p.env.max_torque_B.array()).all() && u_row.squaredNorm() > bound * bound))
    return false;
  bound = std::min(p.u_norm, T(tol::kSafetyBoundHeadroom) * u_row.norm());
  return true;
}

// Stage 5 (S5's passes): the bound |clamp(tau_nom)| first, then the answer's
// norm with headroom, then the box's largest torque |U|, which always holds:
// each answer is kept only if its norm is within the bound its rows were
// built with. A larger bound only tightens every row, so an empty
// polyhedron stays empty. True with out.tau_B set when a pass's answer holds.
template <typename T, typename Work>
KEEPOUT_ALWAYS_INLINE bool solvePasses(const SafetyParamsT<T>& p, const StepState<T>& st, const KeptCones<T>& kept,
                                       const Vec3T<T>& tau_nom_B, const Vec3T<T>& u0, T bound, SafetyStepT<T>& out,
                                       FilterRows<T>& rows, Work& work) {
  const Vec3T<T>& U = p.env.max_torque_B;
  int pass = 0;
  if (rows.m == 1 && !out.clipped && oneRowSecondBound(p, u0, rows, bound)) {
    buildRows(p, st, kept, out.h_min, bound, rows, work);
    pass = 1;
  }
  for (; pass < limits::kSafetyHoldPasses; ++pass) {
    if (!rows.held) return false;
    const BoxRowsQpResult<T> q = solveBoxRowsQp<T, FilterRows<T>::kMax>(tau_nom_B, U, rows.a, rows.b, rows.m,
                                                                       tol::Precision<T>::kSafetyProjection);
    work.qp(q);
    if (!q.feasible) return false;
    const Vec3T<T> u = q.u.cwiseMax(-U).cwiseMin(U);
    if (u.squaredNorm() <= bound * bound || pass == limits::kSafetyHoldPasses - 1) {
      out.tau_B = u;
      return true;
    }
    bound = pass == 0 ? std::min(p.u_norm, T(tol::kSafetyBoundHeadroom) * u.norm()) : p.u_norm;
    buildRows(p, st, kept, out.h_min, bound, rows, work);
  }
  return false;  // not reached: the last pass keeps its answer
}

// Stage 6 (S7): no torque keeps the rows. The best braking torque: the one
// in the box that maximises the critical cone's barrier at the end of the
// period, predicted to second order in T.
template <typename T, typename Work>
KEEPOUT_ALWAYS_INLINE Vec3T<T> brakingTorque(const SafetyParamsT<T>& p, const StepState<T>& st, const Vec3T<T>& n_min,
                                             Work& work) {
  const Vec3T<T> c = st.x.omega_BN_B / p.period + T(0.5) * p.brake * (p.J_inv_B * n_min);
  int patterns = 0;
  Vec3T<T> u = minimiseOverBox<T>(p.J_inv_B, p.J_B, c, p.env.max_torque_B, patterns);
  work.braking(patterns);
  return u;
}

template <typename T, typename Work>
SafetyStepT<T> filterStep(const SafetyParamsT<T>& p, const AttitudeStateT<T>& x, const Vec3T<T>& tau_nom_B, T h_w,
                          Work& work) {
  SafetyStepT<T> out;
  const Vec3T<T>& U = p.env.max_torque_B;
  const Vec3T<T> u0 = tau_nom_B.cwiseMax(-U).cwiseMin(U);  // the box projection (S6)
  out.clipped = (u0.array() != tau_nom_B.array()).any();
  out.tau_B = u0;
  if (p.cones_N.empty()) return out;
  const StepState<T> st{x, x.omega_BN_B.norm(), stoppingAngle<T>(p.J_B, x.omega_BN_B, p.env), h_w};
  const HoldBound<T> hb_max = holdBound(p, st.wn, h_w, p.u_norm);
  work.hold(hb_max);
  // Without a proven bound at |U|, any cone may fall any distance in a period.
  const T reach_max = hb_max.proven ? hb_max.reach : std::numeric_limits<T>::infinity();
  ConeScreen<T> sc;
  screenCones(p, st, sc);
  KeptCones<T> kept;
  keepCones(p, st, sc, reach_max, out, kept, work);
  FilterRows<T> rows;
  const T bound = u0.norm();
  buildRows(p, st, kept, out.h_min, bound, rows, work);
  if (rows.held && rows.meets(u0)) return out;  // nothing binds: u0 (= tau_nom_B unless clipped)
  out.active = true;
  if (rows.held && solvePasses(p, st, kept, tau_nom_B, u0, bound, out, rows, work)) return out;
  out.infeasible = true;
  out.tau_B = brakingTorque(p, st, kept.n_min, work);
  return out;
}

}  // namespace
}  // namespace detail

template <typename T>
SafetyStepT<T> SafetyFilterT<T>::apply(const AttitudeStateT<T>& x, const Vec3T<T>& tau_nom_B, T h_w) const {
  detail::NoWork none;
  return detail::filterStep(p_, x, tau_nom_B, h_w, none);
}

template <typename T>
SafetyStepT<T> SafetyFilterT<T>::applyCounted(const AttitudeStateT<T>& x, const Vec3T<T>& tau_nom_B, T h_w,
                                              SafetyWork& work) const {
  work = SafetyWork{};
  detail::CountWork count{work};
  return detail::filterStep(p_, x, tau_nom_B, h_w, count);
}

// The two scalars of the control path (docs/precision.md).
template class SafetyFilterT<double>;
template class SafetyFilterT<float>;

}  // namespace keepout
