#include "keepout/io/output.hpp"

#include "keepout/simulation/checked.hpp"

#include <numbers>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "keepout/io/columns.hpp"
#include "keepout/io/loader.hpp"
#include "keepout/limits.hpp"

namespace keepout {

namespace {

template <class T>
nlohmann::ordered_json optionalJson(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string trajectoryHeader(int n_cones) { return csvHeader(trajectoryColumns(TrajectoryLayout::keepOut(n_cones, false))); }

std::string trajectoryCsv(const SimulationResult& r, const Problem& p) {
  return csvText(trajectoryColumns(TrajectoryLayout::of(p)), r.samples);
}

nlohmann::ordered_json boundsJson(const PaperBounds& b) {
  const auto coneOnly = [&](double v) { return b.has_cones ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  nlohmann::ordered_json j;
  j["delta"] = coneOnly(b.delta);
  j["m_lemma7"] = coneOnly(b.m_lemma7);
  j["alpha1_star"] = coneOnly(b.alpha1_star);
  j["alpha2_star"] = coneOnly(b.alpha2_star);
  j["T_r_bound_s"] = b.T_r;
  j["T_s_bound_s"] = coneOnly(b.T_s_lemma1);
  j["T_s_bound_printed_s"] = coneOnly(b.T_s_printed);
  return j;
}

nlohmann::ordered_json summaryJson(const Problem& p, const RunSummary& s) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["law"] = toString(s.law);
  j["steps"] = s.steps;
  j["wall_time_s"] = s.wall_time_s;
  j["status"] = toString(s.status);
  j["terminated_t_s"] = optionalJson(s.terminated_t_s);
  j["n_cones"] = s.n_cones;
  j["min_margin_deg"] = optionalJson(s.min_margin_deg);
  j["min_margin_t_s"] = optionalJson(s.min_margin_t_s);
  j["min_margin_cone"] = s.min_margin_cone >= 0 ? nlohmann::ordered_json(s.min_margin_cone + 1) : nlohmann::ordered_json(nullptr);
  j["min_margin_constraint"] =
      s.min_margin_cone >= 0 ? nlohmann::ordered_json(constraintName(p, s.min_margin_cone)) : nlohmann::ordered_json(nullptr);
  j["violated"] = s.violated;
  j["assumption3_holds"] = s.assumption3_holds;
  j["settle_time_s"] = optionalJson(s.settle_time_s);
  j["final_err_angle_deg"] = s.final_err_angle_deg;
  j["final_ew_norm"] = s.final_ew_norm;
  j["final_psi"] = s.final_psi;
  j["peak_torque_Nm"] = s.peak_torque_Nm;
  j["peak_torque_norm_Nm"] = s.peak_torque_norm_Nm;
  j["effort_Nms"] = s.effort_Nms;
  j["chattering_Nm_per_s"] = s.chattering_Nm_per_s;
  j["final_delta_hat"] = nlohmann::ordered_json::array({s.final_delta_hat.x(), s.final_delta_hat.y(), s.final_delta_hat.z()});
  j["saturated_steps"] = s.saturated_steps;
  j["viable_start"] = s.viable_start;
  j["safety_filter"] = s.filter ? "cbf" : "none";
  j["filter_active_steps"] = s.filter_active_steps;
  j["filter_infeasible_steps"] = s.filter_infeasible_steps;
  j["min_barrier"] = s.min_barrier ? nlohmann::ordered_json(*s.min_barrier * 180.0 / std::numbers::pi) : nlohmann::ordered_json(nullptr);
  j["min_barrier_unit"] = "deg";
  j["actuator"] = p.wheels ? "wheels" : "ideal";
  j["n_wheels"] = s.n_wheels;
  j["max_wheel_speed_rpm"] = optionalJson(s.max_wheel_speed_rpm);
  j["wheel_torque_saturated_steps"] = s.wheel_torque_saturated_steps;
  j["wheel_speed_saturated_steps"] = s.wheel_speed_saturated_steps;
  j["momentum_drift_Nms"] = optionalJson(s.momentum_drift_Nms);
  j["estimator"] = toString(s.estimator);
  j["est_err_rms_deg"] = optionalJson(s.est_err_rms_deg);
  j["est_err_max_deg"] = optionalJson(s.est_err_max_deg);
  j["tracker_blind_s"] = optionalJson(s.tracker_blind_s);
  j["max_estimation_margin_deg"] = optionalJson(s.max_estimation_margin_deg);
  j["reach_time_s"] = optionalJson(s.reach_time_s);
  j["reach_tol"] = kReachTol;
  j["lambda"] = s.lambda;
  j["lambda_smallest"] = s.lambda_smallest;
  j["lambda_auto"] = s.lambda_auto;
  j.update(boundsJson(s.bounds));
  j["warnings"] = s.warnings;
  const auto vec = [](const Vec3& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); };
  j["boresight"] = vec(p.cones.boresight());
  nlohmann::ordered_json sensors = nlohmann::ordered_json::array();
  for (int k = 0; k < p.cones.sensorCount(); ++k)
    sensors.push_back({{"name", sensorName(p, k)}, {"boresight", vec(p.cones.boresight(k))}});
  j["sensors"] = sensors;
  // Each constraint as its file states it (a keep-in zone's own axis and
  // half-angle, not its keep-out form), with its smallest margin of the run.
  nlohmann::ordered_json cones = nlohmann::ordered_json::array();
  const bool margins = s.min_margin_deg.has_value();
  for (int i = 0; i < p.cones.size(); ++i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    const Cone& c = p.cones[i];
    cones.push_back({{"name", constraintName(p, i)},
                     {"kind", toString(c.kind)},
                     {"sensor", sensorName(p, c.sensor)},
                     {"axis", vec(c.zoneAxis())},
                     {"half_angle_deg", c.zoneHalfAngle() * 180.0 / std::numbers::pi},
                     {"axis_rate", vec(c.axis_rate)},
                     {"min_margin_deg", margins ? nlohmann::ordered_json(s.cone_min_margin_deg[ui]) : nullptr},
                     {"min_margin_t_s", margins ? nlohmann::ordered_json(s.cone_min_margin_t_s[ui]) : nullptr}});
    // A body cone's axis, half-angle and rate above are the sky's at t = 0.
    if (p.cone_bodies[ui].bound) cones.back()["body"] = toString(p.cone_bodies[ui].body);
  }
  j["cones"] = cones;
  if (p.sky) {
    // The UTC of t = 0 and of the run's last instant (docs/sky.md).
    const double t_end = s.terminated_t_s ? *s.terminated_t_s : p.sim.duration;
    j["epoch_utc"] = std::string(checked(p.sky->epoch().formatUtc(0.0, 3)).view());
    j["end_utc"] = std::string(checked(p.sky->epoch().formatUtc(t_end, 3)).view());
    j["orbit"] = p.sky->orbit().has_value();
  }
  nlohmann::ordered_json wheels = nlohmann::ordered_json::array();
  for (int i = 0; p.wheels && i < p.wheels->size(); ++i) {
    const WheelSpec& w = p.wheels->wheel(i);
    wheels.push_back({{"axis", vec(w.axis_B)},
                      {"spin_inertia", w.spin_inertia},
                      {"max_torque_Nm", w.max_torque},
                      {"max_speed_rpm", w.max_speed * 30.0 / std::numbers::pi},
                      {"failed", w.failed}});
  }
  j["wheels"] = wheels;
  const Quat qd = so3::toQuaternion(p.R_ND0);
  j["desired_quaternion"] = {qd.w(), qd.x(), qd.y(), qd.z()};
  j["desired_omega"] = vec(p.omega_DN_D);
  j["control_period_s"] = p.sim.control_period;
  j["duration_s"] = p.sim.duration;
  j["settle_tol_deg"] = p.sim.settle_tol_deg;
  return j;
}

double trajectoryBytesEstimate(const Problem& p) {
  const double rows = static_cast<double>(p.sim.trajectoryRows());
  const double cols = static_cast<double>(trajectoryColumns(TrajectoryLayout::of(p)).size());
  return rows * cols * kTrajectoryBytesPerCell;
}

int outputEveryFor(const Problem& p, double bytes) {
  const double cols = static_cast<double>(trajectoryColumns(TrajectoryLayout::of(p)).size());
  const double rows = std::max(1.0, std::floor(bytes / (cols * kTrajectoryBytesPerCell)) - 2.0);
  Problem q = p;
  q.sim.output_every = static_cast<int>(std::max(1.0, std::ceil(static_cast<double>(p.sim.steps()) / rows)));
  while (trajectoryBytesEstimate(q) > bytes && q.sim.output_every < p.sim.steps()) ++q.sim.output_every;
  return q.sim.output_every;
}

OutputFiles prepareRun(const std::string& option, const std::string& dir) {
  return OutputFiles::prepare(option, dir, {"trajectory.csv", "summary.json"});
}

void writeRun(OutputFiles& out, const Problem& p, const SimulationResult& r) {
  out.write("trajectory.csv", trajectoryCsv(r, p));
  out.write("summary.json", summaryJson(p, r.summary).dump(2) + "\n");
  out.commit();
}

void writeRun(const std::string& dir, const Problem& p, const SimulationResult& r) {
  OutputFiles out = prepareRun("output directory", dir);
  writeRun(out, p, r);
}

void requireTrajectoryFits(const Problem& p, const std::string& source) {
  const double rows = static_cast<double>(p.sim.trajectoryRows());
  if (rows <= limits::kMaxTrajectoryRows) return;
  const double every = std::ceil(static_cast<double>(p.sim.steps()) / (limits::kMaxTrajectoryRows - 2.0));
  throw ScenarioError(fmt::format(
      "{}: simulation.output_every = {}: the run's trajectory would keep {:.3g} rows ({} control steps / "
      "output_every); at most {:.0e} are kept (docs/scenario.md, \"Limits\"): set simulation.output_every to at "
      "least {:.0f}",
      source, p.sim.output_every, rows, p.sim.steps(), limits::kMaxTrajectoryRows, every));
}

}  // namespace keepout
