#pragma once
// The braking-aware safety filter, `[safety] filter = "cbf"` (docs/safety.md).
// It wraps any law: every control step it returns the torque closest (in
// the Euclidean torque norm, S6) to the law's torque that lies in the
// actuator box and keeps the braking barrier of every cone,
//   H_i(x) = (phi_i - theta_i - beta) - E / (U_bar - d_bar)        (S3)
// with E = omega^T J omega / 2. H_i >= 0 means: braking with the torque the
// box guarantees in every direction, after the worst disturbance, stops
// the body before the boresight reaches cone i's edge (plus the buffer
// beta). Every cone's condition is a half-space with the same normal omega
// (S4), so the problem is a box and one row, solved exactly (S6).

#include <cassert>
#include <cmath>
#include <limits>
#include <type_traits>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/result.hpp"

namespace keepout {

struct SafetyConfig {
  bool enabled = false;     // `[safety] filter = "cbf"`
  double buffer_rad = 0.0;  // beta: extra angle kept from every cone edge [rad]
  double alpha = 1.0;       // class-K rate of dH/dt >= -alpha H (S4) [1/s]; alpha T <= 1
};

/// What the actuator and the disturbance bound guarantee (S2).
template <typename T>
struct BrakingEnvelopeT {
  Vec3T<T> max_torque_B = Vec3T<T>::Constant(std::numeric_limits<T>::infinity());  // box U_k [N*m]; inf = unbounded
  T disturbance_bound = T(0);    // d_bar [N*m]
  bool stored_momentum = false;  // reaction wheels: the hold margin bounds omega x G h too (S8)

  /// U_bar - d_bar: the braking torque left in every direction after the
  /// worst disturbance, U_bar = min_k U_k (S2) [N*m]. +inf when unbounded.
  T guaranteedBrake() const { return max_torque_B.minCoeff() - disturbance_bound; }

  template <typename U>
  BrakingEnvelopeT<U> cast() const {
    return {max_torque_B.template cast<U>(), static_cast<U>(disturbance_bound), stored_momentum};
  }
};
using BrakingEnvelope = BrakingEnvelopeT<double>;

/// The geometry of one cone at one state (S1).
template <typename T>
struct ConeApproachT {
  T phi = T(0);                          // angle from the boresight g to the axis y_i [rad]
  T cos_phi = T(1), sin_phi = T(0);      // of phi [-]
  T delta = T(0);                        // phi - theta_i - beta: the angle left to the edge [rad]
  T v = T(0);                            // closing speed -d(phi)/dt = omega . n [rad/s]
  Vec3T<T> n_B = Vec3T<T>::UnitY();      // unit normal (g x y_B) / sin(phi), body frame [-]
};
using ConeApproach = ConeApproachT<double>;

// The functions and the filter below are templated on the scalar T, float or
// double (docs/precision.md); T is double unless named.

namespace detail {
/// sin and cos of S3's braking distance, by their series to L^13 and L^14.
/// Domain: 0 <= L <= tol::kSafetySeriesAngle, where the series round like
/// sin and cos themselves; the filter takes sincos elsewhere.
template <typename T>
void brakingAngleSeries(T L, T& sin_L, T& cos_L) {
  const T z = L * L;
  sin_L = L * (T(1) + z * (T(-1.0 / 6) + z * (T(1.0 / 120) + z * (T(-1.0 / 5040) + z * (T(1.0 / 362880) +
          z * (T(-1.0 / 39916800) + z * T(1.0 / 6227020800)))))));
  cos_L = T(1) + z * (T(-0.5) + z * (T(1.0 / 24) + z * (T(-1.0 / 720) + z * (T(1.0 / 40320) +
          z * (T(-1.0 / 3628800) + z * (T(1.0 / 479001600) + z * T(-1.0 / 87178291200)))))));
}
}  // namespace detail

/// Cone i's approach at x. Where sin(phi) <= tol::Precision<T>::kSafetyAxisSin
/// (g along the axis or its antipode) n is the direction of the boresight's
/// motion and v its whole speed |omega x g|. Domain: 0 <= i < cones_N.size(),
/// x.R_NB in SO(3), finite state.
template <typename T = double>
ConeApproachT<T> coneApproach(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                              std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x);

/// The stopping angle E / (U_bar - d_bar) of S3, E = omega^T J omega / 2
/// [rad]: the furthest the boresight can travel while the envelope's
/// guaranteed braking stops the body. 0 with an unbounded box; +inf when the
/// envelope guarantees no braking (guaranteedBrake() <= 0).
template <typename T = double>
T stoppingAngle(const std::type_identity_t<Mat3T<T>>& inertia_B, const std::type_identity_t<Vec3T<T>>& omega_BN_B,
                const std::type_identity_t<BrakingEnvelopeT<T>>& env);

/// S3's braking barrier min_i H_i(x) [rad], which charges every cone with
/// the whole stopping angle; cone (if set) gets its index. It is a lower
/// bound of S9's barrier (directionalBarrier), and the filter's row on S9's
/// S3 piece. +inf without cones; -inf when the envelope
/// guarantees no braking (guaranteedBrake() <= 0) and there are cones. With
/// an unbounded box the stopping term vanishes: H_i is the angular margin
/// minus beta. Domain: x.R_NB in SO(3), finite state.
template <typename T = double>
T brakingBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                 const std::type_identity_t<BrakingEnvelopeT<T>>& env, std::type_identity_t<T> buffer_rad,
                 const std::type_identity_t<AttitudeStateT<T>>& x, int* cone = nullptr);

