// keepout report RUN_DIR [RUN_DIR ...]: the demo's table from summary.json files.
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace keepout::cli {

namespace {

int runReport(const std::vector<std::string>& dirs) {
  fmt::print("| {:<28} | {:<20} | {:>16} | {:>13} | {:>17} | {:>8} |\n", "scenario", "law", "min margin [deg]",
             "settle [s]", "peak torque [N*m]", "violated");
  fmt::print("|{:-<30}|{:-<22}|{:->18}|{:->15}|{:->19}|{:->10}|\n", "", "", "", "", "", "");
  for (const std::string& d : dirs) {
    const std::filesystem::path file = std::filesystem::path(d) / "summary.json";
    std::ifstream f(file);
    if (!f) throw std::runtime_error(file.string() + ": cannot open file (run `keepout simulate` first)");
    const nlohmann::json j = nlohmann::json::parse(f);
    const auto num = [&](const char* k, const char* spec) {
      return j[k].is_null() ? std::string("-") : fmt::format(fmt::runtime(spec), j[k].get<double>());
    };
    fmt::print("| {:<28} | {:<20} | {:>16} | {:>13} | {:>17} | {:>8} |\n",
               std::filesystem::path(d).filename().string(), j["law"].get<std::string>(),
               num("min_margin_deg", "{:.3f}"), num("settle_time_s", "{:.2f}"), num("peak_torque_Nm", "{:.3f}"),
               j["violated"].get<bool>() ? "yes" : "no");
  }
  return 0;
}

}  // namespace

void addReportCommand(CLI::App& app, Command& run) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto* sub = app.add_subcommand("report", "Print a table of finished runs from their summary.json files");
  sub->add_option("run_dirs", *dirs, "Run directories written by `keepout simulate`")->required();
  sub->callback([&run, dirs] { run = [dirs] { return runReport(*dirs); }; });
}

}  // namespace keepout::cli
