#pragma once
// Run outputs: trajectory.csv and summary.json, and a campaign's runs.csv
// and summary.json, each written as one set (io/output_files.hpp).

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/io/output_files.hpp"
#include "keepout/io/scenario.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout {

/// trajectory.csv's header line (no newline) for a run with n_cones
/// keep-out cones on one sensor, named keep_out_<i>: the names of
/// trajectoryColumns(TrajectoryLayout::keepOut(n_cones)) (keepout/io/columns.hpp).
std::string trajectoryHeader(int n_cones);

/// The size trajectory.csv of the problem's run will have, estimated before
/// the run from its rows (every output_every-th control step and the last)
/// and columns, at 18 bytes per cell (the measured mean of the shortest
/// round-trip numbers; within a few percent on the demo runs) [bytes].
double trajectoryBytesEstimate(const Problem& p);
/// The mean size of one trajectory.csv cell, with its comma [bytes].
inline constexpr double kTrajectoryBytesPerCell = 18.0;

/// Above this estimate, `simulate` says how large trajectory.csv will be and
/// which output_every would bring it under this size, before it runs [bytes].
inline constexpr double kLargeOutputBytes = 100e6;

/// The smallest output_every that brings the estimate to or below bytes.
int outputEveryFor(const Problem& p, double bytes);

/// The summary.json content: the run's results (s) and the geometry and
/// settings of the problem p that ran (cones, desired attitude, periods).
nlohmann::ordered_json summaryJson(const Problem& p, const RunSummary& s);

/// The paper's bounds under their summary.json keys (null where undefined
/// without cones): delta, m_lemma7, alpha1_star, alpha2_star, T_r_bound_s,
/// T_s_bound_s, T_s_bound_printed_s.
nlohmann::ordered_json boundsJson(const PaperBounds& b);

/// trajectory.csv content of problem p's run r, cell by cell from
/// trajectoryColumns(TrajectoryLayout::of(p)). Numbers use the shortest
/// round-trip form.
std::string trajectoryCsv(const SimulationResult& r, const Problem& p);

/// The output set of one run, dir/trajectory.csv and dir/summary.json,
/// checked before the run (OutputFiles::prepare; `option` names the flag
/// in messages).
OutputFiles prepareRun(const std::string& option, const std::string& dir);
/// Writes and commits the run r of problem p into out.
void writeRun(OutputFiles& out, const Problem& p, const SimulationResult& r);
/// prepareRun("output directory", dir) and writeRun: for a run already done.
void writeRun(const std::string& dir, const Problem& p, const SimulationResult& r);

/// Throws ScenarioError (exit 2), naming source and simulation.output_every,
/// when a kept trajectory of p would exceed limits::kMaxTrajectoryRows rows.
/// Every command that keeps one calls it before the run.
void requireTrajectoryFits(const Problem& p, const std::string& source);

/// A fingerprint of the scenario as loaded: the FNV-1a 64-bit hash of its
/// name and of every setting as read, after `--set` (settingsJson(sc, "")),
/// as 16 hex digits. A campaign records it in summary.json, and
/// `simulate --mc-run K --scenario-hash H` refuses to replay a scenario
/// whose hash differs. Deterministic across platforms (the JSON text is).
std::string scenarioHash(const Scenario& sc);

/// runs.csv of a Monte Carlo campaign, rows in run order, cell by cell from
/// monteCarloColumns() (keepout/io/columns.hpp).
std::string monteCarloCsv(const std::vector<McRow>& rows);

/// The campaign's summary.json: status counts, p50/p95/p99/max and the worst
/// run of every metric, the dispersion settings. Deterministic: no wall time.
nlohmann::ordered_json monteCarloSummaryJson(const Scenario& nominal, std::uint64_t seed,
                                             const std::vector<McRow>& rows);

/// The output set of a campaign, dir/runs.csv and dir/summary.json,
/// checked before the campaign (OutputFiles::prepare).
OutputFiles prepareMonteCarlo(const std::string& option, const std::string& dir);
/// Writes and commits the campaign's two files into out.
void writeMonteCarlo(OutputFiles& out, const Scenario& nominal, std::uint64_t seed, const std::vector<McRow>& rows);
/// prepareMonteCarlo("output directory", dir) and writeMonteCarlo.
void writeMonteCarlo(const std::string& dir, const Scenario& nominal, std::uint64_t seed,
                     const std::vector<McRow>& rows);

}  // namespace keepout
