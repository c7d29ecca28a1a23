#pragma once
// Gain sweeps over values: each grid point is a validated problem with its
// dispersion settings, run nominally or as a small Monte Carlo campaign, all
// in parallel. Building the grid from a scenario file and `--set` lists is
// the io layer's job (io/sweep_grid.hpp).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "keepout/campaign/dispersion.hpp"
#include "keepout/campaign/montecarlo.hpp"

namespace keepout {

/// One grid point to run: its swept values (for the report) and its problem.
struct SweepCase {
  std::vector<std::string> values;  // one per swept key, in axis order, as given
  Problem problem;
  DispersionSpec dispersion;        // used when runs > 0
};

struct SweepPoint {
  std::vector<std::string> values;       // one per axis, in axis order
  long runs = 0;                         // simulations at this point
  long violations = 0, not_settled = 0, errors = 0;
  std::string first_error;               // the detail of the first error run, in run order ("" without)
  std::optional<double> min_margin_deg;  // worst (smallest) over the runs [deg]
  std::optional<double> settle_time_s;   // worst (largest) over the settled runs [s]
  double final_err_angle_deg = 0.0;      // largest over the runs [deg]
  double peak_torque_Nm = 0.0;           // largest over the runs [N*m]
  double effort_Nms = 0.0;               // mean over the runs [N*m*s]
};

/// Runs each case: runs == 0 -> its nominal problem once (every dispersion
/// off); runs > 0 -> runs 0..runs-1 of its Monte Carlo campaign with `seed`.
/// The points come back in case order, whatever the thread count.
/// progress, if set, is called from the calling thread with the simulations
/// done so far (over every point) and the violations among them. A run that
/// throws is an error of its point (monteCarloRun); the others go on.
/// sim: as for monteCarloRun.
std::vector<SweepPoint> runSweep(const std::vector<SweepCase>& cases, long runs, std::uint64_t seed, int threads,
                                 const std::function<void(const McProgress&)>& progress = {},
                                 const McSimulate& sim = {});

/// The runs with status error over the points.
long errorCount(const std::vector<SweepPoint>& points);

}  // namespace keepout
