#pragma once
// Gain sweeps: a grid over one or more scenario keys, each grid point run
// nominally or as a small Monte Carlo campaign, all in parallel.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "keepout/scenario/loader.hpp"

namespace keepout {

/// One swept key: "controller.alpha=5,10,20" -> {"controller.alpha", {"5","10","20"}}.
/// Values are split at commas outside brackets, so arrays sweep too:
/// "initial.omega=[0,0,0],[0.1,0,0]".
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Throws ScenarioError for a malformed "key=v1,v2,..." (no '=', empty value).
SweepAxis parseSweepAxis(const std::string& arg);

struct SweepPoint {
  std::vector<std::string> values;       // one per axis, in axis order
  long runs = 0;                         // simulations at this point
  long violations = 0, not_settled = 0, errors = 0;
  std::optional<double> min_margin_deg;  // worst (smallest) over the runs [deg]
  std::optional<double> settle_time_s;   // worst (largest) over the settled runs [s]
  double final_err_angle_deg = 0.0;      // largest over the runs [deg]
  double peak_torque_Nm = 0.0;           // largest over the runs [N*m]
  double effort_Nms = 0.0;               // mean over the runs [N*m*s]
};

/// Loads every grid scenario first (a bad value throws ScenarioError before
/// anything runs), then runs each point: runs == 0 -> the nominal scenario
/// once; runs > 0 -> runs 0..runs-1 of its Monte Carlo campaign with `seed`.
std::vector<SweepPoint> runSweep(const std::string& path, const std::vector<Override>& base,
                                 const std::vector<SweepAxis>& axes, long runs, std::uint64_t seed, int threads);

}  // namespace keepout
