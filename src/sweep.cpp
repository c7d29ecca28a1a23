#include "keepout/simulation/sweep.hpp"

#include <fmt/format.h>

#include <atomic>
#include <thread>

#include "keepout/simulation/montecarlo.hpp"

namespace keepout {

SweepAxis parseSweepAxis(const std::string& arg) {
  const Override o = parseOverride(arg);
  SweepAxis a{o.path, {}};
  int depth = 0;
  std::string cur;
  for (const char c : o.value) {
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      a.values.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  a.values.push_back(cur);
  for (const std::string& v : a.values)
    if (v.find_first_not_of(" \t") == std::string::npos)
      throw ScenarioError(fmt::format("--set {}: empty value in the list; write key=v1,v2,...", arg));
  return a;
}

namespace {

SweepPoint aggregate(const std::vector<std::string>& values, const std::vector<McRow>& rows) {
  SweepPoint p;
  p.values = values;
  p.runs = static_cast<long>(rows.size());
  double effort = 0.0;
  for (const McRow& r : rows) {
    if (r.status == "error") {
      ++p.errors;
      continue;
    }
    if (r.status == "violated") ++p.violations;
    if (r.status == "not_settled") ++p.not_settled;
    if (r.min_margin_deg && (!p.min_margin_deg || *r.min_margin_deg < *p.min_margin_deg)) p.min_margin_deg = r.min_margin_deg;
    if (r.settle_time_s && (!p.settle_time_s || *r.settle_time_s > *p.settle_time_s)) p.settle_time_s = r.settle_time_s;
    p.final_err_angle_deg = std::max(p.final_err_angle_deg, r.final_err_angle_deg);
    p.peak_torque_Nm = std::max(p.peak_torque_Nm, r.peak_torque_Nm);
    effort += r.effort_Nms;
  }
  const long valid = p.runs - p.errors;
  p.effort_Nms = valid > 0 ? effort / static_cast<double>(valid) : 0.0;
  return p;
}

// The nominal run as a campaign row: every dispersion off (the defaults of
// DispersionSpec are off except the start attitude and the rate noise).
McRow nominalRow(const Scenario& sc) {
  Scenario s = sc;
  s.montecarlo = DispersionSpec{};
  s.montecarlo.initial_attitude = AttitudeDispersion::Nominal;
  s.montecarlo.omega_sigma = 0.0;
  return monteCarloRun(s, 0, 0);
}

}  // namespace

std::vector<SweepPoint> runSweep(const std::string& path, const std::vector<Override>& base,
                                 const std::vector<SweepAxis>& axes, long runs, std::uint64_t seed, int threads) {
  // The grid, last axis fastest.
  std::vector<std::vector<std::string>> grid{{}};
  for (const SweepAxis& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& g : grid)
      for (const std::string& v : a.values) {
        next.push_back(g);
        next.back().push_back(v);
      }
    grid = std::move(next);
  }
  std::vector<Scenario> scenarios;
  for (const auto& g : grid) {
    std::vector<Override> o = base;
    for (std::size_t i = 0; i < axes.size(); ++i) o.push_back({axes[i].key, g[i]});
    scenarios.push_back(loadScenario(path, o));
  }
  std::vector<SweepPoint> out(grid.size());
  if (runs > 0) {
    for (std::size_t i = 0; i < grid.size(); ++i)
      out[i] = aggregate(grid[i], runMonteCarlo(scenarios[i], seed, 0, runs, threads));
    return out;
  }
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < grid.size();) out[i] = aggregate(grid[i], {nominalRow(scenarios[i])});
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return out;
}

}  // namespace keepout
