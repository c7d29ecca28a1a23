#include "keepout/campaign/check.hpp"

#include "keepout/simulation/environment.hpp"
#include "keepout/simulation/backup.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout {

namespace {

std::vector<ConstraintCheck> constraintChecks(const Problem& p) {
  std::vector<ConstraintCheck> out;
  out.reserve(static_cast<std::size_t>(p.cones.size()));
  for (int i = 0; i < p.cones.size(); ++i)
    out.push_back({p.cones[i].zoneHalfAngle(), p.cones.angularMargin(i, p.initial.R_NB),
                   p.cones.angularMargin(i, p.R_ND0), p.cones.margin(i, p.initial.R_NB), p.cones.margin(i, p.R_ND0)});
  return out;
}

// The backup barrier at the start (S10): h, its cone and harbour.
ViabilityCheck backupViability(const Problem& p) {
  const BrakingEnvelope env = brakingEnvelope(p);
  const BackupStart b = backupStart(p);
  ViabilityCheck v;
  v.bound = BrakingBound::Backup;
  v.viable = b.viable;
  v.barrier_rad = b.h_rad;
  v.constraint = b.cone;
  v.min_max_torque_Nm = env.max_torque_B.minCoeff();
  v.guaranteed_brake_Nm = env.guaranteedBrake();
  v.harbour = b.harbour;
  v.harbours = p.backup->n_harbours;
  if (b.harbour >= 0) v.harbour_N = p.backup->harbours_N[static_cast<std::size_t>(b.harbour)];
  v.terminal_rad = b.h_terminal_rad;
  return v;
}

ViabilityCheck viability(const Problem& p) {
  if (p.backup) return backupViability(p);
  const BrakingEnvelope env = brakingEnvelope(p);
  ViabilityCheck v;
  v.barrier_rad = directionalBarrier(p.cones, p.inertia_B, env, BrakeDrift::make(p.inertia_B, env),
                                     p.safety.buffer_rad, p.initial, &v.constraint);
  v.viable = v.barrier_rad >= 0.0;
  v.min_max_torque_Nm = env.max_torque_B.minCoeff();
  v.guaranteed_brake_Nm = env.guaranteedBrake();
  if (!std::isfinite(v.guaranteed_brake_Nm)) {
    v.bound = BrakingBound::Unbounded;
  } else if (!(v.guaranteed_brake_Nm > 0.0)) {
    v.bound = BrakingBound::None;
  } else {
    v.bound = BrakingBound::Bounded;
    v.kinetic_energy_J = RigidBody::fromInertia(p.inertia_B).energy(p.initial.omega_BN_B);
    v.stopping_angle_rad = stoppingAngle(p.inertia_B, p.initial.omega_BN_B, env);
    v.margin_minus_buffer_rad = p.cones.angularMargin(v.constraint, p.initial.R_NB) - p.safety.buffer_rad;
    const double L = v.stopping_angle_rad;
    v.closing_share = L > 0.0 ? (v.margin_minus_buffer_rad - v.barrier_rad) / L : 0.0;
  }
  return v;
}

// A clipped law loses the paper's guarantee: the law's torque at the start
// and along the nominal run with the box removed, against the box.
TorqueLimitCheck torqueLimit(const Problem& p) {
  TorqueLimitCheck c;
  c.max_torque_B = p.actuator.max_torque;
  c.initial_torque_B = checked(makeController(p.controller, p.cones))->update(p.initial, p.referenceAt(0.0), 0.0).tau_B;
  Problem free = p;
  free.actuator.enabled = false;
  free.safety.enabled = false;
  for (const TrajectorySample& x : simulate(free).samples) c.peak_torque_B = c.peak_torque_B.cwiseMax(x.tau.cwiseAbs());
  const Vec3& U = c.max_torque_B;
  c.binds = (c.peak_torque_B.array() > U.array()).any() || (c.initial_torque_B.cwiseAbs().array() > U.array()).any();
  c.ratio = (c.peak_torque_B.array() / U.array()).maxCoeff();
  return c;
}

// The wheel momentum and torque the law's nominal slew needs, from the run
// with an ideal unbounded actuator, against the wheels' capacity along the
// same body direction, at the instant where the ratio is largest.
void wheelNeeds(const Problem& p, const WheelVec& H_max, const WheelVec& U_max, WheelCheck& c) {
  const WheelArray& w = *p.wheels;
  Problem ideal = p;
  ideal.wheels.reset();
  ideal.safety.enabled = false;
  const WheelVec h0 = w.momentum(w.initialSpeed(), p.initial.omega_BN_B);
  const Vec3 H_N0 = p.initial.R_NB * (p.inertia_B * p.initial.omega_BN_B + w.storedMomentumB(h0));  // [N*m*s]
  for (const TrajectorySample& x : simulate(ideal).samples) {
    // The wheels hold what the body does not: G h = R^T H_N - J omega; they
    // give the body tau = -G a - omega x G h, so G a = -(tau + omega x G h).
    const Mat3 R = x.q_NB.toRotationMatrix();
    const Vec3 Gh = R.transpose() * H_N0 - p.inertia_B * x.omega_B;
    const Vec3 Ga = x.tau + x.omega_B.cross(Gh);
    if (Gh.norm() > 0.0) {
      const double r = Gh.norm() / capacityAlong(w, H_max, Gh);
      if (r > c.momentum_ratio) c.momentum_ratio = r, c.momentum_need_Nms = Gh.norm(), c.momentum_t_s = x.t;
    }
    if (Ga.norm() > 0.0) {
      const double r = Ga.norm() / capacityAlong(w, U_max, Ga);
      if (r > c.torque_ratio) c.torque_ratio = r, c.torque_need_Nm = Ga.norm(), c.torque_t_s = x.t;
    }
  }
}

std::optional<SlewCheck> slew(const Problem& p, const WheelVec& H_max, const WheelVec& U_max) {
  const Vec3 u = so3::log(p.R_ND0.transpose() * p.initial.R_NB);  // body frame [rad]
  SlewCheck s;
  s.angle_rad = u.norm();
  if (s.angle_rad == 0.0) return std::nullopt;
  s.axis_B = u / s.angle_rad;
  s.inertia_kgm2 = s.axis_B.dot(p.inertia_B * s.axis_B);
  s.torque_capacity_Nm = capacityAlong(*p.wheels, U_max, s.axis_B);
  s.torque_Nm = s.torque_capacity_Nm - p.disturbance_bound;
  s.momentum_Nms = capacityAlong(*p.wheels, H_max, s.axis_B);
  if (s.torque_Nm > 0.0) {
    s.min_time_s = minRestToRestSlewTime(s.angle_rad, s.inertia_kgm2, s.torque_Nm, s.momentum_Nms);
    s.fits = *s.min_time_s <= p.sim.duration;
  }
  return s;
}

WheelCheck wheelCheck(const Problem& p) {
  const WheelArray& w = *p.wheels;
  const int n = w.size();
  WheelCheck c;
  c.wheels = n;
  c.working = w.workingCount();
  WheelVec H_max(n), U_max(n);
  for (int i = 0; i < n; ++i) {
    H_max[i] = w.wheel(i).spin_inertia * w.wheel(i).max_speed;
    U_max[i] = w.wheel(i).max_torque;
    c.max_speed_rpm = std::max(c.max_speed_rpm, w.wheel(i).max_speed * 30.0 / std::numbers::pi);
  }
  c.max_torque_Nm = U_max.maxCoeff();
  c.max_momentum_Nms = H_max.maxCoeff();
  wheelNeeds(p, H_max, U_max, c);
  c.slew = slew(p, H_max, U_max);
  return c;
}

}  // namespace

