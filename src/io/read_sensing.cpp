// The loader's sensing tables: [sensors.star_tracker], [sensors.gyro],
// [estimator] and [timing] (docs/sensing.md, docs/scenario.md).

#include <numbers>
#include <climits>

#include "loader_parts.hpp"
#include "keepout/dynamics/sensors.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {

namespace {

constexpr double kRadPerArcsec = std::numbers::pi / 180.0 / 3600.0;

/// x as a positive integer, or nullopt when it is not one to within the step-count tolerance.
std::optional<int> wholeNumber(double x) {
  const double n = std::round(x);
  if (!(n >= 1.0 && n <= static_cast<double>(INT_MAX) && std::abs(n - x) <= tol::kStepCount * x)) return std::nullopt;
  return static_cast<int>(n);
}

/// The Sun's direction: sun_direction, else the axis of the keep-out constraint named `sun`.
Vec3 sunDirection(const Section& t, Scenario& s) {
  if (t.has("sun_direction")) return readDirection(t, "sun_direction", s.warnings);
  for (int i = 0; i < s.cones.size(); ++i) {
    if (constraintName(s, i) != "sun" || s.cones[i].kind != ConstraintKind::KeepOut) continue;
    if (s.cones[i].axis_rate != Vec3::Zero())
      t.failAs("sun_direction", "the axis of keep_out sun",
               "the keep_out named sun turns (axis_rate), and the tracker's Sun is fixed: give "
               "sensors.star_tracker.sun_direction = [x, y, z] (inertial frame)");
    t.record("sun_direction", nlohmann::ordered_json::array({s.cones[i].axis.x(), s.cones[i].axis.y(), s.cones[i].axis.z()}));
    return s.cones[i].axis;
  }
  t.failAs("sun_direction", "the axis of keep_out sun",
           "sun_exclusion_deg > 0 needs the Sun's direction: give sensors.star_tracker.sun_direction = [x, y, z] "
           "(inertial frame), or name a [[keep_out]] table `sun`");
}

}  // namespace

SensingSpec readSensing(const Section& top, Scenario& s) {
  SensingSpec spec;
  const Section est = top.sub("estimator");
  spec.estimator = est.choice("type") == "mekf" ? EstimatorKind::Mekf : EstimatorKind::Truth;
  const Section timing = top.sub("timing");
  spec.delay_steps = timing.integer("delay_steps");
  spec.torque_quantum = timing.number("torque_quantum_Nm");
  const Section sensors = top.sub("sensors");
  if (!spec.estimated()) {
    if (sensors.present())
      s.warnings.push_back(
          "[sensors] is read only with estimator.type = \"mekf\": with \"truth\" the law reads the true state");
    return spec;
  }
  const double T = s.sim.control_period;

  const Section st = sensors.sub("star_tracker");
  spec.tracker.sigma_cross = st.number("noise_cross_arcsec") * kRadPerArcsec;
  spec.tracker.sigma_about = st.number("noise_about_arcsec") * kRadPerArcsec;
  spec.tracker.bias_B = st.vec3("bias_arcsec") * kRadPerArcsec;
  spec.tracker.boresight_B = s.cones.boresight(readSensorRef(st, s.sensor_names));
  const double rate = st.number("rate_hz");
  const std::optional<int> every = wholeNumber(1.0 / (rate * T));
  if (!every)
    st.failAs("rate_hz", fmt::format("{:.6g}", rate),
              fmt::format("the tracker is read at control instants: 1 / (rate_hz * simulation.control_period) = "
                          "{:.10g} must be a positive integer (at most {:.6g} Hz, the control rate)",
                          1.0 / (rate * T), 1.0 / T));
  spec.tracker_every = *every;
  spec.tracker.sun_exclusion = st.number("sun_exclusion_deg") * kRadPerDeg;
  if (spec.tracker.sun_exclusion > 0.0) spec.tracker.sun_N = sunDirection(st, s);

  const Section gy = sensors.sub("gyro");
  spec.gyro = gyroNoiseFromSpec(gy.number("arw_deg_per_sqrt_h"), gy.number("rrw_deg_per_h_per_sqrt_h"));
  spec.gyro_bias_sigma = gy.number("initial_bias_deg_per_h") * kRadPerDeg / 3600.0;
  const double gyro_rate = gy.number("rate_hz", 1.0 / T);
  const std::optional<int> per = wholeNumber(gyro_rate * T);
  if (!per || s.sim.substeps % *per != 0)
    gy.failAs("rate_hz", fmt::format("{:.6g}", gyro_rate),
              fmt::format("the gyro samples at RK4 step boundaries: rate_hz * simulation.control_period = {:.10g} "
                          "must be a positive integer that divides simulation.substeps = {} (raise substeps to a "
                          "multiple of it)",
                          gyro_rate * T, s.sim.substeps));
  spec.gyro_per_period = *per;

  spec.initial_sigma = est.number("initial_sigma_deg") * kRadPerDeg;
  spec.noise_scale = est.number("noise_scale");
  spec.margin_sigma = est.number("margin_sigma");
  spec.seed = static_cast<std::uint64_t>(est.integer("seed"));
  return spec;
}

}  // namespace keepout::detail
