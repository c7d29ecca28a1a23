// keepout report DIR [DIR ...]: the demo's table from the summary.json of
// finished runs (`keepout simulate`) and campaigns (`keepout montecarlo`).
#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace keepout::cli {

namespace {

using Row = std::vector<std::string>;

// A number of a summary, or "-" where it is null or absent.
std::string num(const nlohmann::json& j, const char* spec) {
  return j.is_number() ? fmt::format(fmt::runtime(spec), j.get<double>()) : std::string("-");
}

// One table row of the directory d. A campaign (its summary has
// status_counts) reports the smallest margin and the largest peak torque
// over its runs, the median settle time, and how many runs were violated.
Row reportRow(const std::string& d) {
  const std::filesystem::path file = std::filesystem::path(d) / "summary.json";
  std::ifstream f(file);
  if (!f)
    throw ScenarioError(file.string() +
                        ": cannot open file (a run directory of `keepout simulate` or `keepout montecarlo`)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
    const std::string run = std::filesystem::path(d).filename().string();
    const std::string scenario = j.at("scenario").get<std::string>(), law = j.at("law").get<std::string>();
    if (j.contains("status_counts")) {
      const nlohmann::json& m = j.at("metrics");
      const long violated = j.at("status_counts").at("violated").get<long>(), runs = j.at("runs").get<long>();
      return {run, scenario, law, num(m.at("min_margin_deg").value("min", nlohmann::json()), "{:.3f}"),
              "p50 " + num(m.at("settle_time_s").value("p50", nlohmann::json()), "{:.2f}"),
              num(m.at("peak_torque_Nm").value("max", nlohmann::json()), "{:.3f}"),
              fmt::format("{} of {} runs", violated, runs)};
    }
    return {run, scenario, law, num(j.at("min_margin_deg"), "{:.3f}"), num(j.at("settle_time_s"), "{:.2f}"),
            num(j.at("peak_torque_Nm"), "{:.3f}"), j.at("violated").get<bool>() ? "yes" : "no"};
  } catch (const nlohmann::json::exception& e) {
    throw ScenarioError(fmt::format("{}: not a keepout summary.json ({})", file.string(), e.what()));
  }
}

int runReport(const std::vector<std::string>& dirs) {
  const Row header = {"run", "scenario", "law", "min margin [deg]", "settle [s]", "peak torque [N*m]", "violated"};
  std::vector<Row> rows;
  rows.reserve(dirs.size());
  for (const std::string& d : dirs) rows.push_back(reportRow(d));  // every file read before anything is printed
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const Row& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  // Text columns (run, scenario, law) left-aligned, numbers right-aligned.
  const auto line = [&](const Row& r) {
    std::string out = "|";
    for (std::size_t c = 0; c < r.size(); ++c)
      out += c < 3 ? fmt::format(" {:<{}} |", r[c], width[c]) : fmt::format(" {:>{}} |", r[c], width[c]);
    fmt::print("{}\n", out);
  };
  line(header);
  std::string rule = "|";
  for (const std::size_t w : width) rule += std::string(w + 2, '-') + "|";
  fmt::print("{}\n", rule);
  for (const Row& r : rows) line(r);
  return 0;
}

}  // namespace

void addReportCommand(CLI::App& app, Command& run) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto* sub = app.add_subcommand("report", "Print a table of finished runs and campaigns from their summary.json files");
  sub->add_option("run_dirs", *dirs, "Directories written by `keepout simulate` or `keepout montecarlo`")->required();
  sub->callback([&run, dirs] { run = [dirs] { return runReport(*dirs); }; });
}

}  // namespace keepout::cli
