#include "keepout/campaign/sweep.hpp"

#include <atomic>
#include <thread>

#include "keepout/campaign/montecarlo.hpp"

namespace keepout {

namespace {

SweepPoint aggregate(const std::vector<std::string>& values, const std::vector<McRow>& rows) {
  SweepPoint p;
  p.values = values;
  p.runs = static_cast<long>(rows.size());
  double effort = 0.0;
  for (const McRow& r : rows) {
    if (r.status == McOutcome::Error) {
      ++p.errors;
      continue;
    }
    if (r.status == McOutcome::Violated) ++p.violations;
    if (r.status == McOutcome::NotSettled) ++p.not_settled;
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
McRow nominalRow(const Problem& p) {
  DispersionSpec none;
  none.initial_attitude = AttitudeDispersion::Nominal;
  none.omega_sigma = 0.0;
  return monteCarloRun(p, none, 0, 0);
}

}  // namespace

std::vector<SweepPoint> runSweep(const std::vector<SweepCase>& cases, long runs, std::uint64_t seed, int threads) {
  std::vector<SweepPoint> out(cases.size());
  if (runs > 0) {
    for (std::size_t i = 0; i < cases.size(); ++i)
      out[i] = aggregate(cases[i].values,
                         runMonteCarlo(cases[i].problem, cases[i].dispersion, seed, 0, runs, threads));
    return out;
  }
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < cases.size();)
      out[i] = aggregate(cases[i].values, {nominalRow(cases[i].problem)});
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  return out;
}

}  // namespace keepout
