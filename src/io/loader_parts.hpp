#pragma once
// Private to src/io: the parts of the scenario loader (scenario_loader.cpp
// runs them in order). Each reader takes its section of the file through
// the schema (toml_section.hpp) and fills its part of the Scenario.

#include <string>
#include <string_view>
#include <vector>

#include "toml_section.hpp"

namespace keepout::detail {

// ---- key_check.cpp: unknown keys, against the schema's leaves ----------------
bool isLeaf(std::string_view pattern);
/// A leaf, or a table that has leaves below it.
bool isKnown(std::string_view pattern);
/// "unknown key 'a.b'; did you mean 'a.c'?": a key that exists in another
/// section is pointed there, otherwise the nearest sibling is suggested.
std::string unknownKeyText(std::string_view pattern_prefix, std::string_view display_prefix, std::string_view key);
/// Rejects every key of table t (at schema pattern / file path display) not in the schema.
void checkKeys(const Source& src, const toml::table& t, const std::string& pattern, const std::string& display);
/// node sits at the (known, non-leaf) pattern: a table, or an array of tables.
void checkChildren(const Source& src, const toml::node& node, const std::string& pattern, const std::string& display);

// ---- overrides.cpp -------------------------------------------------------------
/// Applies one `--set` to the parsed file; errors in the override itself name it.
void applyOverride(toml::table& root, const Override& o);

// ---- read_geometry.cpp: spacecraft, cones, attitudes ----------------------------
Mat3 readInertia(const Section& spacecraft);
/// A required direction: finite, non-zero; normalised, with a warning when it was not unit.
Vec3 readDirection(const Section& s, std::string_view k, std::vector<std::string>& warnings);
/// The index of the sensor named by c.sensor (the first sensor when
/// absent); fails naming the sensors there are.
int readSensorRef(const Section& c, const std::vector<std::string>& sensors);
/// The sensors ([[sensor]], or spacecraft.boresight alone) and the
/// constraints on them ([[keep_out]], then [[keep_in]]), with their names,
/// into s.cones, s.sensor_names and s.cone_names (docs/constraints.md).
void readConstraints(const Section& top, Scenario& s);
/// Overlapping cones break Assumption 3 (ERRATA E9): a warning, or an error in strict mode.
void checkOverlaps(const Section& constraints, Scenario& s);
/// parent.<key>: a table with exactly one of rotvec, quaternion, matrix;
/// the identity when absent and the key has a default.
Mat3 readAttitude(const Section& parent, std::vector<std::string>& warnings, std::string_view key = "attitude");

// ---- read_sky.cpp: [epoch], [orbit], body constraints (docs/sky.md) ------------
/// [epoch] and [orbit] into s.sky; before the constraints.
void readSky(const Section& top, Scenario& s);
/// Constraint `index`'s `body` (table c, stated half-angle half_rad [rad])
/// into s.cone_bodies: refused with axis or axis_rate, without [epoch], and
/// for the Earth without [orbit] or with theta + the perigee's limb radius >= pi.
void readBody(const Section& c, Scenario& s, int index, double half_rad);
/// Every body cone where the sky is at t = 0 (after the constraints).
void placeBodies(Scenario& s);
/// The run's end inside the sky's range (after [simulation]).
void checkSkyDuration(const Section& simulation, const Scenario& s);
/// montecarlo.epoch_spread_s needs [epoch], and the latest dispersed run
/// (the epoch plus the spread plus the duration) must end within the sky's range.
void checkEpochSpread(const Section& montecarlo, const Scenario& s);

// ---- read_reference.cpp: [initial], [desired] -----------------------------------
void readStates(const Section& top, Scenario& s);

// ---- read_controller.cpp: [controller] and the baselines' tables ----------------
void readController(const Section& controller, Scenario& s);

// ---- read_actuator.cpp: [actuator], right after the inertia ---------------------
/// The box or the wheels; with wheels, s.inertia_B becomes J of (W1).
void readActuator(const Section& a, Scenario& s);

// ---- read_settings.cpp: [disturbance], [simulation], [safety], [montecarlo] ------
/// After the actuator: the gravity gradient's inertia is the locked one.
void readDisturbance(const Section& d, Scenario& s);
SimulationSettings readSimulation(const Section& m);
/// [safety]; after the actuator, the disturbance bound and the settings.
SafetyConfig readSafety(const Section& f, const Scenario& s);
DispersionSpec readMonteCarlo(const Section& m);

// ---- read_backup.cpp: the backup filter of [safety] on moving cones (S10) ------
/// With filter = "cbf" and some cone moving: the backup's keys, its
/// harbours (searched over the run, or the [[safety.harbour]] tables) into
/// s.backup, refused with a one-line reason when none clears. Without it,
/// its keys are refused. After [safety] and the sensing.
void readBackup(const Section& safety, Scenario& s);

// ---- read_sensing.cpp: [sensors], [estimator], [timing] ---------------------------
/// After the constraints and [simulation] (docs/sensing.md).
SensingSpec readSensing(const Section& top, Scenario& s);

}  // namespace keepout::detail
