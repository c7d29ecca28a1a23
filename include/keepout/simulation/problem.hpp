#pragma once
// A validated problem: everything one closed-loop run needs, in SI units and
// the library's types (plant, constraints, reference, law, settings). The io
// layer builds one from a scenario file (io/loader.hpp); code can build one
// directly. Nothing here knows where it came from.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/backup_filter.hpp"
#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/dynamics/actuator.hpp"
#include "keepout/dynamics/disturbance.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/simulation/reference.hpp"
#include "keepout/simulation/sensing.hpp"
#include "keepout/sky/sky_model.hpp"

namespace keepout {

struct SimulationSettings {
  double duration = 200.0;        // [s]
  double control_period = 0.01;   // [s], zero-order hold
  int substeps = 1;               // RK4 steps per control period
  int output_every = 1;           // write every N-th control step
  double settle_tol_deg = 0.5;    // settled when the error angle stays below [deg]
  /// Control steps of a run: duration / control_period, rounded. Domain:
  /// settings validated so that the ratio is integral (the loader checks).
  long steps() const;
  /// The rows a kept trajectory holds at most: every output_every-th control
  /// step and the last one (the trajectory's reserve, its size estimate and
  /// its limit all count these).
  long trajectoryRows() const { return steps() / output_every + 2; }
};

/// A constraint whose axis is a body of the sky (`body = "sun"` ...,
/// docs/sky.md "What the simulator does"): where the sky puts it at t.
struct BodyBinding {
  bool bound = false;              // false: the axis is the file's (fixed, or turning at axis_rate)
  sky::Body body = sky::Body::Sun;
  double half_angle_rad = 0.0;     // theta as stated; an Earth cone's is this plus the limb radius [rad]
};

struct Problem {
  std::string name;                   // a label for reports

  Mat3 inertia_B = Mat3::Identity();  // plant inertia J of (W1), body frame [kg*m^2]: with wheels, the
                                      // locked inertia minus the wheels' spin inertia about their axes
  ConeSet cones;                      // the constraints (keep-out and keep-in) on the sensors' boresights
  std::vector<std::string> cone_names;  // one per cone ([[keep_out]] / [[keep_in]] name); empty for a problem built in code
  std::vector<std::string> sensor_names;  // one per sensor ([[sensor]] name); empty for a problem built in code

  AttitudeState initial;              // R_NB(0), omega_BN_B(0)
  ReferenceTrajectory reference{Mat3::Identity()};  // R_ND(t)
  Mat3 R_ND0 = Mat3::Identity();      // desired attitude at t = 0 (= reference.at(0))
  Vec3 omega_DN_D = Vec3::Zero();     // desired rate at t = 0, desired frame [rad/s]

  Disturbance disturbance;            // tau_d(t) acting on the plant
  double disturbance_bound = 0.0;     // tau_bar_d given to the controller [N*m]

  ControllerSpec controller;          // law and gains (inertia_B, tau_bar_d, lambda resolved)
  SimulationSettings sim;
  ActuatorLimits actuator;            // [actuator] type = "ideal": the optional per-axis box
  std::optional<WheelArray> wheels;   // [actuator] type = "wheels" (docs/actuators.md); the box is then off
  SafetyConfig safety;                // [safety]: the braking-aware filter around the law (docs/safety.md)
  /// [safety] filter = "cbf" with moving cones: the backup-set filter
  /// (docs/safety.md, S10) in place of the braking one, its harbours
  /// checked over the run at load (searchHarbours); none otherwise.
  std::optional<BackupFilterConfig> backup;
  /// The harbours are [[safety.harbour]]'s, not the search's: a campaign's
  /// dispersed epoch re-checks them instead of searching again
  /// (researchHarbours).
  bool backup_harbours_given = false;
  SensingSpec sensing;                // [sensors], [estimator], [timing]: what the law reads (docs/sensing.md)

  /// [epoch] (and [orbit]): the Sun, the Moon and the Earth at t (docs/sky.md); none without [epoch].
  std::optional<sky::SkyModel> sky;
  std::array<BodyBinding, kMaxCones> cone_bodies{};  // per cone (cones.size() used): its body, if bound

  bool assumption3_holds = true;      // cones pairwise disjoint (Assumption 3)
  std::vector<std::string> warnings;  // raised while validating; copied into the run summary

  /// The reference at time t (reference.at(t)).
  AttitudeReference referenceAt(double t) const { return reference.at(t); }
};

/// Constraint i's name: its [[keep_out]] / [[keep_in]] name, else
/// "keep_out_<i+1>" or "keep_in_<i+1>". Domain: 0 <= i < cones.size().
std::string constraintName(const Problem& p, int i);
/// Constraint i's kind and name, for messages: "keep_in antenna_earth", or
/// "keep_out 2" for a default name (keep_out_2).
std::string constraintLabel(const Problem& p, int i);
/// Sensor k's name: its [[sensor]] name, else "boresight" for sensor 0 and
/// "sensor_<k+1>" otherwise. Domain: 0 <= k < cones.sensorCount().
std::string sensorName(const Problem& p, int k);

/// What the problem's actuator and disturbance bound guarantee the safety
/// filter and the viability check (docs/safety.md, S2): the box when
/// `actuator.enabled`; with wheels, the cube of reaction torques they
/// always deliver (wheelTorqueCube) with their friction added to d_bar;
/// unbounded otherwise.
BrakingEnvelope brakingEnvelope(const Problem& p);

/// Whether the start lies where the braking barrier holds (S3): H(x(0)) >= 0
/// for the problem's cones, inertia, envelope and safety buffer. A start
/// that fails it cannot be saved by any torque the envelope guarantees.
/// With Problem::backup, the backup barrier instead: h(x(0), 0) >= 0, the
/// backup reaches a harbour from the start without a violation (S10,
/// backupStart). True without cones.
bool viableStart(const Problem& p);

/// resolveAutoLambda for the problem's start: the initial state and the
/// reference at t = 0. Domain: an admissible start with Psi(R_e(0)) < psi_max.
void resolveAutoLambda(Problem& p);

}  // namespace keepout
