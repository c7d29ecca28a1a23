#pragma once
// A validated scenario: everything a run needs, in SI units and the library's
// types. Built by loadScenario() (scenario/loader.hpp) from a TOML file; the
// schema and every default are documented in docs/scenario.md.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/controller.hpp"
#include "keepout/control/ftsmc.hpp"
#include "keepout/control/geometric_pd.hpp"
#include "keepout/control/kulumani_lee.hpp"
#include "keepout/dynamics/disturbance.hpp"
#include "keepout/scenario/reference.hpp"
#include "keepout/simulation/dispersion.hpp"

namespace keepout {

/// Laws selectable by `controller.law`.
enum class LawKind { Ftsmc, FtsmcUnconstrained, FtsmcTracking, KulumaniLee, GeometricPd };
const char* toString(LawKind k);
/// The law named s (as toString spells it); false if there is none.
bool lawFromString(std::string_view s, LawKind& out);

struct SimulationSettings {
  double duration = 200.0;        // [s]
  double control_period = 0.01;   // [s], zero-order hold
  int substeps = 1;               // RK4 steps per control period
  int output_every = 1;           // write every N-th control step
  double settle_tol_deg = 0.5;    // settled when the error angle stays below [deg]
  long steps() const;             // duration / control_period (validated integral)
};

struct ActuatorLimits {
  bool enabled = false;
  Vec3 max_torque = Vec3::Zero();  // per-axis saturation [N*m]
};

struct Scenario {
  std::string name;                 // `name`, or the file stem
  std::string source;               // file path it was loaded from ("" if built in code)

  Mat3 inertia_B = Mat3::Identity();  // [kg*m^2]
  ConeSet cones;                      // inertial axes + body boresight (unit)

  AttitudeState initial;              // R_BN(0), omega_BN_B(0)
  ReferenceTrajectory reference{Mat3::Identity()};  // R_d(t) ([desired])
  Mat3 R_DN0 = Mat3::Identity();      // desired attitude at t = 0 (= reference.at(0))
  Vec3 omega_DN_D = Vec3::Zero();     // desired rate at t = 0, desired frame [rad/s]

  Disturbance disturbance;            // tau_d(t)
  double disturbance_bound = 0.0;     // tau_bar_d given to the controller [N*m]

  LawKind law = LawKind::Ftsmc;
  FtsmcConfig ftsmc;                  // gains; inertia_B, tau_bar_d, lambda resolved
  bool lambda_auto = true;            // lambda = "auto" in the file
  double lambda_smallest = 0.0;       // smallest lambda with |S(0)| <= rho(0) [1/s]
  KulumaniLeeConfig kulumani_lee;     // [controller.kulumani-lee]; inertia_B resolved
  GeometricPdConfig geometric_pd;     // [controller.geometric-pd]; inertia_B resolved

  SimulationSettings sim;
  ActuatorLimits actuator;
  DispersionSpec montecarlo;          // [montecarlo]: used by `keepout montecarlo` only

  bool strict_assumption3 = false;    // `constraints.strict_assumption3`: overlap is an error
  bool assumption3_holds = true;      // cones pairwise disjoint (Assumption 3)
  std::vector<std::string> warnings;  // every warning raised while loading

  /// The reference at time t (reference.at(t)).
  AttitudeReference referenceAt(double t) const { return reference.at(t); }
};

/// Sets lambda_smallest for the scenario's initial state and, when
/// lambda_auto, lambda = autoLambda(lambda_smallest). Domain: a validated
/// scenario (admissible start, Psi(R_e(0)) < psi_max); throws
/// std::invalid_argument otherwise.
void resolveAutoLambda(Scenario& s);

}  // namespace keepout
