#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "keepout/io/output.hpp"

namespace keepout {

namespace {

std::string opt(const std::optional<double>& v) { return v ? fmt::format("{}", *v) : std::string(); }

nlohmann::ordered_json statsJson(const MetricStats& s) {
  if (s.n == 0) return {{"n", 0}};
  return {{"n", s.n}, {"min", s.min}, {"p50", s.p50}, {"p95", s.p95},
          {"p99", s.p99}, {"max", s.max}, {"worst_run", s.worst_run}};
}

}  // namespace

std::string monteCarloCsv(const std::vector<McRow>& rows) {
  std::string out =
      "run,q0_w,q0_x,q0_y,q0_z,omega0_x,omega0_y,omega0_z,qd_w,qd_x,qd_y,qd_z,"
      "I_xx,I_yy,I_zz,I_xy,I_xz,I_yz,taud_amp_x,taud_amp_y,taud_amp_z,taud_phase_x,taud_phase_y,taud_phase_z,"
      "lambda,min_margin_deg,min_margin_t_s,violated,settle_time_s,reach_time_s,final_err_angle_deg,"
      "peak_torque_Nm,effort_Nms,status,detail\n";
  for (const McRow& r : rows) {
    const Mat3& I = r.inertia_B;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},", r.run, r.q0_NB.w(), r.q0_NB.x(), r.q0_NB.y(),
                       r.q0_NB.z(), r.omega0_B.x(), r.omega0_B.y(), r.omega0_B.z(), r.qd_ND.w(), r.qd_ND.x(),
                       r.qd_ND.y(), r.qd_ND.z());
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},", I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                       I(1, 2), r.dist_amplitude.x(), r.dist_amplitude.y(), r.dist_amplitude.z(), r.dist_phase.x(),
                       r.dist_phase.y(), r.dist_phase.z(), r.lambda);
    // The detail is free text (a dispersion error): keep it one CSV field.
    std::string detail = r.detail;
    std::replace(detail.begin(), detail.end(), ',', ';');
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", opt(r.min_margin_deg), opt(r.min_margin_t_s),
                       r.violated ? 1 : 0, opt(r.settle_time_s), opt(r.reach_time_s), r.final_err_angle_deg,
                       r.peak_torque_Nm, r.effort_Nms, toString(r.status), detail);
  }
  return out;
}

nlohmann::ordered_json monteCarloSummaryJson(const Scenario& nominal, std::uint64_t seed,
                                             const std::vector<McRow>& rows) {
  nlohmann::ordered_json j;
  j["scenario"] = nominal.name;
  j["law"] = toString(nominal.controller.law);
  j["seed"] = seed;
  j["runs"] = rows.size();
  j["first_run"] = rows.empty() ? 0 : rows.front().run;
  nlohmann::ordered_json counts = {{"ok", 0}, {"violated", 0}, {"not_settled", 0}, {"error", 0}};
  for (const McRow& r : rows) counts[toString(r.status)] = counts[toString(r.status)].get<long>() + 1;
  j["status_counts"] = counts;
  const auto valid = [](const McRow& r) { return r.status != McOutcome::Error; };
  const auto metric = [&](auto get) {
    return [=](const McRow& r) -> std::optional<double> { return valid(r) ? get(r) : std::nullopt; };
  };
  nlohmann::ordered_json m;
  m["min_margin_deg"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.min_margin_deg; }), true));
  m["settle_time_s"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.settle_time_s; }), false));
  m["final_err_angle_deg"] = statsJson(metricStats(
      rows, metric([](const McRow& r) { return std::optional<double>(r.final_err_angle_deg); }), false));
  m["peak_torque_Nm"] = statsJson(
      metricStats(rows, metric([](const McRow& r) { return std::optional<double>(r.peak_torque_Nm); }), false));
  m["effort_Nms"] = statsJson(
      metricStats(rows, metric([](const McRow& r) { return std::optional<double>(r.effort_Nms); }), false));
  m["reach_time_s"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.reach_time_s; }), false));
  j["metrics"] = m;
  const DispersionSpec& d = nominal.montecarlo;
  j["dispersion"] = {{"initial_attitude", toString(d.initial_attitude)},
                     {"sigma_deg", d.sigma_deg},
                     {"min_initial_margin_deg", d.min_initial_margin_deg},
                     {"tr_margin", d.tr_margin},
                     {"desired_attitude", toString(d.desired_attitude)},
                     {"omega_sigma", d.omega_sigma},
                     {"inertia_percent", d.inertia_percent},
                     {"inertia_axis_deg", d.inertia_axis_deg},
                     {"disturbance_scale", d.disturbance_scale},
                     {"disturbance_phase_deg", d.disturbance_phase_deg}};
  j["percentiles"] = "nearest rank: the value at rank ceil(p/100 n) of the n sorted values";
  return j;
}

void writeMonteCarlo(const std::string& dir, const Scenario& nominal, std::uint64_t seed,
                     const std::vector<McRow>& rows) {
  std::filesystem::create_directories(dir);
  writeFileAtomic(dir + "/runs.csv", monteCarloCsv(rows));
  writeFileAtomic(dir + "/summary.json", monteCarloSummaryJson(nominal, seed, rows).dump(2) + "\n");
}

}  // namespace keepout
