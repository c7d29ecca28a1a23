#pragma once
// Monte Carlo campaigns: run k of a campaign is simulate(disperse(nominal,
// dispersion, seed, k)) with no trajectory kept. Runs are distributed over threads by an
// atomic counter and stored by index, so the rows depend only on
// (scenario, seed, k), never on the thread count or scheduling.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "keepout/campaign/dispersion.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout {

/// What a campaign run came to, worst first: a cone was entered, the run
/// could not be set up or left the law's domain, it did not settle, or it did.
enum class McOutcome { Ok, Violated, NotSettled, Error };
/// runs.csv's spelling: ok | violated | not_settled | error.
const char* toString(McOutcome o);
/// The outcome spelled s; false if there is none.
bool mcOutcomeFromString(std::string_view s, McOutcome& out);

/// What a finished run came to: violated (a margin <= 0, or the law's
/// domain left inside a cone), error (the domain left otherwise),
/// not_settled, or ok. The one classification of campaigns, sweeps and
/// `compare`.
McOutcome outcomeOf(const RunSummary& r);

/// One runs.csv row: the run's initial conditions and its results.
struct McRow {
  long run = 0;
  McOutcome status = McOutcome::Ok;
  std::string detail;        // the simulator's status, or the dispersion error
  // inputs
  Quat q0_NB = Quat::Identity();     // initial attitude
  Vec3 omega0_B = Vec3::Zero();      // [rad/s]
  Quat qd_ND = Quat::Identity();     // desired attitude
  Mat3 inertia_B = Mat3::Identity(); // plant inertia [kg*m^2]
  Vec3 dist_amplitude = Vec3::Zero();  // per-axis amplitude (or constant vector) [N*m]
  Vec3 dist_phase = Vec3::Zero();      // per-axis phase [rad] (sinusoid models)
  double lambda = 0.0;               // [1/s]
  std::optional<double> epoch_offset_s;  // the run's epoch after [epoch] utc (epochOffset) [s]; none without [epoch]
  std::string epoch_utc;             // the run's epoch, ISO 8601 UTC to the ns (replays it); empty without [epoch]
  // results
  std::optional<double> min_margin_deg, min_margin_t_s;  // none without cones
  int n_cones = 0;                                        // constraints measured (0 for an error row)
  std::array<double, kMaxCones> cone_min_margin_deg{};    // each constraint's smallest margin [deg]
  std::array<double, kMaxCones> cone_min_margin_t_s{};    // ... and its time [s]
  bool violated = false;
  bool viable_start = true;          // the start lies where the braking barrier holds (docs/safety.md)
  long filter_active_steps = 0, filter_infeasible_steps = 0;
  std::optional<double> max_wheel_speed_rpm;  // [rpm]; none without wheels
  long wheel_torque_saturated_steps = 0, wheel_speed_saturated_steps = 0;
  std::optional<double> settle_time_s, reach_time_s;
  double final_err_angle_deg = 0.0, peak_torque_Nm = 0.0, effort_Nms = 0.0;
  double chattering_Nm_per_s = 0.0;  // total variation of the applied torque per second [N*m/s]
  std::optional<double> est_err_rms_deg, est_err_max_deg;  // the estimate's attitude error [deg]; none for truth
  std::optional<double> tracker_blind_s;                   // [s]; none for truth
};

