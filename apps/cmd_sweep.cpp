// keepout sweep SCENARIO --set key=v1,v2,... [--set ...] [--runs N] [--seed S] [--threads T] [-o DIR]
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/reports.hpp"
#include "keepout/io/sweep_grid.hpp"
#include "keepout/limits.hpp"

namespace keepout::cli {

namespace {

struct SweepArgs {
  std::string scenario, out_dir;
  std::vector<std::string> sets;
  long runs = 0;
  std::uint64_t seed = 1;
  int threads = 0;
};

/// Exit 5 with one line on stderr when some runs have status error, naming
/// the first point that has one and its first detail; 0 otherwise.
int reportErrors(const std::vector<std::string>& keys, const std::vector<SweepPoint>& pts, long runs_per_point) {
  const long errors = errorCount(pts);
  if (errors == 0) return 0;
  const auto first = std::find_if(pts.begin(), pts.end(), [](const SweepPoint& p) { return p.errors > 0; });
  std::string where;
  for (std::size_t i = 0; i < keys.size(); ++i) where += fmt::format("{}{}={}", i ? ", " : "", keys[i], first->values[i]);
  fmt::print(stderr, "keepout: sweep: {} of {} runs have status error (the errors column); the first at {}: {}\n",
             errors, runs_per_point * static_cast<long>(pts.size()), where, first->first_error);
  return kExitRunErrors;
}

int runSweepCmd(const SweepArgs& a) {
  std::vector<Override> base;
  std::vector<SweepAxis> axes;
  for (const std::string& s : a.sets) {
    SweepAxis ax = parseSweepAxis(s);
    if (ax.values.size() == 1) base.push_back({ax.key, ax.values[0]});
    else axes.push_back(std::move(ax));
  }
  if (axes.empty()) throw ScenarioError("--set: give at least one key with several values, e.g. --set controller.alpha=5,10,20");
  if (a.runs < 0) throw ScenarioError(fmt::format("--runs = {}: must be >= 0", a.runs));
  // The grid's size, from the axes, before a point is loaded.
  long points = 1;
  for (const SweepAxis& ax : axes) {
    points *= static_cast<long>(ax.values.size());
    if (points > limits::kMaxSweepPoints)
      throw ScenarioError(fmt::format("--set: the grid has more than {} points (limits::kMaxSweepPoints: each holds "
                                      "its loaded scenario); give fewer values, or sweep in parts",
                                      limits::kMaxSweepPoints));
  }
  if (a.runs > limits::kMaxCampaignRuns / points)
    throw ScenarioError(fmt::format("--runs = {}: {} runs at each of {} grid points is more than {} runs "
                                    "(limits::kMaxCampaignRuns: a campaign holds its rows in memory)",
                                    a.runs, a.runs, points, limits::kMaxCampaignRuns));
  const int threads = workerThreads(a.threads, points * std::max(1L, a.runs));
  const std::vector<SweepCase> grid = loadSweepGrid(a.scenario, base, axes);
  const std::string dir = a.out_dir.empty()
                              ? (std::filesystem::path("out") / (std::filesystem::path(a.scenario).stem().string() + "_sweep")).string()
                              : a.out_dir;
  OutputFiles out = OutputFiles::prepare("--out", dir, {"sweep.csv", "sweep.md"});
  ProgressBar bar(a.runs > 0 ? "runs" : "grid points");
  const std::vector<SweepPoint> pts = runSweep(grid, a.runs, a.seed, threads, [&bar](const McProgress& p) {
    bar(p.done, p.total, fmt::format("{} violated", p.violated));
  });

  std::vector<std::string> keys;
  keys.reserve(axes.size());
  for (const SweepAxis& ax : axes) keys.push_back(ax.key);
  const std::string md = sweepMarkdown(keys, pts);
  out.write("sweep.csv", sweepCsv(keys, pts));
  out.write("sweep.md", md);
  out.commit();
  fmt::print("{}", md);
  fmt::print("wrote {}/sweep.csv, {}/sweep.md ({} per point: {})\n", dir, dir, a.runs > 0 ? "Monte Carlo runs" : "run",
             a.runs > 0 ? a.runs : 1);
  return reportErrors(keys, pts, a.runs > 0 ? a.runs : 1);
}

}  // namespace

void addSweepCommand(CLI::App& app, Command& run) {
  auto a = std::make_shared<SweepArgs>();
  auto* sub = app.add_subcommand("sweep", "Run a grid over scenario keys (--set key=v1,v2,...) in parallel; writes "
                                          "DIR/sweep.csv and DIR/sweep.md");
  sub->add_option("scenario", a->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--set", a->sets, "key=v1,v2,... (a grid axis) or key=v (a fixed override); repeatable")->required();
  sub->add_option("--runs", a->runs, "Monte Carlo runs per grid point (0: the nominal run only)")->capture_default_str();
  addSeedOption(sub, a->seed, "Campaign seed for --runs");
  sub->add_option("--threads", a->threads, "Worker threads (default: the machine's core count)");
  sub->add_option("-o,--out", a->out_dir, "Output directory (default: out/<scenario stem>_sweep)");
  sub->callback([&run, a] { run = [a] { return runSweepCmd(*a); }; });
}

}  // namespace keepout::cli
