#include "keepout/campaign/montecarlo.hpp"

#include <numbers>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>

#include "keepout/simulation/simulator.hpp"
#include "workers.hpp"

namespace keepout {

namespace {

void fillInputs(McRow& row, const Problem& s) {
  row.q0_NB = so3::toQuaternion(s.initial.R_NB);
  row.omega0_B = s.initial.omega_BN_B;
  row.qd_ND = so3::toQuaternion(s.R_ND0);
  row.inertia_B = s.inertia_B;
  row.dist_amplitude = s.disturbance.kind == DisturbanceKind::Constant ? s.disturbance.vector
                       : s.disturbance.kind == DisturbanceKind::Paper  ? Vec3::Constant(0.5)
                                                                        : s.disturbance.amplitude;
  row.dist_phase = s.disturbance.kind == DisturbanceKind::Paper ? Vec3(0.0, std::numbers::pi / 2.0, 0.0) : s.disturbance.phase;
  row.lambda = s.controller.ftsmc.lambda;
}

// The run's epoch, known before its draws, so that an error row keeps it.
// The nominal epoch's UTC at the offset is the dispersed epoch's own
// (Epoch::shifted is that instant).
void fillEpoch(McRow& row, const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long k) {
  if (!nominal.sky) return;
  const double offset = epochOffset(d, seed, k);
  row.epoch_offset_s = offset;
  const Result<sky::UtcString> utc = nominal.sky->epoch().formatUtc(offset, 9);
  if (utc) row.epoch_utc = utc->text.data();
}

// The message of the exception being handled.
std::string currentMessage() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

void fillResults(McRow& row, const RunSummary& r) {
  row.min_margin_deg = r.min_margin_deg;
  row.min_margin_t_s = r.min_margin_t_s;
  if (r.min_margin_deg) {
    row.n_cones = r.n_cones;
    row.cone_min_margin_deg = r.cone_min_margin_deg;
    row.cone_min_margin_t_s = r.cone_min_margin_t_s;
  }
  row.violated = r.violated;
  row.viable_start = r.viable_start;
  row.filter_active_steps = r.filter_active_steps;
  row.filter_infeasible_steps = r.filter_infeasible_steps;
  row.max_wheel_speed_rpm = r.max_wheel_speed_rpm;
  row.wheel_torque_saturated_steps = r.wheel_torque_saturated_steps;
  row.wheel_speed_saturated_steps = r.wheel_speed_saturated_steps;
  row.settle_time_s = r.settle_time_s;
  row.reach_time_s = r.reach_time_s;
  row.final_err_angle_deg = r.final_err_angle_deg;
  row.peak_torque_Nm = r.peak_torque_Nm;
  row.effort_Nms = r.effort_Nms;
  row.chattering_Nm_per_s = r.chattering_Nm_per_s;
  row.est_err_rms_deg = r.est_err_rms_deg;
  row.est_err_max_deg = r.est_err_max_deg;
  row.tracker_blind_s = r.tracker_blind_s;
  row.detail = toString(r.status);
  row.status = outcomeOf(r);
}

}  // namespace

const char* toString(McOutcome o) {
  switch (o) {
    case McOutcome::Ok: return "ok";
    case McOutcome::Violated: return "violated";
    case McOutcome::NotSettled: return "not_settled";
    case McOutcome::Error: return "error";
  }
  return "unknown";
}

bool mcOutcomeFromString(std::string_view s, McOutcome& out) {
  for (McOutcome o : {McOutcome::Ok, McOutcome::Violated, McOutcome::NotSettled, McOutcome::Error})
    if (s == toString(o)) {
      out = o;
      return true;
    }
  return false;
}

McOutcome outcomeOf(const RunSummary& r) {
  if (r.violated || r.status == DomainStatus::InsideCone) return McOutcome::Violated;
  if (r.status != DomainStatus::Ok) return McOutcome::Error;
  if (!r.settle_time_s) return McOutcome::NotSettled;
  return McOutcome::Ok;
}

McRow monteCarloRun(const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long k,
                    const McSimulate& sim) {
  McRow row;
  row.run = k;
  row.status = McOutcome::Error;
  fillEpoch(row, nominal, d, seed, k);
  Problem s;
  try {
    s = disperse(nominal, d, seed, k);
  } catch (...) {
    row.detail = currentMessage();  // a DispersionError names the key to change
    return row;
  }
  fillInputs(row, s);
  // Whatever the simulation throws stays in this run: the row keeps its
  // drawn inputs (simulate --mc-run K replays it) and says what was thrown.
  RunSummary r;
  try {
    if (sim) {
      r = sim(s);
    } else {
      SimulationOptions opt;
      opt.keep_trajectory = false;
      r = simulate(s, opt).summary;
    }
  } catch (...) {
    row.detail = "exception in simulate: " + currentMessage();
    return row;
  }
  fillResults(row, r);
  return row;
}

std::vector<McRow> runMonteCarlo(const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long first,
                                 long last, int threads,
                                 const std::function<void(const McProgress&)>& progress, const McSimulate& sim) {
  const long n = std::max(0L, last - first);
  std::vector<McRow> rows(static_cast<std::size_t>(n));
  std::atomic<long> next{0}, done{0}, violated{0};
  const auto work = [&] {
    for (long i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      McRow& row = rows[static_cast<std::size_t>(i)];
      row = monteCarloRun(nominal, d, seed, first + i, sim);
      if (row.status == McOutcome::Violated) violated.fetch_add(1);
      done.fetch_add(1);
    }
  };
  std::function<bool()> report;
  if (progress)
    report = [&] {
      if (done.load() >= n) return false;
      progress({done.load(), n, violated.load()});
      return true;
    };
  // The caller's thread reports while the helpers compute.
  detail::runOnThreads(threads, work, report);
  if (progress) progress({n, n, violated.load()});
  return rows;
}

long errorCount(const std::vector<McRow>& rows) {
  return static_cast<long>(
      std::count_if(rows.begin(), rows.end(), [](const McRow& r) { return r.status == McOutcome::Error; }));
}

MetricStats metricStats(const std::vector<McRow>& rows, const std::function<std::optional<double>(const McRow&)>& get,
                        bool smaller_is_worse) {
  std::vector<std::pair<double, long>> v;
  for (const McRow& r : rows)
    if (const auto x = get(r)) v.emplace_back(*x, r.run);
  MetricStats s;
  s.n = static_cast<long>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());  // ties broken by run index: deterministic
  const auto rank = [&](double p) {
    const long r = static_cast<long>(std::ceil(p / 100.0 * static_cast<double>(s.n)));
    return v[static_cast<std::size_t>(std::clamp(r, 1L, s.n) - 1)].first;
  };
  s.min = v.front().first;
  s.max = v.back().first;
  s.p50 = rank(50.0);
  s.p95 = rank(95.0);
  s.p99 = rank(99.0);
  if (smaller_is_worse) {
    s.worst_run = v.front().second;
  } else {
    // the largest value; among equal largest values, the smallest run index
    const double worst = v.back().first;
    s.worst_run = std::find_if(v.begin(), v.end(), [&](const auto& e) { return e.first == worst; })->second;
  }
  return s;
}

}  // namespace keepout
