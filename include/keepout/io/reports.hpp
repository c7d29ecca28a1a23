#pragma once
// The report builders of the campaigns, shared by the CLI and Python: the
// tables and JSON of `keepout sweep`, `keepout compare` and `keepout certify`.
// CSV numbers use the shortest round-trip form; markdown cells are rounded
// for reading, with "-" where a value is undefined.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "keepout/campaign/critical_points.hpp"
#include "keepout/campaign/sweep.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout {

// ---- sweep -------------------------------------------------------------------

/// sweep.csv: one column per swept key, then the point's aggregates.
std::string sweepCsv(const std::vector<std::string>& keys, const std::vector<SweepPoint>& points);
/// sweep.md: the same as a markdown table.
std::string sweepMarkdown(const std::vector<std::string>& keys, const std::vector<SweepPoint>& points);

// ---- compare -----------------------------------------------------------------

/// One (scenario, law) run of `keepout compare`.
struct CompareRow {
  std::string scenario;  // the scenario file's stem
  std::string law;       // the law as given to --laws
  std::string run_dir;   // where its trajectory.csv and summary.json are
  RunSummary summary;
  double eval_ns = 0.0;  // median cost of one update() at the start [ns]
};

/// comparison.csv and comparison.md.
std::string compareCsv(const std::vector<CompareRow>& rows);
std::string compareMarkdown(const std::vector<CompareRow>& rows);

// ---- certify -----------------------------------------------------------------

/// The inputs a certify report states beside its points.
struct CertifyRun {
  std::string scenario;
  LawKind law = LawKind::Ftsmc;
  double alpha = 0.0;   // [-]
  double delta = 0.0;   // the delta-set's margin [cos units]
  CertifyOptions options;
};

/// The certify JSON: inputs, alpha_1*/alpha_2*(delta), the Hessian at the
/// identity and every critical point with its attitude q_NB = q(R_ND0 R_DB).
/// cones_N and R_ND0: the problem's cones (inertial) and desired attitude.
nlohmann::ordered_json certifyJson(const CertifyRun& run, const ConeSet& cones_N, const Mat3& R_ND0,
                                   const CertifyReport& rep);
/// The printed certify summary and its table of critical points.
std::string certifyText(const CertifyRun& run, const ConeSet& cones_N, const CertifyReport& rep);

}  // namespace keepout
