#pragma once
// The columns of the two CSV files keepout writes: trajectory.csv (one row
// per TrajectorySample) and runs.csv (one row per McRow). One table per file
// kind holds, for each column, its name, unit, a one-line description and
// how its cell is read from a row. The CSV writers (trajectoryCsv,
// monteCarloCsv) and the Python package's column arrays all walk these
// tables, so a file's header, its cells and the arrays cannot drift apart.
//
// Cells, by kind:
//   Real     a double in the shortest round-trip form (fmt "{}"), or
//            undefined (std::nullopt): an empty CSV cell, NaN in Python;
//            Column::empty_when says when;
//   Integer  a long, "{}" (int64 in Python);
//   Flag     0 or 1 (bool in Python);
//   Text     the string with every ',' written as ';', so that it stays one
//            CSV field (Python gets the string as it is).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout {

enum class CellKind { Real, Integer, Flag, Text };

template <class Row>
struct Column {
  std::string name;
  std::string unit;         // "s", "rad/s", "N*m", "deg", "-" (dimensionless); "" for Integer/Flag/Text
  std::string description;  // one line
  std::string empty_when;   // when a Real cell is undefined; "" if never
  CellKind kind = CellKind::Real;
  // The getter of the column's kind (the others stay empty).
  std::function<std::optional<double>(const Row&)> real;  // Real: nullopt = undefined
  std::function<long(const Row&)> integer;                // Integer; Flag (0 or 1)
  std::function<std::string(const Row&)> text;            // Text
};

using TrajectoryColumn = Column<TrajectorySample>;
using McColumn = Column<McRow>;

/// What trajectory.csv's columns depend on besides the rows.
struct TrajectoryLayout {
  std::vector<std::string> constraints;  // names, in cone order: margin_<name>_deg
  std::vector<std::string> labels;       // "keep_out sun", for the descriptions
  std::vector<std::string> sensors;      // names, when there are two or more: b_<name>_x/y/z
  bool filter = false;                   // `[safety] filter = "cbf"`: h_min is filled
  int n_wheels = 0;                      // reaction wheels: their speeds, torques and H_N
  bool estimator = false;                // [estimator] type = "mekf": est_err_deg, bias_est_x/y/z, est_3sigma_deg, tracker_valid
  // The moving sky (docs/sky.md): r_N_x/y/z with an orbit, axis_<name>_x/y/z
  // per constraint whose axis moves (a body's, or turning at axis_rate) and
  // half_angle_<name>_deg per one whose size changes (the Earth's). The cells
  // are the sky at the row's t, a pure function of t: what the run used.
  std::optional<sky::SkyModel> sky;      // the problem's sky; none without [epoch]
  ConeSet cones;                         // the problem's cones at t = 0
  std::array<BodyBinding, kMaxCones> bodies{};  // the problem's cone_bodies

  /// The layout of problem p's run.
  static TrajectoryLayout of(const Problem& p);
  /// n_cones keep-out cones named keep_out_<i> (i from 1) on one sensor.
  static TrajectoryLayout keepOut(int n_cones, bool filter, int n_wheels = 0);
};

/// trajectory.csv's columns, in order: margin_<name>_deg per constraint;
/// b_<name>_x/y/z per sensor after b_x/y/z (sensor 0) when there are two or
/// more; after them r_N_x/y/z with an orbit, then axis_<name>_x/y/z and
/// half_angle_<name>_deg of the moving constraints; h_min empty unless the filter ran; the estimator's four after it
/// with an estimator; with n_wheels reaction wheels,
/// wheel_speed_rpm_<i>, wheel_torque_Nm_<i> (i = 1 .. n_wheels) and H_N_x/y/z.
std::vector<TrajectoryColumn> trajectoryColumns(const TrajectoryLayout& layout);

/// runs.csv's columns, in order.
const std::vector<McColumn>& monteCarloColumns();

/// The header line (no newline): the names joined by ','.
template <class Row>
std::string csvHeader(const std::vector<Column<Row>>& cols);

/// The header line, then one line per row, each ending in '\n'.
template <class Row>
std::string csvText(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows);

extern template std::string csvHeader(const std::vector<TrajectoryColumn>&);
extern template std::string csvHeader(const std::vector<McColumn>&);
extern template std::string csvText(const std::vector<TrajectoryColumn>&, const std::vector<TrajectorySample>&);
extern template std::string csvText(const std::vector<McColumn>&, const std::vector<McRow>&);

}  // namespace keepout
