#include <numbers>
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <utility>

#include "keepout/limits.hpp"
#include "keepout/io/columns.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/schema.hpp"

namespace keepout {

namespace {

nlohmann::ordered_json statsJson(const MetricStats& s) {
  if (s.n == 0) return {{"n", 0}};
  return {{"n", s.n}, {"min", s.min}, {"p50", s.p50}, {"p95", s.p95},
          {"p99", s.p99}, {"max", s.max}, {"worst_run", s.worst_run}};
}

// The reasons of the error runs: one entry per distinct detail, in order of
// its first run, with the count of its runs (limits::kMaxSummaryErrorDetails).
void addErrors(nlohmann::ordered_json& j, const std::vector<McRow>& rows) {
  std::vector<std::pair<const McRow*, long>> seen;  // first row of each detail, and its runs
  long unlisted = 0;
  for (const McRow& r : rows) {
    if (r.status != McOutcome::Error) continue;
    const auto it = std::find_if(seen.begin(), seen.end(), [&](const auto& e) { return e.first->detail == r.detail; });
    if (it != seen.end()) ++it->second;
    else if (seen.size() < limits::kMaxSummaryErrorDetails) seen.emplace_back(&r, 1);
    else ++unlisted;
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& [row, n] : seen) list.push_back({{"detail", row->detail}, {"runs", n}, {"first_run", row->run}});
  j["errors"] = list;
  j["errors_unlisted"] = unlisted;
}

}  // namespace

std::string scenarioHash(const Scenario& sc) {
  const std::string text = sc.name + '\n' + settingsJson(sc, "").dump();
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, 64-bit offset basis and prime
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

std::string monteCarloCsv(const std::vector<McRow>& rows) { return csvText(monteCarloColumns(), rows); }

nlohmann::ordered_json monteCarloSummaryJson(const Scenario& nominal, std::uint64_t seed,
                                             const std::vector<McRow>& rows) {
  nlohmann::ordered_json j;
  j["scenario"] = nominal.name;
  j["law"] = toString(nominal.controller.law);
  j["seed"] = seed;
  j["scenario_hash"] = scenarioHash(nominal);
  j["runs"] = rows.size();
  j["first_run"] = rows.empty() ? 0 : rows.front().run;
  nlohmann::ordered_json counts = {{"ok", 0}, {"violated", 0}, {"not_settled", 0}, {"error", 0}};
  for (const McRow& r : rows) counts[toString(r.status)] = counts[toString(r.status)].get<long>() + 1;
  j["status_counts"] = counts;
  addErrors(j, rows);
  // Violations split by the start's viability (docs/safety.md): a start no
  // bounded torque can save is counted, not charged to the filter.
  long viable = 0, violated_viable = 0, nonviable = 0, violated_nonviable = 0, settled_viable = 0;
  long active_runs = 0, infeasible_runs = 0;
  for (const McRow& r : rows) {
    if (r.status == McOutcome::Error) continue;
    const bool v = r.status == McOutcome::Violated;
    if (r.viable_start) {
      ++viable;
      violated_viable += v;
      settled_viable += r.status == McOutcome::Ok;
    } else {
      ++nonviable;
      violated_nonviable += v;
    }
    active_runs += r.filter_active_steps > 0;
    infeasible_runs += r.filter_infeasible_steps > 0;
  }
  j["safety"] = {{"filter", nominal.safety.enabled ? "cbf" : "none"},
                 {"buffer_deg", nominal.safety.buffer_rad * 180.0 / std::numbers::pi},
                 {"viable_starts", viable},
                 {"violated_viable", violated_viable},
                 {"settled_viable", settled_viable},
                 {"nonviable_starts", nonviable},
                 {"violated_nonviable", violated_nonviable},
                 {"runs_filter_active", active_runs},
                 {"runs_filter_infeasible", infeasible_runs}};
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
  m["chattering_Nm_per_s"] = statsJson(metricStats(
      rows, metric([](const McRow& r) { return std::optional<double>(r.chattering_Nm_per_s); }), false));
  if (nominal.sensing.estimated()) {
    m["est_err_rms_deg"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.est_err_rms_deg; }), false));
    m["est_err_max_deg"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.est_err_max_deg; }), false));
    m["tracker_blind_s"] = statsJson(metricStats(rows, metric([](const McRow& r) { return r.tracker_blind_s; }), false));
  }
  j["metrics"] = m;
  // Per constraint: which one binds the campaign. The same stats as
  // metrics.min_margin_deg, over each constraint's own smallest margin.
  nlohmann::ordered_json cones = nlohmann::ordered_json::array();
  for (int i = 0; i < nominal.cones.size(); ++i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    const auto margin = [ui](const McRow& r) {
      return r.n_cones > static_cast<int>(ui) ? std::optional(r.cone_min_margin_deg[ui]) : std::nullopt;
    };
    long violated_runs = 0;
    for (const McRow& r : rows) {
      const std::optional<double> mr = margin(r);
      violated_runs += valid(r) && mr && *mr <= 0.0;
    }
    cones.push_back({{"name", constraintName(nominal, i)},
                     {"kind", toString(nominal.cones[i].kind)},
                     {"sensor", sensorName(nominal, nominal.cones[i].sensor)},
                     {"violated_runs", violated_runs},
                     {"min_margin_deg", statsJson(metricStats(rows, metric(margin), true))}});
  }
  j["cones"] = cones;
  j["dispersion"] = settingsJson(nominal, "montecarlo");  // every [montecarlo] key, as the loader read it
  j["percentiles"] = "nearest rank: the value at rank ceil(p/100 n) of the n sorted values";
  return j;
}

OutputFiles prepareMonteCarlo(const std::string& option, const std::string& dir) {
  return OutputFiles::prepare(option, dir, {"runs.csv", "summary.json"});
}

void writeMonteCarlo(OutputFiles& out, const Scenario& nominal, std::uint64_t seed, const std::vector<McRow>& rows) {
  out.write("runs.csv", monteCarloCsv(rows));
  out.write("summary.json", monteCarloSummaryJson(nominal, seed, rows).dump(2) + "\n");
  out.commit();
}

void writeMonteCarlo(const std::string& dir, const Scenario& nominal, std::uint64_t seed,
                     const std::vector<McRow>& rows) {
  OutputFiles out = prepareMonteCarlo("output directory", dir);
  writeMonteCarlo(out, nominal, seed, rows);
}

}  // namespace keepout
