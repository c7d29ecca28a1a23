#pragma once
// Fixed-step classical RK4 on SO(3) x R^3 (Munthe-Kaas form).
//
// The attitude is advanced in exponential coordinates around the step's start,
// R(t + c h) = R exp(u^): stage attitudes are R exp(c_i h k_{i-1}^), the stage
// slope of u is dexp^-1(u) omega_i, and the step ends at R exp(u_4^) with
// u_4 = h/6 (k1 + 2 k2 + 2 k3 + k4). R therefore stays a rotation to rounding
// error without re-orthonormalisation. The rate uses classical RK4 directly.
//
// rk4StepAugmented integrates a controller's internal state z (R^3, e.g. an
// adaptive estimate) with the same stages: its slope m_i is evaluated at the
// stage attitude R exp(u_i^), the stage rate omega_i, the stage value
// z + c_i h m_{i-1} and the stage time t + c_i h, and z+ = z + h/6 (m1 + 2 m2 +
// 2 m3 + m4). Both steps share one stage routine (rk4StepImpl), so the plain
// step is the augmented one without the z slopes, bit for bit.
//
// Reaction wheels (W1) enter as StoredMomentum: the wheels' momentum G h,
// which over a hold period grows linearly, G h(t + c h) = G h + c h G a,
// since the net wheel torques a are held. Its stage values are therefore
// exact, and the wheels' own state advances outside the step by h a.
// An attitude-dependent disturbance (gravity gradient) is evaluated at the
// stage attitudes R exp(u_i^), and, from an orbit, at the stage times' own
// nadir and n^2 (GravityStages).

#include <type_traits>

#include "keepout/dynamics/disturbance.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/platform.hpp"

namespace keepout {

struct RigidState {
  Mat3 R_NB = Mat3::Identity();    // body -> inertial [-]
  Vec3 omega_BN_B = Vec3::Zero();  // [rad/s]
};

/// Momentum stored inside the body over one step: G h at the step's start
/// and its constant rate G a [N*m*s], [N*m], body frame. Zero without wheels.
struct StoredMomentum {
  Vec3 h_B = Vec3::Zero();
  Vec3 rate_B = Vec3::Zero();
  bool active = false;
};

namespace detail {

/// The rate functor of a step without internal state.
struct NoInternalState {};

/// domega/dt at stage time t + c h (the model's torque there is tau_c),
/// rate w and attitude exp(u^) from R; stage is 0, 1 or 2 for c = 0, 1/2, 1
/// (the index of an orbit's GravityStages, which replace the circular model). Always inlined: out of line, g++
/// passed each stage's rate and result through memory, on the chain from
/// the torque to the next state (docs/performance.md).
struct StageAcceleration {
  const RigidBody& body;
  const RigidState& x;
  const Vec3& tau_B;           // the held control torque [N*m]
  const GravityGradient* gg;   // the attitude-dependent part, or null
  const GravityStages* gs;     // gg's nadir and n^2 by stage from an orbit, or null (gg's circular model)
  const StoredMomentum& stored;
  double t, h;                 // the step's start and length [s]

  KEEPOUT_ALWAYS_INLINE Vec3 operator()(int stage, double c, const Vec3& tau_c, const Vec3& w, const Vec3& u) const {
    const Vec3 tau = gg ? Vec3(tau_B + (tau_c + gravity(stage, c, x.R_NB * so3::exp(u)))) : Vec3(tau_B + tau_c);
    if (!stored.active) return body.angularAcceleration(w, tau);
    return body.angularAcceleration(w, tau, Vec3(stored.h_B + (c * h) * stored.rate_B));
  }

