#pragma once
// Private to src/io: the cells of the CSV files keepout reads (a run's
// trajectory.csv for export, a reference profile). Plain comma-separated
// values, no quoting: every cell is a number or a column name.

#include <optional>
#include <string_view>
#include <vector>

namespace keepout::detail {

/// The cells of one line, split at each comma, blanks around each cell
/// removed. Domain: a line without its newline.
std::vector<std::string_view> splitCsvLine(std::string_view line);

/// The cell as a finite double, the whole cell read (std::from_chars, so no
/// locale); nullopt for anything else, "nan" and "inf" included.
std::optional<double> csvNumber(std::string_view cell);

}  // namespace keepout::detail
