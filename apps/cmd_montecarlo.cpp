// keepout montecarlo SCENARIO --runs N [--seed S] [--threads T] [-o DIR] [--set ...]
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "keepout/io/output.hpp"
#include "keepout/campaign/montecarlo.hpp"

namespace keepout::cli {

namespace {

struct McArgs {
  std::string scenario, out_dir;
  std::vector<std::string> sets;
  long runs = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  bool fail_on_violation = false;  // exit kExitViolation when a run entered a cone
};

int runMonteCarloCmd(const McArgs& a) {
  const Scenario sc = loadScenario(a.scenario, parseOverrides(a.sets));
  checkRunCount("--runs", a.runs);
  const int threads = workerThreads(a.threads, a.runs);
  const std::string dir = a.out_dir.empty()
                              ? (std::filesystem::path("out") / (std::filesystem::path(a.scenario).stem().string() + "_mc")).string()
                              : a.out_dir;
  OutputFiles out = prepareMonteCarlo("--out", dir);
  printWarnings(sc.warnings);
  std::function<void(const McProgress&)> progress;
  ProgressBar bar("runs");
  progress = [&bar](const McProgress& p) { bar(p.done, p.total, fmt::format("{} violated", p.violated)); };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<McRow> rows = runMonteCarlo(sc, sc.montecarlo, a.seed, 0, a.runs, threads, progress);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeMonteCarlo(out, sc, a.seed, rows);
  const nlohmann::ordered_json j = monteCarloSummaryJson(sc, a.seed, rows);
  const auto& c = j["status_counts"];
  fmt::print("scenario        {}\nruns            {} (seed {}, {} threads, {:.2f} s wall)\n", sc.name, a.runs, a.seed,
             threads, wall);
  fmt::print("status          ok {}, violated {}, not_settled {}, error {}\n", c["ok"].get<long>(),
             c["violated"].get<long>(), c["not_settled"].get<long>(), c["error"].get<long>());
  for (const auto& e : j["errors"])
    fmt::print("error           {} runs (the first: run {}): {}\n", e["runs"].get<long>(), e["first_run"].get<long>(),
               e["detail"].get<std::string>());
  if (const long more = j["errors_unlisted"].get<long>(); more > 0)
    fmt::print("error           {} runs more, with other details (runs.csv)\n", more);
  const auto& sf = j["safety"];
  fmt::print("viable starts   {} (violated {}, settled {}); non-viable {} (violated {}); filter {}\n",
             sf["viable_starts"].get<long>(), sf["violated_viable"].get<long>(), sf["settled_viable"].get<long>(),
             sf["nonviable_starts"].get<long>(), sf["violated_nonviable"].get<long>(),
             sf["filter"].get<std::string>());
  const auto line = [&](const char* key, const char* unit) {
    const auto& m = j["metrics"][key];
    if (m["n"].get<long>() == 0) return;
    fmt::print("{:<20} min {:.4g}  p50 {:.4g}  p95 {:.4g}  p99 {:.4g}  max {:.4g} {} (worst run {})\n", key,
               m["min"].get<double>(), m["p50"].get<double>(), m["p95"].get<double>(), m["p99"].get<double>(),
               m["max"].get<double>(), unit, m["worst_run"].get<long>());
  };
  line("min_margin_deg", "deg");
  line("settle_time_s", "s");
  line("peak_torque_Nm", "N*m");
  line("effort_Nms", "N*m*s");
  fmt::print("wrote           {}/runs.csv, {}/summary.json\n", dir, dir);
  // The replay line reproduces run K exactly: the same file, every --set,
  // the seed, and the scenario hash that simulate checks.
  std::string replay = "keepout simulate " + shellQuote(a.scenario);
  for (const std::string& s : a.sets) replay += " --set " + shellQuote(s);
  fmt::print("replay run K    {} --mc-run K --seed {} --scenario-hash {}\n", replay, a.seed, scenarioHash(sc));
  const long violated = c["violated"].get<long>(), errors = c["error"].get<long>();
  if (errors > 0)
    fmt::print(stderr, "keepout: montecarlo: {} of {} runs have status error (runs.csv detail, summary.json errors)\n",
               errors, a.runs);
  if (a.fail_on_violation && violated > 0) {
    fmt::print(stderr, "keepout: montecarlo: {} of {} runs entered a cone (--fail-on-violation)\n", violated, a.runs);
    return kExitViolation;
  }
  return errors > 0 ? kExitRunErrors : 0;
}

}  // namespace

void addMontecarloCommand(CLI::App& app, Command& run) {
  auto a = std::make_shared<McArgs>();
  auto* sub = app.add_subcommand("montecarlo", "Run a dispersed Monte Carlo campaign ([montecarlo] table, "
                                               "docs/montecarlo.md); writes DIR/runs.csv and DIR/summary.json");
  sub->add_option("scenario", a->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--runs", a->runs, "Number of runs (run indices 0..N-1)")->required();
  addSeedOption(sub, a->seed, "Campaign seed; run k depends only on (scenario, seed, k)");
  sub->add_option("--threads", a->threads, "Worker threads (default: the machine's core count; at most one per run)");
  sub->add_option("-o,--out", a->out_dir, "Output directory (default: out/<scenario stem>_mc)");
  sub->add_option("--set", a->sets, "Override a key (repeatable)");
  sub->add_flag("--fail-on-violation", a->fail_on_violation,
                "Exit with code 4 when any run entered a cone (the outputs are written first), so a CI job can gate "
                "on a campaign; 4 wins over 5 (runs with status error), which is returned with or without this flag");
  sub->callback([&run, a] { run = [a] { return runMonteCarloCmd(*a); }; });
}

}  // namespace keepout::cli
