// keepout compare SCENARIO [SCENARIO ...] --laws ftsmc,kulumani-lee,geometric-pd [--set ...] [-o DIR]
//
// Every law on every scenario, with the same plant, sampling and outputs:
// DIR/<scenario stem>/<law>/{trajectory.csv,summary.json}, DIR/comparison.csv
// and DIR/comparison.md, and with the figures tool one sheet per scenario.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <vector>

#include "commands.hpp"
#include "figures_tool.hpp"
#include "keepout/control/law.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/reports.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout::cli {

namespace {

// The evaluation time: kTimingBatches batches of kTimingBatch update() calls
// at the initial state; the median batch gives ns per call.
constexpr int kTimingBatches = 40;
constexpr int kTimingBatch = 50;

struct CompareArgs {
  std::vector<std::string> scenarios;
  std::string laws = "ftsmc,kulumani-lee,geometric-pd";
  std::vector<std::string> sets;
  std::string out_dir;
  bool no_figures = false;
};

std::vector<std::string> splitLaws(const std::string& text) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = text.find(',', from);
    std::string law = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    law.erase(0, law.find_first_not_of(' '));
    law.erase(law.find_last_not_of(' ') + 1);
    LawKind k{};
    if (!lawFromString(law, k))
      throw ScenarioError(fmt::format("--laws {}: unknown law '{}': allowed are ftsmc, ftsmc-unconstrained, ftsmc-tracking, "
                                      "kulumani-lee, geometric-pd",
                                      text, law));
    if (std::find(out.begin(), out.end(), law) != out.end())
      throw ScenarioError(fmt::format("--laws {}: '{}' is listed twice", text, law));
    out.push_back(law);
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

/// Median ns per update() call at the scenario's initial state and reference.
double evaluationNs(const Scenario& sc) {
  const std::unique_ptr<AttitudeController> ctrl = checked(makeController(sc.controller, sc.cones));
  const AttitudeReference ref = sc.referenceAt(0.0);
  double sink = 0.0;
  for (int i = 0; i < kTimingBatch; ++i) sink += ctrl->update(sc.initial, ref, 0.0).tau_B.x();  // warm-up
  std::vector<double> per_call(kTimingBatches);
  for (double& ns : per_call) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kTimingBatch; ++i) sink += ctrl->update(sc.initial, ref, 0.0).tau_B.x();
    ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / kTimingBatch;
  }
  volatile double keep = sink;  // the calls must not be optimised away
  (void)keep;
  std::nth_element(per_call.begin(), per_call.begin() + kTimingBatches / 2, per_call.end());
  return per_call[kTimingBatches / 2];
}

/// One sheet per scenario with the figures tool (`keepout plot`: python3 -m
/// keepout.plot, found by locateFiguresTool()), if it can be imported;
/// otherwise the commands that draw them.
void drawFigures(const std::vector<CompareRow>& runs, const std::vector<std::string>& stems, const std::string& dir) {
  const FiguresTool tool = locateFiguresTool();
  const bool importable =
      std::system(fmt::format("{} -c 'import keepout.plot' >/dev/null 2>&1", shellQuote(tool.python)).c_str()) == 0;
  for (const std::string& stem : stems) {
    std::string cmd = fmt::format("{} -m keepout.plot --one-sphere", shellQuote(tool.python));
    for (const CompareRow& r : runs)
      if (r.scenario == stem) (cmd += ' ') += shellQuote(r.run_dir);
    cmd += " -o " + shellQuote((std::filesystem::path(dir) / (stem + ".png")).string());
    if (!importable) {
      fmt::print("figure skipped (keepout.plot cannot be imported: install python3-matplotlib): {}\n", cmd);
      continue;
    }
    if (std::system((cmd + " >/dev/null").c_str()) != 0)
      fmt::print(stderr, "keepout: warning: the figures tool failed: {}\n", cmd);
    else
      fmt::print("wrote {}/{}.png\n", dir, stem);
  }
}