  KEEPOUT_ALWAYS_INLINE Vec3 gravity(int stage, double c, const Mat3& R_NB) const {
    const auto i = static_cast<std::size_t>(stage);
    return gs ? gg->torqueB(gs->nadir_N[i], gs->n2[i], R_NB) : gg->torqueB(t + c * h, R_NB);
  }
};

/// The shared RK4 stages. With Rate = NoInternalState, z is not touched and
/// no stage attitude is formed; otherwise rate(R, omega, z, t) -> dz/dt.
template <class Rate>
RigidState rk4StepImpl(const RigidBody& body, const RigidState& x, const Vec3& tau_B, const Disturbance& dist,
                       const StageTorques& td, double t, double h, Vec3* z, const Rate& rate,
                       const StoredMomentum& stored, const GravityStages* gs) {
  constexpr bool kAugmented = !std::is_same_v<Rate, NoInternalState>;
  [[maybe_unused]] Vec3 z0, m1, m2, m3, m4;
  const GravityGradient* gg = dist.gravity_gradient ? &*dist.gravity_gradient : nullptr;
  const StageAcceleration accel{body, x, tau_B, gg, gg ? gs : nullptr, stored, t, h};
  const Vec3& w0 = x.omega_BN_B;
  // stage 1
  const Vec3 k1 = w0;
  const Vec3 l1 = accel(0, 0.0, td.start, w0, Vec3::Zero());
  if constexpr (kAugmented) {
    z0 = *z;
    m1 = rate(x.R_NB, w0, z0, t);
  }
  // stage 2 at t + h/2, u = h/2 k1
  const Vec3 u2 = 0.5 * h * k1;
  const Vec3 w2 = w0 + 0.5 * h * l1;
  const Vec3 k2 = so3::dexpInvRight(u2, w2);
  const Vec3 l2 = accel(1, 0.5, td.mid, w2, u2);
  if constexpr (kAugmented) m2 = rate(x.R_NB * so3::exp(u2), w2, Vec3(z0 + 0.5 * h * m1), t + 0.5 * h);
  // stage 3 at t + h/2, u = h/2 k2
  const Vec3 u3 = 0.5 * h * k2;
  const Vec3 w3 = w0 + 0.5 * h * l2;
  const Vec3 k3 = so3::dexpInvRight(u3, w3);
  const Vec3 l3 = accel(1, 0.5, td.mid, w3, u3);
  if constexpr (kAugmented) m3 = rate(x.R_NB * so3::exp(u3), w3, Vec3(z0 + 0.5 * h * m2), t + 0.5 * h);
  // stage 4 at t + h, u = h k3
  const Vec3 u4 = h * k3;
  const Vec3 w4 = w0 + h * l3;
  const Vec3 k4 = so3::dexpInvRight(u4, w4);
  const Vec3 l4 = accel(2, 1.0, td.end, w4, u4);
  if constexpr (kAugmented) {
    m4 = rate(x.R_NB * so3::exp(u4), w4, Vec3(z0 + h * m3), t + h);
    *z = z0 + (h / 6.0) * (m1 + 2.0 * m2 + 2.0 * m3 + m4);
  }

  RigidState out;
  out.R_NB = x.R_NB * so3::exp((h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  out.omega_BN_B = w0 + (h / 6.0) * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
  return out;
}

}  // namespace detail

/// One RK4 step of length h [s] from time t [s] with the control torque
/// tau_B [N*m] held constant (zero-order hold) and the disturbance
/// evaluated at each stage time. Domain: h > 0, finite state.
inline RigidState rk4Step(const RigidBody& body, const RigidState& x, const Vec3& tau_B,
                          const Disturbance& dist, double t, double h, const StoredMomentum& stored = {}) {
  return detail::rk4StepImpl(body, x, tau_B, dist, dist.stages(t, h), t, h, nullptr, detail::NoInternalState{},
                             stored, nullptr);
}

/// The same with the time model's stage torques given (a simulation takes
/// them from a DisturbanceSampler); dist supplies only the gravity gradient,
/// whose nadir and n^2 are gravity's by stage when it is given (an orbit's).
/// Domain: as rk4Step; td = dist's model at t, t + h/2, t + h; gravity, if
/// set, the orbit's at the same times.
inline RigidState rk4Step(const RigidBody& body, const RigidState& x, const Vec3& tau_B, const Disturbance& dist,
                          const StageTorques& td, double t, double h, const StoredMomentum& stored = {},
                          const GravityStages* gravity = nullptr) {
  return detail::rk4StepImpl(body, x, tau_B, dist, td, t, h, nullptr, detail::NoInternalState{}, stored, gravity);
}

/// rk4Step plus an internal state z integrated by the same stages:
/// rate(const Mat3& R_NB, const Vec3& omega_B, const Vec3& z, double t) -> dz/dt.
/// z is advanced in place. Domain: as rk4Step; rate finite along the step.
template <class Rate>
RigidState rk4StepAugmented(const RigidBody& body, const RigidState& x, const Vec3& tau_B, const Disturbance& dist,
                            double t, double h, Vec3& z, const Rate& rate, const StoredMomentum& stored = {}) {
  return detail::rk4StepImpl(body, x, tau_B, dist, dist.stages(t, h), t, h, &z, rate, stored, nullptr);
}

/// rk4StepAugmented with the time model's stage torques (and an orbit's
/// gravity stages) given, as rk4Step's.
template <class Rate>
RigidState rk4StepAugmented(const RigidBody& body, const RigidState& x, const Vec3& tau_B, const Disturbance& dist,
                            const StageTorques& td, double t, double h, Vec3& z, const Rate& rate,
                            const StoredMomentum& stored = {}, const GravityStages* gravity = nullptr) {
  return detail::rk4StepImpl(body, x, tau_B, dist, td, t, h, &z, rate, stored, gravity);
}

}  // namespace keepout