const char* toString(BrakingBound b) {
  switch (b) {
    case BrakingBound::Unbounded: return "unbounded";
    case BrakingBound::None: return "none";
    case BrakingBound::Bounded: return "bounded";
    case BrakingBound::Backup: return "backup";
  }
  return "unbounded";
}

namespace {

/// The sky at t, the constraints where it puts them, and each margin at R_NB.
SkyInstant skyAt(const Problem& p, double t, const Mat3& R_NB) {
  const sky::SkyState s = checked(p.sky->exact(t), "the sky");
  SkyInstant out;
  out.t_s = t;
  for (int b = 0; b < sky::kBodyCount; ++b) out.body_N[static_cast<std::size_t>(b)] = s.body(static_cast<sky::Body>(b)).u_N;
  out.limb_rad = s.earthLimb().rho_rad;
  ConeSet cones = p.cones.atTime(t);  // a turning axis at t; a body cone is then set where the sky puts it
  checked(placeBodyCones(p, s, cones), "the sky's cones");
  for (int i = 0; i < cones.size(); ++i) out.margin_rad.push_back(cones.angularMargin(i, R_NB));
  return out;
}

}  // namespace

CheckReport checkProblem(const Problem& p) {
  CheckReport r;
  r.constraints = constraintChecks(p);
  if (!p.cones.empty()) r.viability = viability(p);
  if (p.actuator.enabled) r.torque_limit = torqueLimit(p);
  if (p.wheels) r.wheels = wheelCheck(p);
  if (p.sky)
    r.sky = SkyCheck{skyAt(p, 0.0, p.initial.R_NB), skyAt(p, p.sim.duration, p.referenceAt(p.sim.duration).R_ND)};
  return r;
}

double minRestToRestSlewTime(double angle_rad, double inertia_kgm2, double torque_Nm, double momentum_Nms) {
  const double a = torque_Nm / inertia_kgm2, w_max = momentum_Nms / inertia_kgm2;  // [rad/s^2], [rad/s]
  return std::sqrt(angle_rad * a) <= w_max ? 2.0 * std::sqrt(angle_rad / a) : angle_rad / w_max + w_max / a;
}

}  // namespace keepout