/// The constants of S9's direction-aware barrier for one inertia and
/// envelope (docs/safety.md, S9).
template <typename T>
struct BrakeDriftT {
  T c_g = T(0);  // (lambda_max - lambda_min) / (2 lambda_min): |J^-1 (w x J w)| <= c_g |w|^2 [-]
  T m_B = T(1);  // lambda_max (U_bar c_J + d_bar / lambda_min) / (2 (U_bar - d_bar)) [-]

  /// Domain: inertia_B symmetric positive-definite. With no guaranteed
  /// braking (guaranteedBrake() <= 0) m_B is +inf: the factor is 1.
  static BrakeDriftT make(const Mat3& inertia_B, const BrakingEnvelope& env);
};
using BrakeDrift = BrakeDriftT<double>;

/// S9's direction-aware braking barrier min_i H'_i(x) [rad], with
///   H'_i = delta_i - L clamp(c_i + m_B + A_i L / 2, 0, 1),   L = E / (U_bar - d_bar),
/// c_i = v_i / |omega|, A_i = c_g + 1/2 + max(0, -cot(phi_i + L)), and the
/// factor 1 where phi_i + L >= pi or n_i is undefined. H'_i >= H_i (S3);
/// under the brake -U_bar omega/|omega| no H'_i decreases. The one place the
/// number behind `viable_start`, `h_min` and `min_barrier` is computed.
/// cone (if set) gets the index of the smallest. +inf without cones; -inf
/// with cones and no guaranteed braking; with an unbounded box, the angular
/// margin minus beta. Domain: x.R_NB in SO(3), finite state.
template <typename T = double>
T directionalBarrier(const std::type_identity_t<ConeSetT<T>>& cones_N, const std::type_identity_t<Mat3T<T>>& inertia_B,
                     const std::type_identity_t<BrakingEnvelopeT<T>>& env, const std::type_identity_t<BrakeDriftT<T>>& drift,
                     std::type_identity_t<T> buffer_rad, const std::type_identity_t<AttitudeStateT<T>>& x,
                     int* cone = nullptr);

/// dH'_i/dt (S9) at x as an affine function of the held torque u and the
/// disturbance d: a_u . u + a_d . d + b, exact on the branch of H'_i that x
/// is on (delta where the factor is 0; H_0 or H_c inside; S3's H_i where it is 1).
template <typename T>
struct BarrierRateT {
  Vec3T<T> a_u = Vec3T<T>::Zero();  // [rad/(N*m*s)]
  Vec3T<T> a_d = Vec3T<T>::Zero();  // [rad/(N*m*s)]
  T b = T(0);                       // [rad/s]
  /// The rate under the worst disturbance of norm <= d_bar [rad/s].
  T worst(const Vec3T<T>& u, T d_bar) const { return a_u.dot(u) + b - d_bar * a_d.norm(); }
};
using BarrierRate = BarrierRateT<double>;

/// Cone i's BarrierRateT at x. Domain: as directionalBarrier, with a
/// finite box and guaranteedBrake() > 0, and x off the pieces' seams.
template <typename T = double>
BarrierRateT<T> directionalBarrierRate(const std::type_identity_t<ConeSetT<T>>& cones_N, int i,
                                       const std::type_identity_t<Mat3T<T>>& inertia_B,
                                       const std::type_identity_t<BrakingEnvelopeT<T>>& env,
                                       const std::type_identity_t<BrakeDriftT<T>>& drift, std::type_identity_t<T> buffer_rad,
                                       const std::type_identity_t<AttitudeStateT<T>>& x);

/// The filter's answer for one control step.
template <typename T>
struct SafetyStepT {
  Vec3T<T> tau_B = Vec3T<T>::Zero();  // the torque to apply, inside the box [N*m]
  T h_min = T(0);             // min_i H'_i at the step, S9's barrier [rad]
  int cone = -1;              // the cone of h_min (0-based), -1 without cones
  bool active = false;        // a barrier row changed the torque, or no torque satisfied the rows
  bool infeasible = false;    // no torque in the box satisfied the rows: the best braking torque (S7) was applied
  bool clipped = false;       // the law's torque was outside the box

  template <typename U>
  SafetyStepT<U> cast() const {
    return {tau_B.template cast<U>(), static_cast<U>(h_min), cone, active, infeasible, clipped};
  }
};
using SafetyStep = SafetyStepT<double>;

