#pragma once
// The analyses of `keepout check`, as values: each constraint's margins at
// the start and at the target, whether the start is viable for the braking
// barrier (docs/safety.md, S9), whether a torque box binds the law, and what
// a wheel set can do (docs/actuators.md, "Sizing check"), with the shortest
// rest-to-rest slew it allows. Nothing here prints: the CLI formats a
// CheckReport (apps/cmd_check.cpp), Python turns it into a dict
// (keepout.check). Angles are in radians, as in the rest of the library.

#include <array>
#include <optional>
#include <vector>

#include "keepout/simulation/problem.hpp"

namespace keepout {

/// One constraint at R_NB(0) and at R_ND(0).
struct ConstraintCheck {
  double half_angle_rad = 0.0;      // theta_i, the zone's half-angle (a keep_in zone's own) [rad]
  double initial_margin_rad = 0.0;  // angular margin at the start, > 0 where it holds [rad]
  double desired_margin_rad = 0.0;  // ... at the target [rad]
  double initial_m = 0.0;           // m_i = cos theta_i - y_i . R g_i at the start (keep-out form) [-]
  double desired_m = 0.0;           // ... at the target [-]
};

/// What the problem's braking envelope guarantees (brakingEnvelope, S2).
enum class BrakingBound {
  Unbounded,  // no torque bound: the barrier is the margin minus the buffer
  None,       // U_bar <= d_bar: nothing is left to brake with, the start is not viable
  Bounded,    // U_bar - d_bar > 0: the barrier charges the stopping angle
  Backup,     // moving cones: the backup-set barrier h(x(0), 0) of S10, not braking
};
/// "unbounded" | "none" | "bounded" | "backup".
const char* toString(BrakingBound b);

/// The start against the braking barrier H' of S9 (directionalBarrier), or
/// with moving cones against the backup barrier h of S10 (backupStart).
struct ViabilityCheck {
  bool viable = true;                 // H'(x(0)) >= 0 (Backup: h(x(0), 0) >= 0): equals viableStart(p)
  double barrier_rad = 0.0;           // H'(x(0)) = min_i H'_i (Backup: h) [rad]; -inf when bound is None
  int constraint = -1;                // the constraint of the minimum, 0-based (Backup: -1 the terminal term)
  BrakingBound bound = BrakingBound::Unbounded;
  double min_max_torque_Nm = 0.0;     // U_bar = min_k U_k of the envelope [N*m]; +inf when Unbounded
  double guaranteed_brake_Nm = 0.0;   // U_bar - d_bar, d_bar with the wheels' friction [N*m]; +inf when Unbounded
  // Bounded only (0 otherwise):
  double kinetic_energy_J = 0.0;      // E = omega^T J omega / 2 at the start [J]
  double stopping_angle_rad = 0.0;    // L = E / (U_bar - d_bar) [rad]
  double margin_minus_buffer_rad = 0.0;  // delta: the constraint's angular margin minus safety.buffer [rad]
  double closing_share = 0.0;         // (delta - H') / L, the share of L that can close on it [-]; 0 when L = 0
  // Backup only (-1 and 0 otherwise): the harbour of h, and h's terminal term.
  int harbour = -1;                   // 0-based, of Problem::backup's
  Vec3 harbour_N = Vec3::Zero();      // its direction, inertial [-]
  double terminal_rad = 0.0;          // h_T at the start [rad]
  int harbours = 0;                   // how many the backup has [-]
};

/// With a torque box: the law's torque against it, at the start and along
/// the nominal run with the box and the filter removed.
struct TorqueLimitCheck {
  Vec3 max_torque_B = Vec3::Zero();  // the box U [N*m]
  Vec3 initial_torque_B = Vec3::Zero();  // the law's torque at t = 0 [N*m]
  Vec3 peak_torque_B = Vec3::Zero();     // per-axis peak |tau| along the run without the limit [N*m]
  bool binds = false;                // |tau(0)| or the peak exceeds U on some axis
  double ratio = 0.0;                // max_k peak_k / U_k [-]: how far over the box the law asks
};

/// The shortest rest-to-rest slew of the start's error angle about its
/// eigenaxis that the wheels allow: bang-bang at the torque left after the
/// disturbance bound, coasting at the momentum limit if it is reached.
struct SlewCheck {
  double angle_rad = 0.0;            // theta = |log(R_ND0^T R_NB(0))| [rad]
  Vec3 axis_B = Vec3::UnitX();       // e, the eigenaxis (unit, body frame)
  double inertia_kgm2 = 0.0;         // J_e = e^T J e [kg*m^2]
  double torque_capacity_Nm = 0.0;   // the wheels' torque along e (capacityAlong) [N*m]
  double torque_Nm = 0.0;            // torque_capacity_Nm - disturbance.bound [N*m]
  double momentum_Nms = 0.0;         // the wheels' momentum along e [N*m*s]
  std::optional<double> min_time_s;  // minRestToRestSlewTime; none when torque_Nm <= 0 (no slew is guaranteed)
  bool fits = false;                 // min_time_s <= simulation.duration
};

/// A wheel set's sizing: its limits, what the law's nominal slew (with an
/// ideal unbounded actuator) asks of it, and the shortest slew.
struct WheelCheck {
  int wheels = 0, working = 0;
  double max_torque_Nm = 0.0;        // the largest wheel torque limit [N*m]
  double max_momentum_Nms = 0.0;     // the largest J_s max_speed [N*m*s]
  double max_speed_rpm = 0.0;        // the largest speed limit [rpm]
  // The largest ratio over the run of the need to the capacity along it.
  double momentum_need_Nms = 0.0;    // |G h| where the ratio is largest [N*m*s]
  double momentum_ratio = 0.0;       // > 1: the wheels saturate [-]
  double momentum_t_s = 0.0;         // [s]
  double torque_need_Nm = 0.0;       // |G a| where the ratio is largest [N*m]
  double torque_ratio = 0.0;         // > 1: the allocation scales the law down [-]
  double torque_t_s = 0.0;           // [s]
  std::optional<SlewCheck> slew;     // none when the start is the target (theta = 0)
};

/// The sky at one instant of the run, evaluated directly (SkyModel::exact,
/// no interpolation), with the constraints where it puts them (docs/sky.md).
struct SkyInstant {
  double t_s = 0.0;                                    // [s] from the epoch
  std::array<Vec3, sky::kBodyCount> body_N{};          // each body's unit direction from the spacecraft, by sky::Body (the Earth's zero without an orbit) [-]
  double limb_rad = 0.0;                               // the Earth limb's radius (0 without an orbit) [rad]
  std::vector<double> margin_rad;                      // each constraint's angular margin, > 0 where it holds [rad]
};

/// With [epoch]: the start (t = 0, the initial attitude) and the end
/// (t = duration, the reference's attitude there).
struct SkyCheck {
  SkyInstant start, end;
};

struct CheckReport {
  std::vector<ConstraintCheck> constraints;  // one per cone, in cone order
  std::optional<ViabilityCheck> viability;   // none without cones
  std::optional<TorqueLimitCheck> torque_limit;  // none without a torque box (actuator.enabled)
  std::optional<WheelCheck> wheels;          // none without wheels
  std::optional<SkyCheck> sky;               // none without [epoch]
};

/// The analyses of a validated problem. The torque-limit and wheel analyses
/// each simulate the nominal run once (with the box, the filter or the
/// wheels removed), so this takes as long as up to two runs.
CheckReport checkProblem(const Problem& p);

/// The shortest time of a rest-to-rest rotation by angle_rad about a fixed
/// axis with moment of inertia inertia_kgm2, under a torque of at most
/// torque_Nm and an angular momentum of at most momentum_Nms along it:
/// with a = torque / J and w_max = momentum / J,
///   2 sqrt(theta / a)              when the bang-bang peak sqrt(theta a) <= w_max,
///   theta / w_max + w_max / a      otherwise (accelerate, coast at w_max, brake) [s].
/// Domain: angle_rad >= 0; inertia_kgm2, torque_Nm and momentum_Nms > 0, finite.
double minRestToRestSlewTime(double angle_rad, double inertia_kgm2, double torque_Nm, double momentum_Nms);

}  // namespace keepout
