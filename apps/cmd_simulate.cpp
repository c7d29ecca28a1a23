// keepout simulate SCENARIO [-o DIR] [--set key=value ...]
#include <unistd.h>

#include <filesystem>
#include <fmt/format.h>
#include <memory>

#include "commands.hpp"
#include "keepout/io/output.hpp"
#include "keepout/campaign/dispersion.hpp"
#include "keepout/simulation/simulator.hpp"

namespace keepout::cli {

namespace {

struct SimulateArgs {
  std::string scenario, out_dir;
  std::vector<std::string> sets;
  long mc_run = -1;          // replay Monte Carlo run K (with --seed)
  std::string scenario_hash; // with --mc-run: the campaign's scenario hash, checked
  std::uint64_t seed = 1;
};

std::string fmtOpt(const std::optional<double>& v, const char* unit) {
  return v ? fmt::format("{:.4g} {}", *v, unit) : std::string("never");
}

// A 40-column bar on stderr, redrawn in place.
void printSummary(const RunSummary& s, const Problem& sc, const std::string& out_dir) {
  fmt::print("scenario        {}\nlaw             {}\nstatus          {}\n", s.scenario, toString(s.law),
             toString(s.status));
  fmt::print("steps           {} ({:.3f} s wall)\n", s.steps, s.wall_time_s);
  if (s.min_margin_deg)
    fmt::print("min margin      {:.4f} deg at t = {:.2f} s (cone {}){}\n", *s.min_margin_deg, *s.min_margin_t_s,
               s.min_margin_cone + 1, s.violated ? "  VIOLATED" : "");
  fmt::print("settle time     {} (error angle <= {} deg)\n", fmtOpt(s.settle_time_s, "s"), sc.sim.settle_tol_deg);
  fmt::print("final error     {:.3e} deg, |e_w| = {:.3e} rad/s\n", s.final_err_angle_deg, s.final_ew_norm);
  fmt::print("peak torque     {:.4g} N*m per axis ({:.4g} N*m in norm), effort {:.4g} N*m*s\n", s.peak_torque_Nm,
             s.peak_torque_norm_Nm, s.effort_Nms);
  fmt::print("chattering      {:.4g} N*m/s (total variation of the applied torque per second)\n",
             s.chattering_Nm_per_s);
  if (sc.controller.law == LawKind::KulumaniLee)
    fmt::print("final estimate  delta_hat = [{:.6g}, {:.6g}, {:.6g}] N*m{}\n", s.final_delta_hat.x(),
               s.final_delta_hat.y(), s.final_delta_hat.z(), sc.controller.kulumani_lee.adaptive ? "" : " (not fed back)");
  fmt::print("reach |S|<=1e-3 {} (bound T_r = {:.4g} s)\n", fmtOpt(s.reach_time_s, "s"), s.bounds.T_r);
  fmt::print("lambda          {:.6g} 1/s\n", s.lambda);
  fmt::print("wrote           {}/trajectory.csv, {}/summary.json\n", out_dir, out_dir);
}

int runSimulate(const SimulateArgs& a) {
  const Scenario nominal = loadScenario(a.scenario, parseOverrides(a.sets));
  if (!a.scenario_hash.empty()) {
    if (a.mc_run < 0) throw ScenarioError("--scenario-hash: only with --mc-run K (it checks a campaign's replay)");
    const std::string h = scenarioHash(nominal);
    if (h != a.scenario_hash)
      throw ScenarioError(fmt::format(
          "{}: --scenario-hash = {}: this file with these --set overrides has hash {}, so it is not the campaign's "
          "scenario; replay with the campaign's file and the same --set options (its summary.json has "
          "scenario_hash)",
          a.scenario, a.scenario_hash, h));
  }
  const Problem sc =
      a.mc_run >= 0 ? disperse(nominal, nominal.montecarlo, a.seed, a.mc_run) : static_cast<const Problem&>(nominal);
  const std::string out_dir =
      a.out_dir.empty() ? (std::filesystem::path("out") / std::filesystem::path(a.scenario).stem()).string() : a.out_dir;
  requireTrajectoryFits(sc, a.scenario);
  OutputFiles out = prepareRun("--out", out_dir);
  printWarnings(sc.warnings);
  const double bytes = trajectoryBytesEstimate(sc);
  if (bytes > kLargeOutputBytes)
    fmt::print(stderr,
               "keepout: note: {}/trajectory.csv will be about {:.0f} MB ({} control steps, output_every = {}); "
               "simulation.output_every = {} would write about {:.0f} MB\n",
               out_dir, bytes / 1e6, sc.sim.steps(), sc.sim.output_every, outputEveryFor(sc, kLargeOutputBytes / 10.0),
               kLargeOutputBytes / 10.0 / 1e6);
  SimulationOptions opt;
  ProgressBar bar("steps");
  const long steps = sc.sim.steps();
  opt.progress = [&bar, steps](double f) { bar(std::lround(f * static_cast<double>(steps)), steps); };
  const SimulationResult r = simulate(sc, opt);
  writeRun(out, sc, r);
  const RunSummary& s = r.summary;
  printWarnings({s.warnings.begin() + static_cast<long>(sc.warnings.size()), s.warnings.end()});
  printSummary(s, sc, out_dir);
  return s.status == DomainStatus::Ok ? 0 : kExitDomain;
}

}  // namespace

void addSimulateCommand(CLI::App& app, Command& run) {
  auto args = std::make_shared<SimulateArgs>();
  auto* sub = app.add_subcommand("simulate", "Simulate a scenario; writes DIR/trajectory.csv and DIR/summary.json");
  sub->add_option("scenario", args->scenario, "Scenario file (TOML, see docs/scenario.md)")->required();
  sub->add_option("-o,--out", args->out_dir, "Output directory (default: out/<scenario file stem>)");
  sub->add_option("--set", args->sets, "Override a key, e.g. --set controller.alpha=5 (repeatable)");
  sub->add_option("--mc-run", args->mc_run, "Replay run K (>= 0) of `keepout montecarlo` exactly, with its trajectory")
      ->check(CLI::Validator(
          [](const std::string& k) { return !k.empty() && k[0] == '-' ? k + ": must be >= 0 (a run index)" : std::string(); },
          "K >= 0"));
  addSeedOption(sub, args->seed, "The campaign seed for --mc-run");
  sub->add_option("--scenario-hash", args->scenario_hash,
                  "With --mc-run: refuse (exit 2) unless the scenario, after --set, is the campaign's (its "
                  "summary.json scenario_hash)");
  sub->callback([&run, args] { run = [args] { return runSimulate(*args); }; });
}

}  // namespace keepout::cli
