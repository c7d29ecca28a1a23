// keepout: the command-line program.
//   keepout simulate SCENARIO [-o DIR] [--set key=value ...]
//   keepout check SCENARIO [--set key=value ...]
//   keepout report RUN_DIR [RUN_DIR ...]
// Exit codes: 0 success; 2 bad input (one line on stderr, nothing written);
// 3 the run stopped because the state left the law's domain; 1 other failures.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "keepout/control/bounds.hpp"
#include "keepout/scenario/loader.hpp"
#include "keepout/scenario/output.hpp"
#include "keepout/simulation/simulator.hpp"

namespace fs = std::filesystem;
using namespace keepout;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr int kExitBadInput = 2;
constexpr int kExitDomain = 3;

std::vector<Override> parseOverrides(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parseOverride(s));
  return out;
}

void printWarnings(const std::vector<std::string>& w) {
  for (const std::string& s : w) fmt::print(stderr, "keepout: warning: {}\n", s);
}

std::string fmtOpt(const std::optional<double>& v, const char* unit, const char* fmtspec = "{:.4g}") {
  return v ? fmt::format(fmt::runtime(fmtspec), *v) + " " + unit : std::string("never");
}

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void operator()(double f) const {
    if (!enabled_) return;
    const int width = 40;
    const int n = static_cast<int>(f * width);
    fmt::print(stderr, "\r[{}{}] {:3.0f}%", std::string(n, '#'), std::string(width - n, ' '), 100.0 * f);
    if (f >= 1.0) fmt::print(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
};

void printMarginsTable(const Scenario& sc) {
  if (sc.cones.empty()) {
    fmt::print("keep-out cones: none\n");
    return;
  }
  fmt::print("{:>6} {:>10} {:>16} {:>16} {:>14} {:>14}\n", "cone", "theta_deg", "initial_deg", "desired_deg",
             "initial_m", "desired_m");
  for (int i = 0; i < sc.cones.size(); ++i) {
    fmt::print("{:>6} {:>10.4f} {:>16.6f} {:>16.6f} {:>14.6e} {:>14.6e}\n", i + 1,
               sc.cones[i].half_angle * kRadToDeg, sc.cones.angularMargin(i, sc.initial.R_BN) * kRadToDeg,
               sc.cones.angularMargin(i, sc.R_DN0) * kRadToDeg, sc.cones.margin(i, sc.initial.R_BN),
               sc.cones.margin(i, sc.R_DN0));
  }
}

void printBounds(const Scenario& sc, const PaperBounds& b) {
  fmt::print("lambda = {:.6g} 1/s ({}; smallest with ||S(0)|| <= rho(0): {:.6g} 1/s)\n", sc.ftsmc.lambda,
             sc.lambda_auto ? "auto" : "given", sc.lambda_smallest);
  if (b.has_cones) {
    fmt::print("delta = {:.6g} (smallest initial/desired margin, cos units); m (Lemma 7) = {:.6g}\n", b.delta,
               b.m_lemma7);
    fmt::print("alpha_1*(delta) = {:.6g}, alpha_2*(delta) = {:.6g} (controller alpha = {:.6g})\n", b.alpha1_star,
               b.alpha2_star, sc.ftsmc.alpha);
  } else {
    fmt::print("alpha_1*, alpha_2*: not defined without cones\n");
  }
  fmt::print("T_r bound = {:.6g} s (reaching, Thm 3(i))\n", b.T_r);
  if (b.has_cones)
    fmt::print("T_s bound = {:.6g} s (Lemma 1 with the printed rates), {:.6g} s (eq. T_s as printed); both rest "
               "on Lemma 7(i), see ERRATA E10\n",
               b.T_s_lemma1, b.T_s_printed);
}

int cmdCheck(const std::string& path, const std::vector<std::string>& sets) {
  const Scenario sc = loadScenario(path, parseOverrides(sets));
  fmt::print("scenario: {} ({})\nlaw: {}\n", sc.name, path, toString(sc.law));
  printMarginsTable(sc);
  fmt::print("Assumption 3 (pairwise disjoint cones): {}\n", sc.assumption3_holds ? "holds" : "FAILS (warning)");
  printBounds(sc, computeBounds(sc.ftsmc, sc.cones, sc.initial.R_BN, sc.R_DN0));
  fmt::print("warnings: {}\n", sc.warnings.size());
  for (const std::string& w : sc.warnings) fmt::print("  - {}\n", w);
  return 0;
}

int cmdSimulate(const std::string& path, std::string out_dir, const std::vector<std::string>& sets) {
  const Scenario sc = loadScenario(path, parseOverrides(sets));
  if (out_dir.empty()) out_dir = (fs::path("out") / fs::path(path).stem()).string();
  printWarnings(sc.warnings);
  const ProgressBar bar(isatty(STDERR_FILENO) != 0);
  SimulationOptions opt;
  opt.progress = [&bar](double f) { bar(f); };
  const SimulationResult r = simulate(sc, opt);
  writeRun(out_dir, r, sc.cones.size());
  const RunSummary& s = r.summary;
  for (std::size_t i = sc.warnings.size(); i < s.warnings.size(); ++i)
    fmt::print(stderr, "keepout: warning: {}\n", s.warnings[i]);
  fmt::print("scenario        {}\nlaw             {}\nstatus          {}\n", s.scenario, s.law, s.status);
  fmt::print("steps           {} ({:.3f} s wall)\n", s.steps, s.wall_time_s);
  if (s.min_margin_deg)
    fmt::print("min margin      {:.4f} deg at t = {:.2f} s (cone {}){}\n", *s.min_margin_deg, *s.min_margin_t_s,
               s.min_margin_cone + 1, s.violated ? "  VIOLATED" : "");
  fmt::print("settle time     {} (error angle <= {} deg)\n", fmtOpt(s.settle_time_s, "s"), sc.sim.settle_tol_deg);
  fmt::print("final error     {:.3e} deg, |e_w| = {:.3e} rad/s\n", s.final_err_angle_deg, s.final_ew_norm);
  fmt::print("peak torque     {:.4g} N*m per axis ({:.4g} N*m in norm), effort {:.4g} N*m*s\n", s.peak_torque_Nm,
             s.peak_torque_norm_Nm, s.effort_Nms);
  fmt::print("reach |S|<=1e-3 {} (bound T_r = {:.4g} s)\n", fmtOpt(s.reach_time_s, "s"), s.bounds.T_r);
  fmt::print("lambda          {:.6g} 1/s\n", s.lambda);
  fmt::print("wrote           {}/trajectory.csv, {}/summary.json\n", out_dir, out_dir);
  return s.status == "ok" ? 0 : kExitDomain;
}

int cmdReport(const std::vector<std::string>& dirs) {
  fmt::print("| {:<28} | {:<20} | {:>15} | {:>13} | {:>15} | {:>8} |\n", "scenario", "law", "min margin [deg]",
             "settle [s]", "peak torque [N*m]", "violated");
  fmt::print("|{:-<30}|{:-<22}|{:->18}|{:->15}|{:->19}|{:->10}|\n", "", "", "", "", "", "");
  for (const std::string& d : dirs) {
    std::ifstream f(fs::path(d) / "summary.json");
    if (!f) throw std::runtime_error(d + "/summary.json: cannot open file (run `keepout simulate` first)");
    const nlohmann::json j = nlohmann::json::parse(f);
    const auto num = [&](const char* k, const char* spec) {
      return j[k].is_null() ? std::string("-") : fmt::format(fmt::runtime(spec), j[k].get<double>());
    };
    fmt::print("| {:<28} | {:<20} | {:>16} | {:>13} | {:>17} | {:>8} |\n", fs::path(d).filename().string(),
               j["law"].get<std::string>(), num("min_margin_deg", "{:.3f}"), num("settle_time_s", "{:.2f}"),
               num("peak_torque_Nm", "{:.3f}"), j["violated"].get<bool>() ? "yes" : "no");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"keepout: constrained fixed-time sliding-mode attitude control on SO(3) -- simulator and tools"};
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 success, 2 bad input (one-line error, nothing written), 3 run stopped because the state\n"
      "left the law's domain (outputs written), 1 other failure. Theory: docs/theory.md; schema: docs/scenario.md.");

  std::string scenario, out_dir;
  std::vector<std::string> sets;
  auto* sim = app.add_subcommand("simulate", "Simulate a scenario; writes DIR/trajectory.csv and DIR/summary.json");
  sim->add_option("scenario", scenario, "Scenario file (TOML, see docs/scenario.md)")->required();
  sim->add_option("-o,--out", out_dir, "Output directory (default: out/<scenario file stem>)");
  sim->add_option("--set", sets, "Override a key, e.g. --set controller.alpha=5 (repeatable)")->take_all();

  auto* chk = app.add_subcommand("check", "Validate a scenario and print margins, Assumption 3, lambda and bounds");
  chk->add_option("scenario", scenario, "Scenario file (TOML)")->required();
  chk->add_option("--set", sets, "Override a key (repeatable)")->take_all();

  std::vector<std::string> dirs;
  auto* rep = app.add_subcommand("report", "Print a table of finished runs from their summary.json files");
  rep->add_option("run_dirs", dirs, "Run directories written by `keepout simulate`")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  }
  try {
    if (*sim) return cmdSimulate(scenario, out_dir, sets);
    if (*chk) return cmdCheck(scenario, sets);
    if (*rep) return cmdReport(dirs);
  } catch (const ScenarioError& e) {
    fmt::print(stderr, "keepout: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "keepout: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
