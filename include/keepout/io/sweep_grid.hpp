#pragma once
// The grid of `keepout sweep`: swept `--set` keys parsed from the command
// line, and one validated scenario per grid point, loaded before anything runs.

#include <string>
#include <vector>

#include "keepout/campaign/sweep.hpp"
#include "keepout/io/loader.hpp"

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

/// Every grid point of the axes (last axis fastest), each the scenario at
/// path with the base overrides, then the point's values. A bad value throws
/// ScenarioError before anything runs.
std::vector<SweepCase> loadSweepGrid(const std::string& path, const std::vector<Override>& base,
                                     const std::vector<SweepAxis>& axes);

}  // namespace keepout
