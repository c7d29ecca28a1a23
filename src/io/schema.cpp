// The scenario schema (io/schema.hpp): the one table of every key, and the
// texts derived from an entry. The loader, the settings echo and the docs
// all read this table; nothing else lists keys, defaults or ranges.

#include "keepout/io/schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <climits>
#include <nlohmann/json.hpp>

#include "keepout/constraints/cone.hpp"
#include "keepout/control/gain_table.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/limits.hpp"
#include "schema_words.hpp"

namespace keepout {

namespace {

using T = ValueType;
using schema_detail::kInf;

constexpr Range gt(double lo) { return {lo, kInf, false, false}; }
constexpr Range ge(double lo) { return {lo, kInf, true, false}; }
constexpr Range open(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range closedOpen(double lo, double hi) { return {lo, hi, true, false}; }
constexpr Range closed(double lo, double hi) { return {lo, hi, true, true}; }

constexpr Default required(std::string_view doc = {}) { return {DefaultKind::Required, 0.0, {}, doc}; }
constexpr Default value(double x, std::string_view doc = {}) { return {DefaultKind::Value, x, {}, doc}; }
constexpr Default text(std::string_view t) { return {DefaultKind::Value, 0.0, t, {}}; }
constexpr Default computed(std::string_view doc) { return {DefaultKind::Computed, 0.0, {}, doc}; }

// The order is the docs' and the did-you-mean's (ties go to the first).
constexpr auto kSchema = std::to_array<SchemaKey>({
    {.path = "name", .type = T::String,
     .def = computed("the file name without its directory and extension (`examples/ex1.toml` → `ex1`)"),
     .description = "a label for reports"},
    {.path = "spacecraft.inertia", .type = T::Matrix3, .def = required(), .unit = "kg m^2",
     .also = "must meet all four conditions below",
     .description = "the inertia matrix, body frame, by rows; the loader uses its symmetric part"},
    {.path = "spacecraft.boresight", .type = T::Vector3, .def = computed("**required** without `[[sensor]]` tables; "
                                                                      "not allowed with them"),
     .also = "non-zero",
     .description = "the sensor axis g, body frame, when the spacecraft has one sensor; normalised, with a warning "
                    "when its norm is not 1 to within `tol::kUnitNorm` (1e-9)"},
    {.path = "sensor", .type = T::TableArray, .range = closed(0, kMaxSensors),
     .description = "the sensors whose boresights the constraints name, one `[[sensor]]` table each "
                    "(`kMaxSensors` = 8 at most; see [constraints.md](constraints.md))"},
    {.path = "sensor.#.name", .type = T::String, .def = computed("`sensor_<i>`, i from 1"),
     .also = "letters, digits, `_` and `-`, at most 32, unique among the sensors",
     .description = "the sensor's name, in messages, outputs and the constraints' `sensor` keys"},
    {.path = "sensor.#.boresight", .type = T::Vector3, .def = required(), .also = "non-zero",
     .description = "the sensor's boresight g_k, body frame; normalised, with a warning when its norm is not 1 to "
                    "within 1e-9"},
    {.path = "keep_out", .type = T::TableArray, .range = closed(0, kMaxCones),
     .description = "the keep-out cones, one `[[keep_out]]` table each (`kMaxCones` = 16 constraints at most, "
                    "keep-out and keep-in together)"},
    {.path = "keep_out.#.name", .type = T::String, .def = computed("`keep_out_<i>`, i from 1"),
     .also = "letters, digits, `_` and `-`, at most 32, unique among the constraints",
     .description = "the cone's name, in messages and outputs (it becomes part of column names, hence the "
                    "characters)"},
    {.path = "keep_out.#.sensor", .type = T::String, .def = computed("the first sensor"),
     .also = "a `[[sensor]]` name (`boresight` without `[[sensor]]` tables)",
     .description = "the sensor whose boresight must stay outside the cone"},
    {.path = "keep_out.#.body", .type = T::Enum, .choices = "sun moon earth",
     .also = "not with `axis` or `axis_rate`; needs `[epoch]`, and `earth` needs `[orbit]`",
     .description = "the axis is this body's direction from the spacecraft at t, as the sky gives it "
                    "([sky.md](sky.md)): the Sun and the Moon at their stated half-angle, the Earth's half-angle "
                    "`half_angle_deg` plus the limb's apparent radius `asin(R_E / |r|)`"},
    {.path = "keep_out.#.axis", .type = T::Vector3,
     .def = computed("**required** without `body`; not allowed with it"), .also = "non-zero",
     .description = "the cone axis y', inertial frame; normalised, with a warning when its norm is not 1 to within "
                    "1e-9"},
    {.path = "keep_out.#.axis_rate", .type = T::Vector3, .def = value(0), .unit = "rad/s",
     .description = "the axis turns at this constant angular velocity, inertial frame (the Earth's direction in a "
                    "circular orbit: the orbit rate about the orbit normal); see [constraints.md](constraints.md), C7"},
    {.path = "keep_out.#.half_angle_deg", .type = T::Number, .def = required(),
     .range = closedOpen(limits::kMinHalfAngleDeg, 180), .unit = "deg",
     .also = "the lower end is `limits::kMinHalfAngleDeg`, 3.6 arcsec (see \"Limits\")",
     .description = "the half-angle theta: the boresight must stay this far from the axis"},
    {.path = "keep_in", .type = T::TableArray, .range = closed(0, kMaxCones),
     .description = "the keep-in zones, one `[[keep_in]]` table each (see [constraints.md](constraints.md))"},
    {.path = "keep_in.#.name", .type = T::String, .def = computed("`keep_in_<i>`, i from 1"),
     .also = "letters, digits, `_` and `-`, at most 32, unique among the constraints",
     .description = "the zone's name, in messages and outputs"},
    {.path = "keep_in.#.sensor", .type = T::String, .def = computed("the first sensor"),
     .also = "a `[[sensor]]` name (`boresight` without `[[sensor]]` tables)",
     .description = "the sensor whose boresight must stay inside the zone"},
    {.path = "keep_in.#.body", .type = T::Enum, .choices = "sun moon earth",
     .also = "not with `axis` or `axis_rate`; needs `[epoch]`, and `earth` needs `[orbit]`",
     .description = "the axis is this body's direction from the spacecraft at t, as the sky gives it "
                    "([sky.md](sky.md)): the Sun and the Moon at their stated half-angle, the Earth's half-angle "
                    "`half_angle_deg` plus the limb's apparent radius `asin(R_E / |r|)`"},
    {.path = "keep_in.#.axis", .type = T::Vector3,
     .def = computed("**required** without `body`; not allowed with it"), .also = "non-zero",
     .description = "the zone's axis y, inertial frame; normalised, with a warning when its norm is not 1 to within "
                    "1e-9"},
    {.path = "keep_in.#.axis_rate", .type = T::Vector3, .def = value(0), .unit = "rad/s",
     .description = "the axis turns at this constant angular velocity, inertial frame (the Earth's direction in a "
                    "circular orbit: the orbit rate about the orbit normal); see [constraints.md](constraints.md), C7"},
    {.path = "keep_in.#.half_angle_deg", .type = T::Number, .def = required(),
     .range = closedOpen(limits::kMinHalfAngleDeg, 180), .unit = "deg",
     .also = "the lower end is `limits::kMinHalfAngleDeg`, 3.6 arcsec",
     .description = "the half-angle theta: the boresight must stay within this angle of the axis"},
    {.path = "epoch.utc", .type = T::String, .def = required("**required** with the table"),
     .also = "ISO 8601 UTC, `YYYY-MM-DDTHH:MM:SS[.f]Z` (1 to 9 decimals), years 1900 to 2099",
     .description = "the UTC instant of t = 0 ([sky.md](sky.md), \"Time\"); `t` stays seconds from it. "
                    "Without `[epoch]` the run has no date and no body constraint"},
    {.path = "orbit.model", .type = T::Enum, .choices = "kepler j2", .def = text("kepler"),
     .description = "the two-body ellipse, or with the secular first-order J2 rates of the node, the argument "
                    "of perigee and the mean anomaly ([sky.md](sky.md), \"Orbit\"). N is then the GCRF"},
    {.path = "orbit.a_km", .type = T::Number, .range = gt(0), .unit = "km",
     .also = "exactly one of `a_km`, `altitude_km`, or `r_km` with `v_km_s`; perigee `a (1 - e)` above "
             "R_E = 6378.137 km",
     .description = "the semi-major axis"},
    {.path = "orbit.altitude_km", .type = T::Number, .range = gt(0), .unit = "km", .also = "not with `e`",
     .description = "a circular orbit this far above R_E = 6378.137 km; its argument of latitude at t = 0 is "
                    "`argp_deg + nu_deg`"},
    {.path = "orbit.e", .type = T::Number, .def = value(0), .range = closedOpen(0, 1),
     .description = "the eccentricity (closed orbits only)"},
    {.path = "orbit.i_deg", .type = T::Number, .def = value(0), .range = closed(0, 180), .unit = "deg",
     .description = "the inclination to N's equator (the ICRS one)"},
    {.path = "orbit.raan_deg", .type = T::Number, .def = value(0), .unit = "deg",
     .description = "the right ascension of the ascending node, from N's x axis"},
    {.path = "orbit.argp_deg", .type = T::Number, .def = value(0), .unit = "deg",
     .description = "the argument of perigee"},
    {.path = "orbit.nu_deg", .type = T::Number, .def = value(0), .unit = "deg",
     .description = "the true anomaly at t = 0"},
    {.path = "orbit.r_km", .type = T::Vector3, .unit = "km", .also = "with `v_km_s`; not with the elements",
     .description = "the position at t = 0 in N (the GCRF); under `j2` the mean state"},
    {.path = "orbit.v_km_s", .type = T::Vector3, .unit = "km/s", .also = "with `r_km`; an elliptic orbit",
     .description = "the velocity at t = 0 in N"},
    {.path = "initial.attitude", .type = T::Attitude, .def = required(),
     .description = "`R_NB(0)`, body to inertial; see \"Attitudes\" below"},
    {.path = "initial.omega", .type = T::Vector3, .def = value(0), .unit = "rad/s",
     .description = "`omega_BN_B(0)`, body frame"},
    {.path = "desired.attitude", .type = T::Attitude, .def = value(0, "identity"),
     .used_with = "constant spin slew sequence",
     .description = "`R_ND0`, the reference at t = 0; see \"Attitudes\" below"},
    {.path = "desired.omega", .type = T::Vector3, .def = value(0, "`[0, 0, 0]`; **required** for `spin`"),
     .unit = "rad/s", .used_with = "constant spin",
     .description = "desired frame: the reference is the constant-rate spin `R_ND0 exp(t omega^)`"},
    {.path = "desired.model", .type = T::Enum, .choices = "constant spin slew sequence table", .def = text("constant"),
     .description = "the reference `R_ND(t)`: analytic, or `table`, a profile from a file; see below and "
                    "[tracking.md](tracking.md)"},
    {.path = "desired.file", .type = T::String, .def = required(), .used_with = "table",
     .description = "the profile's CSV, relative to the scenario's directory: rows of `t, q_w, q_x, q_y, q_z` "
                    "(`q_ND`, Hamilton, scalar first) from t = 0, optionally `omega_x, omega_y, omega_z` "
                    "(rad/s, desired frame); see \"Reference profiles\" below"},
    {.path = "desired.final_attitude", .type = T::Attitude, .def = required(), .used_with = "slew",
     .description = "the slew's target"},
    {.path = "desired.start_s", .type = T::Number, .def = value(0), .range = ge(0), .unit = "s", .used_with = "slew",
     .description = "the reference holds `R_ND0` until then"},
    {.path = "desired.duration_s", .type = T::Number, .def = required(), .range = gt(0), .unit = "s",
     .used_with = "slew", .description = "the slew's duration"},
    {.path = "desired.segment", .type = T::TableArray, .def = required(), .range = ge(1), .used_with = "sequence",
     .description = "the segments in order, each a `[[desired.segment]]` table (below)"},
    {.path = "desired.segment.#.model", .type = T::Enum, .choices = "spin slew hold", .def = required(),
     .description = "spin at `omega`, slew to `final_attitude`, or hold the attitude"},
    {.path = "desired.segment.#.omega", .type = T::Vector3, .def = required(), .unit = "rad/s", .used_with = "spin",
     .description = "the spin rate, desired frame"},
    {.path = "desired.segment.#.duration_s", .type = T::Number, .def = required(), .range = gt(0), .unit = "s",
     .description = "the segment's duration"},
    {.path = "desired.segment.#.final_attitude", .type = T::Attitude, .def = required(), .used_with = "slew",
     .description = "the slew's target"},
    {.path = "disturbance.model", .type = T::Enum, .choices = "none paper constant sinusoid gravity_gradient",
     .def = text("none"),
     .description = "the disturbance `tau_d(t)` acting on the plant; the models are below. `gravity_gradient`: "
                    "that torque alone (`[disturbance.gravity_gradient]` adds it to any model)"},
    {.path = "disturbance.bound", .type = T::Number, .def = computed("the model's `amplitudeBound()`"),
     .range = ge(0), .unit = "N m",
     .description = "`tau_bar_d` in the controller's gamma; a loud warning when below the model's peak over the run"},
    {.path = "disturbance.vector", .type = T::Vector3, .def = required(), .unit = "N m", .used_with = "constant",
     .description = "`tau_d = vector`"},
    {.path = "disturbance.amplitude", .type = T::Vector3, .def = required(), .unit = "N m", .used_with = "sinusoid",
     .description = "`a` in `tau_k = a_k sin(w_k t + phi_k)`"},
    {.path = "disturbance.frequency", .type = T::Vector3, .def = required(), .unit = "rad/s", .used_with = "sinusoid",
     .description = "`w` in `tau_k = a_k sin(w_k t + phi_k)`"},
    {.path = "disturbance.phase", .type = T::Vector3, .def = value(0), .unit = "rad", .used_with = "sinusoid",
     .description = "`phi` in `tau_k = a_k sin(w_k t + phi_k)`"},
    {.path = "disturbance.gravity_gradient.mean_motion", .type = T::Number,
     .def = computed("**required** with the table (and for model `gravity_gradient`) without `[orbit]`; not "
                     "allowed with `[orbit]`, whose `mu / |r|^3` it is then"),
     .range = gt(0),
     .unit = "rad/s",
     .description = "the circular orbit's mean motion `n`: `tau = 3 n^2 r_B x (I r_B)`, added to the model's torque "
                    "([theory.md](theory.md), (G1))"},
    {.path = "disturbance.gravity_gradient.nadir", .type = T::Vector3,
     .def = computed("**required** without `[orbit]`; not allowed with it"), .also = "non-zero",
     .description = "the nadir `r_N(0)`, inertial frame, at t = 0; normalised, with a warning when its norm is not "
                    "1 to within 1e-9"},
    {.path = "disturbance.gravity_gradient.orbit_normal", .type = T::Vector3,
     .def = computed("**required** without `[orbit]`; not allowed with it"),
     .also = "non-zero and perpendicular to `nadir` (to 1e-6 in cosine)",
     .description = "the orbit normal `o_N`, inertial frame: the nadir turns about it, "
                    "`r_N(t) = cos(n t) r_N(0) + sin(n t) o_N x r_N(0)`"},
    {.path = "controller.law", .type = T::Enum,
     .choices = "ftsmc ftsmc-unconstrained ftsmc-tracking kulumani-lee geometric-pd", .def = text("ftsmc"),
     .description = "`ftsmc`: the paper's law; `ftsmc-unconstrained`: Psi = Psi_x, cones ignored by the law; "
                    "`ftsmc-tracking`: the paper's law compensated for a moving reference ([tracking.md](tracking.md)); "
                    "`kulumani-lee`, `geometric-pd`: the baselines ([theory.md](theory.md), \"Baseline laws\")"},
    {.path = "controller.scalar", .type = T::Enum, .choices = "double float", .def = text("double"),
     .description = "the scalar the law and the safety filter compute in: `float` runs them as a "
                    "single-precision flight build does, the plant staying in double ([precision.md](precision.md))"},
    {.path = "controller.alpha", .type = T::Number, .def = value(defaults::ftsmc::alpha),
     .range = gt(0), .description = "barrier weight"},
    {.path = "controller.beta1", .type = T::Number, .def = value(defaults::ftsmc::beta1),
     .range = gt(0), .unit = "rad/s",
     .description = "sliding surface gain of the p-term"},
    {.path = "controller.beta2", .type = T::Number, .def = value(defaults::ftsmc::beta2),
     .range = gt(0), .unit = "rad/s",
     .description = "sliding surface gain of the q-term"},
    {.path = "controller.beta3", .type = T::Number, .def = value(defaults::ftsmc::beta3),
     .range = gt(0), .unit = "N m/(rad/s)^p1",
     .description = "reaching-law gain of the p1-term"},
    {.path = "controller.beta4", .type = T::Number, .def = value(defaults::ftsmc::beta4),
     .range = gt(0), .unit = "N m/(rad/s)^q1",
     .description = "reaching-law gain of the q1-term"},
    {.path = "controller.p", .type = T::Number, .def = value(defaults::ftsmc::p), .range = open(0, 1),
     .description = "sliding surface exponent: 0 < p < 1 < q"},
    {.path = "controller.q", .type = T::Number, .def = value(defaults::ftsmc::q), .range = gt(1),
     .description = "sliding surface exponent"},
    {.path = "controller.p1", .type = T::Number, .def = value(defaults::ftsmc::p1), .range = open(0, 1),
     .description = "reaching-law exponent: 0 < p1 < 1 < q1"},
    {.path = "controller.q1", .type = T::Number, .def = value(defaults::ftsmc::q1), .range = gt(1),
     .description = "reaching-law exponent"},
    {.path = "controller.epsilon", .type = T::Number, .def = value(defaults::ftsmc::epsilon), .range = gt(0),
     .description = "regularisation radius of f_p"},
    {.path = "controller.tracking_epsilon", .type = T::Number, .def = value(defaults::ftsmc::tracking_epsilon),
     .range = gt(0),
     .description = "`eps_k` of the `ftsmc-tracking` shift `kappa = e_r (nu·e_b)/(|e_r|^2 + eps_k^2)`"},
    {.path = "controller.lambda", .type = T::NumberOrAuto, .def = text("auto"), .range = gt(0), .unit = "1/s",
     .description = "`\"auto\"`: the smallest value with `‖S(0)‖ <= rho(0)`, plus 5 % (below)"},
    {.path = "controller.psi_max", .type = T::Number, .def = value(defaults::ftsmc::psi_max), .range = gt(0),
     .also = "and > Psi(R_e(0)) of the chosen law", .description = "`Psi_max` of the rho barrier"},
    {.path = "controller.boundary_layer", .type = T::Number, .def = value(defaults::ftsmc::boundary_layer),
     .range = ge(0), .unit = "rad/s",
     .description = "0 keeps the paper's `sgn(S)`; phi > 0 uses `sat(S/phi)`"},
    {.path = "controller.kulumani-lee.G", .type = T::Vector3, .def = computed("`[0.9, 1.0, 1.1]` (the authors')"),
     .range = gt(0), .description = "the diagonal of G in `A = 1/2 tr[G (I - R_d^T R)]`"},
    {.path = "controller.kulumani-lee.kp", .type = T::Number, .def = computed("`Jm wn^2` [4]"), .range = gt(0),
     .unit = "N m", .description = "attitude gain"},
    {.path = "controller.kulumani-lee.kv", .type = T::Number, .def = computed("`2 zeta wn Jm` [80]"),
     .range = gt(0), .unit = "N m s/rad", .description = "rate gain"},
    {.path = "controller.kulumani-lee.alpha", .type = T::Number, .def = value(5), .range = gt(0),
     .description = "barrier weight, `B_i = -(1/alpha) ln(m_i / (1 + cos theta_i))`"},
    {.path = "controller.kulumani-lee.kd", .type = T::Number, .def = computed("`0.4 kp` per rad [1.6]"),
     .range = gt(0), .unit = "N m/rad", .description = "estimate gain: `d delta_hat/dt = kd (e_W + c e_R)`"},
    {.path = "controller.kulumani-lee.c", .type = T::Number, .def = computed("`wn / 2` [0.05]"), .range = gt(0),
     .unit = "rad/s", .description = "the weight of `e_R` in the estimate's update"},
    {.path = "controller.kulumani-lee.adaptive", .type = T::Boolean, .def = value(1),
     .description = "`false`: `delta_hat` is not fed back (it is still integrated and recorded)"},
    {.path = "controller.geometric-pd.kR", .type = T::Number, .def = computed("`Jm wn^2` [4]"), .range = gt(0),
     .unit = "N m", .description = "attitude gain"},
    {.path = "controller.geometric-pd.kW", .type = T::Number, .def = computed("`2 zeta wn Jm` [80]"),
     .range = gt(0), .unit = "N m s/rad", .description = "rate gain"},
    {.path = "simulation.duration", .type = T::Number, .def = value(200), .range = gt(0), .unit = "s",
     .also = "and an integer multiple of `control_period` (relative tolerance `tol::kStepCount` = 1e-9); at most "
             "1e9 integrator steps, `duration / control_period * substeps` (see \"Limits\")",
     .description = "the run's length"},
    {.path = "simulation.control_period", .type = T::Number, .def = value(0.01), .range = gt(0), .unit = "s",
     .description = "the torque is held constant (zero-order hold) over each period"},
    {.path = "simulation.substeps", .type = T::Integer, .def = value(1), .range = closed(1, INT_MAX),
     .description = "RK4 steps per control period"},
    {.path = "simulation.output_every", .type = T::Integer, .def = value(1), .range = closed(1, INT_MAX),
     .description = "write every N-th control step. `check` estimates trajectory.csv's size (about 18 bytes a "
                    "cell); `simulate` warns above 100 MB and names the output_every that fits"},
    {.path = "simulation.settle_tol_deg", .type = T::Number, .def = value(0.5), .range = gt(0), .unit = "deg",
     .description = "the error angle that counts as settled"},
    {.path = "actuator.type", .type = T::Enum, .choices = "ideal wheels", .def = text("ideal"),
     .description = "`ideal`: the body receives the commanded torque, clipped per axis to `max_torque` when it is "
                    "given; `wheels`: reaction wheels, `[actuator.wheels]` ([actuators.md](actuators.md))"},
    {.path = "actuator.max_torque", .type = T::Vector3, .def = computed("none: unbounded"), .range = gt(0),
     .unit = "N m", .used_with = "ideal", .selector = "type",
     .description = "the saturation of the applied torque, per body axis"},
    {.path = "actuator.wheels.layout", .type = T::Enum, .choices = "orthogonal3 pyramid4 custom",
     .def = required("**required** for type `wheels`"),
     .description = "the spin axes: `orthogonal3`: body x, y, z; `pyramid4`: `[sin c cos psi_i, sin c sin psi_i, "
                    "cos c]` with `psi_i` = 0°, 90°, 180°, 270°; `custom`: one `[[actuator.wheels.wheel]]` each"},
    {.path = "actuator.wheels.cant_deg", .type = T::Number,
     .def = value(54.735610317245346, "54.7356 (`acos(1/sqrt 3)`: the same capacity on every body axis)"),
     .range = open(0, 90), .unit = "deg", .used_with = "pyramid4", .selector = "layout",
     .description = "the angle `c` between each spin axis and the body z axis"},
    {.path = "actuator.wheels.spin_inertia", .type = T::Number, .def = required("**required**, unless every `[[actuator.wheels.wheel]]` gives it"), .range = gt(0), .unit = "kg m^2", .description = "`J_s`, the rotor's inertia about its spin axis"},
    {.path = "actuator.wheels.max_torque", .type = T::Number, .def = required("**required**, unless every `[[actuator.wheels.wheel]]` gives it"), .range = gt(0), .unit = "N m", .description = "the motor torque limit (the limit chain's step 1)"},
    {.path = "actuator.wheels.max_speed_rpm", .type = T::Number, .def = required("**required**, unless every `[[actuator.wheels.wheel]]` gives it"), .range = gt(0), .unit = "rpm", .description = "the speed limit relative to the body: torque that would drive `|Omega|` past it within a period is cut (step 4)"},
    {.path = "actuator.wheels.initial_speed_rpm", .type = T::Number, .def = value(0), .unit = "rpm", .description = "`Omega(0)`, relative to the body; `|Omega(0)| <= max_speed_rpm`"},
    {.path = "actuator.wheels.viscous", .type = T::Number, .def = value(0), .range = ge(0), .unit = "N m s/rad", .description = "viscous friction `c_v`"},
    {.path = "actuator.wheels.coulomb", .type = T::Number, .def = value(0), .range = ge(0), .unit = "N m", .description = "Coulomb friction `c_c`"},
    {.path = "actuator.wheels.stribeck", .type = T::Number, .def = value(0), .range = ge(0), .unit = "N m", .description = "extra friction at rest `c_s`, decaying as `exp(-(Omega/Omega_s)^2)`"},
    {.path = "actuator.wheels.stribeck_speed_rpm", .type = T::Number, .def = value(10), .range = gt(0), .unit = "rpm", .description = "the Stribeck speed `Omega_s`"},
    {.path = "actuator.wheels.min_torque", .type = T::Number, .def = value(0), .range = ge(0), .unit = "N m", .description = "the dead band: a command below it gives no torque (step 2); `< max_torque`"},
    {.path = "actuator.wheels.max_power", .type = T::Number, .def = computed("none (unlimited)"), .range = gt(0), .unit = "W", .description = "the power limit `|u Omega| <= max_power` (step 3)"},
    {.path = "actuator.wheels.failed", .type = T::IntegerList, .def = computed("`[]`"), .range = closed(1, kMaxWheels),
     .also = "each at most the wheel count, no repeats; the working wheels must span 3-D space",
     .description = "failed wheels, numbered from 1 as in the CSV columns: out of the allocation, coasting under "
                    "friction"},
    {.path = "actuator.wheels.wheel", .type = T::TableArray, .def = required(), .range = closed(1, kMaxWheels),
     .used_with = "custom", .selector = "layout",
     .description = "one `[[actuator.wheels.wheel]]` table per wheel (`kMaxWheels` = 8 at most), in the order "
                    "of the CSV columns"},
    {.path = "actuator.wheels.wheel.#.axis", .type = T::Vector3, .def = required(), .also = "non-zero",
     .description = "the spin axis `g_i`, body frame; normalised, with a warning when its norm is not 1 to within "
                    "1e-9"},
    {.path = "actuator.wheels.wheel.#.spin_inertia", .type = T::Number, .def = computed("`actuator.wheels.spin_inertia`"), .range = gt(0), .unit = "kg m^2", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.max_torque", .type = T::Number, .def = computed("`actuator.wheels.max_torque`"), .range = gt(0), .unit = "N m", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.max_speed_rpm", .type = T::Number, .def = computed("`actuator.wheels.max_speed_rpm`"), .range = gt(0), .unit = "rpm", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.initial_speed_rpm", .type = T::Number, .def = computed("`actuator.wheels.initial_speed_rpm`"), .unit = "rpm", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.viscous", .type = T::Number, .def = computed("`actuator.wheels.viscous`"), .range = ge(0), .unit = "N m s/rad", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.coulomb", .type = T::Number, .def = computed("`actuator.wheels.coulomb`"), .range = ge(0), .unit = "N m", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.stribeck", .type = T::Number, .def = computed("`actuator.wheels.stribeck`"), .range = ge(0), .unit = "N m", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.stribeck_speed_rpm", .type = T::Number, .def = computed("`actuator.wheels.stribeck_speed_rpm`"), .range = gt(0), .unit = "rpm", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.min_torque", .type = T::Number, .def = computed("`actuator.wheels.min_torque`"), .range = ge(0), .unit = "N m", .description = "this wheel's own value"},
    {.path = "actuator.wheels.wheel.#.max_power", .type = T::Number, .def = computed("`actuator.wheels.max_power`"), .range = gt(0), .unit = "W", .description = "this wheel's own value"},
    {.path = "safety.filter", .type = T::Enum, .choices = "none cbf", .def = text("none"),
     .description = "`cbf`: the barrier filter around the law; needs `[actuator] max_torque` or wheels "
                    "above `disturbance.bound`. Fixed cones: the braking-aware filter; moving cones (`body`, "
                    "`axis_rate`): the backup-set filter, which turns to a safe harbour ([safety.md](safety.md), S10)"},
    {.path = "safety.backup_kp", .type = T::Number,
     .def = computed("`a_b / sin(20 deg)`, `a_b = 0.7 * 0.8 (U_bar - d_bar) / lambda_max(J)`"), .range = gt(0),
     .unit = "1/s^2", .description = "the backup law's attitude gain k_p (moving cones only, S10)"},
    {.path = "safety.backup_kd", .type = T::Number, .def = computed("`2 sqrt(safety.backup_kp)`"), .range = gt(0),
     .unit = "1/s", .description = "the backup law's rate gain k_d (moving cones only)"},
    {.path = "safety.backup_step_s", .type = T::Number, .def = value(2), .range = gt(0), .unit = "s",
     .description = "the RK4 step of the backup's trajectory, integrated each control step (moving cones only)"},
    {.path = "safety.backup_horizon_s", .type = T::Number,
     .def = computed("1.5 times the backup's own slew from 175 deg, in whole `backup_step_s`"), .range = gt(0),
     .unit = "s", .also = "a whole number of `backup_step_s`, at most 256 of them",
     .description = "the backup's horizon T_B (moving cones only)"},
    {.path = "safety.backup_terminal_deg", .type = T::Number, .def = value(3.5), .range = open(0, 90),
     .unit = "deg", .description = "Phi_T: the backup's terminal set keeps the boresight within it of its harbour"},
    {.path = "safety.harbour", .type = T::TableArray, .range = closed(0, limits::kMaxHarbours),
     .description = "the backup's harbours, one `[[safety.harbour]]` table each (4 at most); none: the loader "
                    "searches +-n, the turning axes and a grid over the run and keeps up to 4, spread at least "
                    "60 deg apart (moving cones only, S10)"},
    {.path = "safety.harbour.#.direction", .type = T::Vector3, .def = required(), .also = "non-zero",
     .description = "the harbour, an inertial direction for sensor 0's boresight; normalised"},
    {.path = "safety.buffer_deg", .type = T::Number, .def = value(0), .range = closedOpen(0, 180), .unit = "deg",
     .description = "an extra angle kept from every cone edge, by the filter and in `viable_start`"},
    {.path = "safety.alpha", .type = T::Number, .def = value(1), .range = gt(0), .unit = "1/s",
     .also = "and `alpha * control_period <= 1`",
     .description = "the rate of the barrier condition `dH/dt >= -alpha H`: how late the filter starts braking"},
    {.path = "sensors.star_tracker.noise_cross_arcsec", .type = T::Number, .def = value(5), .range = gt(0),
     .unit = "arcsec", .description = "white attitude noise across the boresight, 1 sigma per axis"},
    {.path = "sensors.star_tracker.noise_about_arcsec", .type = T::Number, .def = value(40), .range = gt(0),
     .unit = "arcsec", .description = "white attitude noise about the boresight, 1 sigma"},
    {.path = "sensors.star_tracker.rate_hz", .type = T::Number, .def = value(5), .range = gt(0), .unit = "Hz",
     .also = "`1 / (rate_hz * simulation.control_period)` a positive integer",
     .description = "measurements per second, taken at control instants"},
    {.path = "sensors.star_tracker.bias_arcsec", .type = T::Vector3, .def = value(0), .unit = "arcsec",
     .description = "a fixed misalignment, a body-frame rotation vector: the tracker reports `R exp(bias^) "
                    "exp(nu^)`; the estimator does not know it"},
    {.path = "sensors.star_tracker.sun_exclusion_deg", .type = T::Number, .def = value(0),
     .range = closedOpen(0, 180), .unit = "deg",
     .description = "no measurement while the tracker's boresight is within this angle of the Sun; 0: never "
                    "blind"},
    {.path = "sensors.star_tracker.sun_direction", .type = T::Vector3,
     .def = computed("the axis of the `[[keep_out]]` named `sun`"), .also = "non-zero",
     .description = "the Sun's direction, inertial frame; needed when `sun_exclusion_deg > 0`"},
    {.path = "sensors.star_tracker.sensor", .type = T::String, .def = computed("the first sensor"),
     .also = "a `[[sensor]]` name, or `boresight` without them",
     .description = "the sensor whose boresight is the tracker's optical axis"},
    {.path = "sensors.gyro.arw_deg_per_sqrt_h", .type = T::Number, .def = value(0.01), .range = ge(0),
     .unit = "deg/sqrt(h)", .description = "angle random walk"},
    {.path = "sensors.gyro.rrw_deg_per_h_per_sqrt_h", .type = T::Number, .def = value(0.001), .range = ge(0),
     .unit = "deg/h/sqrt(h)", .description = "rate random walk of the bias (bias instability)"},
    {.path = "sensors.gyro.initial_bias_deg_per_h", .type = T::Number, .def = value(1), .range = ge(0),
     .unit = "deg/h",
     .description = "1 sigma per axis of the true initial bias, drawn per run; the estimator starts at zero "
                    "with this sigma"},
    {.path = "sensors.gyro.rate_hz", .type = T::Number, .def = computed("`1 / simulation.control_period`"),
     .range = gt(0), .unit = "Hz",
     .also = "`m = rate_hz * simulation.control_period` a positive integer dividing `simulation.substeps`",
     .description = "samples per second, each the mean rate over its interval"},
    {.path = "estimator.type", .type = T::Enum, .choices = "truth mekf", .def = text("truth"),
     .description = "what the law and the safety filter read: `truth`, the true state; `mekf`, the "
                    "multiplicative extended Kalman filter of `[sensors]` ([sensing.md](sensing.md))"},
    {.path = "estimator.initial_sigma_deg", .type = T::Number, .def = value(0.1), .range = gt(0), .unit = "deg",
     .description = "1 sigma per axis of the estimate's initial attitude error, drawn per run"},
    {.path = "estimator.noise_scale", .type = T::Number, .def = value(1), .range = gt(0),
     .description = "the filter's process and measurement covariances are the sensor specs' times this (1: "
                    "tuned to the specs)"},
    {.path = "estimator.margin_sigma", .type = T::Number, .def = value(3), .range = ge(0),
     .description = "the safety filter keeps this many standard deviations of the estimation error from every "
                    "cone edge, on top of `safety.buffer_deg` (sensing.md, E9)"},
    {.path = "estimator.seed", .type = T::Integer, .def = value(1), .range = closed(0, INT_MAX),
     .description = "the sensors' noise streams of a single run; a campaign's run k uses the campaign seed and k"},
    {.path = "timing.delay_steps", .type = T::Integer, .def = value(0), .range = closed(0, limits::kMaxDelaySteps),
     .description = "the torque applied over `[t_k, t_k+1)` was computed at `t_(k - delay_steps)`; zero torque "
                    "before the first command arrives"},
    {.path = "timing.torque_quantum_Nm", .type = T::Number, .def = value(0), .range = ge(0), .unit = "N m",
     .description = "the actuator's command step: each body-axis torque (each wheel's motor torque with wheels) "
                    "is rounded to a multiple of it; 0: none"},
    {.path = "constraints.strict_assumption3", .type = T::Boolean, .def = value(0),
     .description = "`true`: overlapping cones are an error instead of a warning"},
    {.path = "montecarlo.initial_attitude", .type = T::Enum, .choices = "nominal uniform gaussian",
     .def = text("uniform"),
     .description = "`uniform`: Shoemake's uniform sampling over SO(3). `gaussian`: `R(0) exp(d^)` with "
                    "`d_k ~ N(0, sigma_deg)`."},
    {.path = "montecarlo.sigma_deg", .type = T::Number, .def = value(5), .range = gt(0), .unit = "deg",
     .description = "the `gaussian` perturbation, per axis"},
    {.path = "montecarlo.min_initial_margin_deg", .type = T::Number, .def = value(1), .range = closedOpen(0, 180),
     .unit = "deg", .description = "a drawn start (and a drawn target) closer than this to any cone is redrawn"},
    {.path = "montecarlo.tr_margin", .type = T::Number, .def = value(0.1), .range = closedOpen(0, 4),
     .description = "a start with `tr R_e(0) < -1 + tr_margin` is redrawn (the antipode of the target)"},
    {.path = "montecarlo.desired_attitude", .type = T::Enum, .choices = "nominal uniform", .def = text("nominal"),
     .description = "`uniform`: Shoemake's sampling, with the same cone rejection; a moving reference is moved "
                    "rigidly to the drawn start"},
    {.path = "montecarlo.omega_sigma", .type = T::Number, .def = value(0.01), .range = ge(0), .unit = "rad/s",
     .description = "per-axis Gaussian added to `initial.omega`"},
    {.path = "montecarlo.inertia_percent", .type = T::Number, .def = value(0), .range = closedOpen(0, 100),
     .unit = "%", .description = "each principal moment scaled by `1 + U(-p, p)/100`"},
    {.path = "montecarlo.inertia_axis_deg", .type = T::Number, .def = value(0), .range = ge(0), .unit = "deg",
     .description = "the principal axes rotated by `exp(d^)`, `d_k ~ N(0, sigma)`"},
    {.path = "montecarlo.disturbance_scale", .type = T::Number, .def = value(0), .range = closed(0, 1),
     .description = "each axis amplitude (or constant component) scaled by `1 + U(-s, s)`"},
    {.path = "montecarlo.disturbance_phase_deg", .type = T::Number, .def = value(0), .range = ge(0), .unit = "deg",
     .description = "each axis phase shifted by `U(-p, p)` (sinusoid and paper models)"},
    {.path = "montecarlo.desired_rate_max", .type = T::Number, .def = value(0), .range = ge(0), .unit = "rad/s",
     .description = "> 0: the reference becomes a spin from the (drawn) start, with a rate uniform in the ball of "
                    "this radius; redrawn until `R_d(t)` stays outside every cone for the whole run "
                    "([tracking.md](tracking.md))"},
    {.path = "montecarlo.epoch_spread_s", .type = T::Number, .def = value(0), .range = ge(0), .unit = "s",
     .description = "> 0: each run's epoch is `[epoch] utc` plus `U(0, spread)` (to the nanosecond), and the whole "
                    "sky moves with it: the Sun, the Moon, the orbit's phase and the Earth; needs `[epoch]` (86400: "
                    "a day)"},
});

constexpr auto kAttitudeForms = std::to_array<SchemaKey>({
    {.path = "rotvec", .type = T::Vector3, .unit = "rad",
     .description = "`R = exp(rotvec^)`, the literal matrix exponential. The vector is not normalised, so the "
                    "rotation angle is its norm."},
    {.path = "quaternion", .type = T::Quaternion, .also = "non-zero",
     .description = "scalar first; normalised, with a warning when its norm is not 1 to within 1e-9"},
    {.path = "matrix", .type = T::Matrix3,
     .also = "a rotation: `‖R^T R - I‖_F <= tol::kRotationInput` and `|det R - 1| <= tol::kRotationInput` (1e-6)",
     .description = "by rows; projected onto SO(3) (`so3::project`). Anything else, such as a reflection, is an "
                    "error."},
});

using schema_detail::contains;

// The table's own consistency, proven at compile time.
constexpr bool pathsUnique() {
  for (std::size_t i = 0; i < kSchema.size(); ++i)
    for (std::size_t j = i + 1; j < kSchema.size(); ++j)
      if (kSchema[i].path == kSchema[j].path) return false;
  return true;
}
constexpr bool defaultsAllowed() {
  for (const SchemaKey& k : kSchema) {
    if (k.def.kind != DefaultKind::Value) continue;
    if (k.type == T::Enum && !contains(k.choices, k.def.text)) return false;
    if ((k.type == T::Number || k.type == T::Integer || k.type == T::Vector3) && !k.range.contains(k.def.number))
      return false;
  }
  return true;
}
static_assert(pathsUnique(), "two schema entries share a path");
static_assert(defaultsAllowed(), "a schema default is outside its own range or choices");

bool isForm(const SchemaKey& k) { return &k >= kAttitudeForms.data() && &k < kAttitudeForms.data() + kAttitudeForms.size(); }

}  // namespace

std::span<const SchemaKey> schemaKeys() { return kSchema; }
std::span<const SchemaKey> attitudeForms() { return kAttitudeForms; }

const SchemaKey* findSchemaKey(std::string_view path) {
  for (const SchemaKey& k : kSchema)
    if (k.path == path) return &k;
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return nullptr;
  const SchemaKey* parent = findSchemaKey(path.substr(0, dot));
  if (!parent || parent->type != T::Attitude) return nullptr;
  for (const SchemaKey& f : kAttitudeForms)
    if (f.path == path.substr(dot + 1)) return &f;
  return nullptr;
}

std::string_view schemaTableOf(const SchemaKey& k) {
  if (isForm(k)) return "attitude";
  const std::size_t dot = k.path.rfind('.');
  std::string_view table = dot == std::string_view::npos ? std::string_view() : k.path.substr(0, dot);
  if (table.ends_with(".#")) table.remove_suffix(2);
  return table;
}

std::vector<std::string> schemaTables() {
  std::vector<std::string> out;
  for (const SchemaKey& k : kSchema)
    if (std::find(out.begin(), out.end(), schemaTableOf(k)) == out.end()) out.emplace_back(schemaTableOf(k));
  out.emplace_back("attitude");
  return out;
}

const std::vector<std::string>& schemaLeaves() {
  static const std::vector<std::string> leaves = [] {
    std::vector<std::string> out;
    for (const SchemaKey& k : kSchema) {
      if (k.type == T::Attitude)
        for (const SchemaKey& f : kAttitudeForms) out.push_back(fmt::format("{}.{}", k.path, f.path));
      else if (k.type != T::TableArray)
        out.emplace_back(k.path);
    }
    return out;
  }();
  return leaves;
}

}  // namespace keepout