int runCompare(const CompareArgs& a) {
  const std::vector<std::string> laws = splitLaws(a.laws);
  const std::vector<Override> base = parseOverrides(a.sets);
  const std::string dir = a.out_dir.empty() ? (std::filesystem::path("out") / "compare").string() : a.out_dir;

  // Load and validate every (scenario, law) pair before anything is written.
  // rows[i] reports the run of scenarios[i].
  std::vector<Scenario> scenarios;
  std::vector<CompareRow> rows;
  std::vector<std::string> stems;
  for (const std::string& file : a.scenarios) {
    const std::string stem = std::filesystem::path(file).stem().string();
    if (std::find(stems.begin(), stems.end(), stem) != stems.end())
      throw ScenarioError(fmt::format("{}: two scenarios share the file stem '{}': their run directories would "
                                      "collide (rename one)",
                                      file, stem));
    stems.push_back(stem);
    for (const std::string& law : laws) {
      std::vector<Override> o = base;
      o.push_back({"controller.law", law});
      scenarios.push_back(loadScenario(file, o));
      requireTrajectoryFits(scenarios.back(), file);
      rows.push_back({stem, law, (std::filesystem::path(dir) / stem / law).string(), {}, 0.0});
    }
  }
  // Every output is checked before the first run (prepare creates nothing).
  OutputFiles out = OutputFiles::prepare("--out", dir, {"comparison.csv", "comparison.md"});
  std::vector<OutputFiles> run_out;
  run_out.reserve(rows.size());
  for (const CompareRow& r : rows) run_out.push_back(prepareRun("--out", r.run_dir));
  std::set<std::string> warned;
  ProgressBar bar("runs");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Scenario& sc = scenarios[i];
    CompareRow& r = rows[i];
    for (const std::string& w : sc.warnings)
      if (warned.insert(w).second) fmt::print(stderr, "keepout: warning: {}\n", w);
    bar(static_cast<long>(i), static_cast<long>(rows.size()), r.scenario + " / " + r.law);
    const SimulationResult res = simulate(sc);
    writeRun(run_out[i], sc, res);
    r.summary = res.summary;
    printWarnings({res.summary.warnings.begin() + static_cast<long>(sc.warnings.size()), res.summary.warnings.end()});
    r.eval_ns = evaluationNs(sc);
  }
  bar(static_cast<long>(rows.size()), static_cast<long>(rows.size()));
  const std::string md = compareMarkdown(rows);
  out.write("comparison.csv", compareCsv(rows));
  out.write("comparison.md", md);
  out.commit();
  fmt::print("{}", md);
  fmt::print("wrote {}/comparison.csv, {}/comparison.md and the run directories {}/<scenario>/<law>/\n", dir, dir, dir);
  if (!a.no_figures) drawFigures(rows, stems, dir);
  return 0;
}

}  // namespace

void addCompareCommand(CLI::App& app, Command& run) {
  auto a = std::make_shared<CompareArgs>();
  auto* sub = app.add_subcommand(
      "compare", "Run several laws on several scenarios; writes DIR/comparison.csv, DIR/comparison.md and a run "
                 "directory per scenario and law");
  sub->add_option("scenarios", a->scenarios, "Scenario files (TOML)")->required();
  sub->add_option("--laws", a->laws, "Comma-separated laws: ftsmc, ftsmc-unconstrained, ftsmc-tracking, kulumani-lee, geometric-pd")
      ->capture_default_str();
  sub->add_option("--set", a->sets, "Override a key in every run (repeatable); controller.law is set per run");
  sub->add_option("-o,--out", a->out_dir, "Output directory (default: out/compare)");
  sub->add_flag("--no-figures", a->no_figures, "Do not call the figures tool (python3 -m keepout.plot)");
  sub->callback([&run, a] { run = [a] { return runCompare(*a); }; });
}

}  // namespace keepout::cli