/// The work of one step of the filter (SafetyFilterT::applyCounted), each
/// count against its bound in limits.hpp: what the worst-case test
/// (tests/test_safety_worst_case.cpp) checks and the instruction-count driver
/// (bench/worst_case_driver.cpp) searches over. apply() counts nothing.
struct SafetyWork {
  int cones_formed = 0;        // cones whose S9 terms were formed (the others' cheap bounds cleared them) [-]
  int cones_kept = 0;          // cones near enough to need rows [-]
  int hold_bounds = 0;         // S5 hold bounds formed: |U|'s, then one per build of the rows [-]
  int hold_iterations = 0;     // the most w_up iterations of one, <= limits::kSafetyHoldIterations [-]
  bool hold_unproven = false;  // one was not proven within them: the filter braked (S7)
  int rows_builds = 0;         // torque bounds N the rows were built for, <= limits::kSafetyHoldPasses [-]
  int rows = 0;                // the most rows of one build, <= limits::kSafetyRowsPerCone * kMaxCones [-]
  int qp_solves = 0;           // box-and-rows solves, <= limits::kSafetyHoldPasses [-]
  int qp_iterations = 0;       // their active-set steps (added or dropped), summed [-]
  int qp_additions = 0;        // the most additions of one solve [-]
  int braking_patterns = 0;    // S7's box patterns tried, <= limits::kBoxPatterns [-]
};

namespace detail {
/// The constants of one filter, checked and formed once by
/// SafetyFilterT::make (in double, then rounded to T). The filter's stages
/// (src/control/safety_filter.cpp) read them.
template <typename T>
struct SafetyParamsT {
  T buffer_rad = T(0);                            // beta [rad]
  T alpha = T(1);                                 // class-K rate [1/s]
  ConeSetT<T> cones_N;
  Mat3T<T> J_B = Mat3T<T>::Identity();            // [kg*m^2]
  Mat3T<T> J_inv_B = Mat3T<T>::Identity();        // [1/(kg*m^2)]
  BrakingEnvelopeT<T> env;
  T period = T(0.01);                             // control period T [s]
  T brake = T(0);                                 // U_bar - d_bar [N*m]
  T u_norm = T(0);                                // |U|_2, the largest torque in the box [N*m]
  T inv_lambda_min = T(1);                        // 1 / lambda_min [1/(kg*m^2)]
  T inv_brake = T(0);                             // 1 / (U_bar - d_bar) [1/(N*m)]
  T kappa_L = T(0);                               // lambda_max / (2 (U_bar - d_bar)) >= L / |omega|^2 [s^2]
  T half_spread = T(0);                           // (lambda_max - lambda_min) / 2 [kg*m^2]: |w x Jw| <= this |w|^2
  BrakeDriftT<T> drift;                           // S9's constants
};
}  // namespace detail

template <typename T>
class SafetyFilterT {
 public:
  /// Domain: a finite box with every U_k > 0, env.guaranteedBrake() > 0,
  /// inertia_B symmetric positive-definite, control_period > 0,
  /// 0 < alpha <= 1 / control_period, buffer_rad >= 0, no turning cone axis
  /// (ConeSet::moving). Outside it, an Error whose message names what is
  /// allowed (the boundary adds its context: keepout::checked). The inputs
  /// are double for every T: they are checked, and the filter's inverse
  /// inertia and principal moments formed, in double; a float filter rounds
  /// them.
  static Result<SafetyFilterT> make(const SafetyConfig& cfg, const ConeSet& cones_N, const Mat3& inertia_B,
                                    const BrakingEnvelope& env, double control_period);

  /// The filtered torque for the law's torque tau_nom_B at state x, held
  /// over the next control period: the closest torque (Euclidean) in the box
  /// that meets every cone's rows (S9). Returns tau_nom_B bit for bit when
  /// it is inside the box and the rows hold. Never allocates. With
  /// wheels (env.stored_momentum), h_w is |G h|, the wheels' momentum at
  /// t [N*m*s], and tau is their reaction torque (S8). Domain: finite x
  /// (R_NB in SO(3)), tau_nom_B and h_w >= 0.
  SafetyStepT<T> apply(const AttitudeStateT<T>& x, const Vec3T<T>& tau_nom_B, T h_w = T(0)) const;

  /// apply(), bit for bit, and the work it did (for the worst-case test and
  /// the instruction counts; apply() itself counts nothing).
  SafetyStepT<T> applyCounted(const AttitudeStateT<T>& x, const Vec3T<T>& tau_nom_B, T h_w, SafetyWork& work) const;

  /// directionalBarrier (S9, the filter's barrier) with this filter's
  /// cones, inertia, envelope and buffer.
  T barrier(const AttitudeStateT<T>& x, int* cone = nullptr) const;

  const BrakingEnvelopeT<T>& envelope() const { return p_.env; }

  /// Replaces beta, the angle kept from every cone edge [rad]: the
  /// simulator adds the estimator's margin to the configured buffer each
  /// step (docs/sensing.md, E9). Domain: buffer_rad >= 0, finite.
  void setBuffer(T buffer_rad) {
    assert(buffer_rad >= T(0) && std::isfinite(buffer_rad));
    p_.buffer_rad = buffer_rad;
  }

 private:
  detail::SafetyParamsT<T> p_;
};
extern template class SafetyFilterT<double>;
extern template class SafetyFilterT<float>;
using SafetyFilter = SafetyFilterT<double>;

}  // namespace keepout