/// Calls f(name, &McRow::member) for every member of McRow, in declaration
/// order: the one list of its fields. The Python package's exact transport
/// of rows between processes (a dict of numpy columns, one per field,
/// python/keepout/_bind_montecarlo.cpp) is generated from it.
template <class F>
constexpr void forEachMcRowField(F&& f) {
  f("run", &McRow::run);
  f("status", &McRow::status);
  f("detail", &McRow::detail);
  f("q0_NB", &McRow::q0_NB);
  f("omega0_B", &McRow::omega0_B);
  f("qd_ND", &McRow::qd_ND);
  f("inertia_B", &McRow::inertia_B);
  f("dist_amplitude", &McRow::dist_amplitude);
  f("dist_phase", &McRow::dist_phase);
  f("lambda", &McRow::lambda);
  f("epoch_offset_s", &McRow::epoch_offset_s);
  f("epoch_utc", &McRow::epoch_utc);
  f("min_margin_deg", &McRow::min_margin_deg);
  f("min_margin_t_s", &McRow::min_margin_t_s);
  f("n_cones", &McRow::n_cones);
  f("cone_min_margin_deg", &McRow::cone_min_margin_deg);
  f("cone_min_margin_t_s", &McRow::cone_min_margin_t_s);
  f("violated", &McRow::violated);
  f("viable_start", &McRow::viable_start);
  f("filter_active_steps", &McRow::filter_active_steps);
  f("filter_infeasible_steps", &McRow::filter_infeasible_steps);
  f("max_wheel_speed_rpm", &McRow::max_wheel_speed_rpm);
  f("wheel_torque_saturated_steps", &McRow::wheel_torque_saturated_steps);
  f("wheel_speed_saturated_steps", &McRow::wheel_speed_saturated_steps);
  f("settle_time_s", &McRow::settle_time_s);
  f("reach_time_s", &McRow::reach_time_s);
  f("final_err_angle_deg", &McRow::final_err_angle_deg);
  f("peak_torque_Nm", &McRow::peak_torque_Nm);
  f("effort_Nms", &McRow::effort_Nms);
  f("chattering_Nm_per_s", &McRow::chattering_Nm_per_s);
  f("est_err_rms_deg", &McRow::est_err_rms_deg);
  f("est_err_max_deg", &McRow::est_err_max_deg);
  f("tracker_blind_s", &McRow::tracker_blind_s);
}

namespace detail {

// McRow's member count, held by the compiler: the structured binding below
// must name every member, so a member added to McRow stops the build here,
// and the static_assert then stops it until forEachMcRowField lists it.
inline constexpr int kMcRowMembers = 33;
[[maybe_unused]] inline void mcRowMembersAreCounted(McRow& r) {
  [[maybe_unused]] auto& [m1, m2, m3, m4, m5, m6, m7, m8, m9, m10, m11, m12, m13, m14, m15, m16, m17, m18, m19, m20,
                          m21, m22, m23, m24, m25, m26, m27, m28, m29, m30, m31, m32, m33] = r;
}
constexpr int mcRowFieldCount() {
  int n = 0;
  forEachMcRowField([&n](const char*, auto) { ++n; });
  return n;
}
static_assert(mcRowFieldCount() == kMcRowMembers, "forEachMcRowField must list every member of McRow");

}  // namespace detail

/// What a campaign runs on each drawn problem: by default (an empty
/// function) simulate() without a trajectory. Tests pass one that throws, to
/// prove that a fault stays inside its run; the CLI and Python never set it.
using McSimulate = std::function<RunSummary(const Problem&)>;

/// The row of run k. Never throws: a run that cannot be drawn (disperse()'s
/// DispersionError, which names the key to change), or whose simulation
/// throws, becomes a row with status McOutcome::Error and the reason in
/// detail ("exception in simulate: ..." for the latter, with the run's drawn
/// inputs kept so that it can be replayed). The row depends only on
/// (nominal, d, seed, k), error rows included.
McRow monteCarloRun(const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long k,
                    const McSimulate& sim = {});

struct McProgress {
  long done = 0, total = 0, violated = 0;
};

/// Runs k = first .. last-1 on `threads` threads (>= 1). progress, if set, is
/// called from the calling thread about ten times a second. Never throws for
/// a run (see monteCarloRun); when the system refuses a thread, the threads
/// that started share its runs. sim: as for monteCarloRun.
std::vector<McRow> runMonteCarlo(const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long first,
                                 long last, int threads,
                                 const std::function<void(const McProgress&)>& progress = {},
                                 const McSimulate& sim = {});

/// The number of rows with status McOutcome::Error.
long errorCount(const std::vector<McRow>& rows);

/// Order statistics of one metric over the runs that have it.
struct MetricStats {
  long n = 0;
  double min = 0, p50 = 0, p95 = 0, p99 = 0, max = 0;
  long worst_run = -1;       // the run with the worst value (smallest margin, largest otherwise)
};

/// Nearest-rank percentiles (value at rank ceil(p/100 n) of the sorted values).
MetricStats metricStats(const std::vector<McRow>& rows, const std::function<std::optional<double>(const McRow&)>& get,
                        bool smaller_is_worse);

}  // namespace keepout
