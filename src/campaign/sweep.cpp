#include "keepout/campaign/sweep.hpp"

#include <atomic>
#include <thread>

#include "keepout/campaign/montecarlo.hpp"
#include "workers.hpp"

namespace keepout {

namespace {

SweepPoint aggregate(const std::vector<std::string>& values, const std::vector<McRow>& rows) {
  SweepPoint p;
  p.values = values;
  p.runs = static_cast<long>(rows.size());
  double effort = 0.0;
  for (const McRow& r : rows) {
    if (r.status == McOutcome::Error) {
      if (p.errors++ == 0) p.first_error = r.detail;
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
McRow nominalRow(const Problem& p, const McSimulate& sim) {
  DispersionSpec none;
  none.initial_attitude = AttitudeDispersion::Nominal;
  none.omega_sigma = 0.0;
  return monteCarloRun(p, none, 0, 0, sim);
}

}  // namespace

std::vector<SweepPoint> runSweep(const std::vector<SweepCase>& cases, long runs, std::uint64_t seed, int threads,
                                 const std::function<void(const McProgress&)>& progress, const McSimulate& sim) {
  std::vector<SweepPoint> out(cases.size());
  const long n_cases = static_cast<long>(cases.size());
  if (runs > 0) {
    long violated = 0;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const long before = static_cast<long>(i) * runs;
      std::function<void(const McProgress&)> each;
      if (progress)
        each = [&](const McProgress& p) { progress({before + p.done, n_cases * runs, violated + p.violated}); };
      out[i] = aggregate(cases[i].values,
                         runMonteCarlo(cases[i].problem, cases[i].dispersion, seed, 0, runs, threads, each, sim));
      violated += out[i].violations;
    }
    if (progress) progress({n_cases * runs, n_cases * runs, violated});
    return out;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<long> done{0}, violated{0};
  const std::thread::id caller = std::this_thread::get_id();
  const auto work = [&] {
    const bool report = progress && std::this_thread::get_id() == caller;  // the caller's thread reports as it goes
    for (std::size_t i = next.fetch_add(1); i < cases.size(); i = next.fetch_add(1)) {
      out[i] = aggregate(cases[i].values, {nominalRow(cases[i].problem, sim)});
      violated.fetch_add(out[i].violations);
      done.fetch_add(1);
      if (report) progress({done.load(), n_cases, violated.load()});
    }
  };
  detail::runOnThreads(threads, work);
  if (progress) progress({n_cases, n_cases, violated.load()});
  return out;
}

long errorCount(const std::vector<SweepPoint>& points) {
  long n = 0;
  for (const SweepPoint& p : points) n += p.errors;
  return n;
}

}  // namespace keepout
