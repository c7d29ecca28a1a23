#pragma once
// Run outputs: trajectory.csv and summary.json, written atomically
// (temporary file in the same directory, then rename).

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "keepout/simulation/simulator.hpp"

namespace keepout {

/// The CSV header columns, in order, for a run with n_cones cones.
std::string trajectoryHeader(int n_cones);

/// Writes text to path atomically. Throws std::runtime_error on I/O failure.
void writeFileAtomic(const std::string& path, const std::string& text);

/// The summary as JSON (the summary.json content).
nlohmann::ordered_json summaryJson(const RunSummary& s);

/// trajectory.csv content. Numbers use the shortest round-trip form.
std::string trajectoryCsv(const SimulationResult& r, int n_cones);

/// Creates dir (and parents) and writes dir/trajectory.csv and dir/summary.json.
void writeRun(const std::string& dir, const SimulationResult& r, int n_cones);

}  // namespace keepout
