// keepout certify SCENARIO [--starts N] [--seed S] [--delta D | --clearance-deg X] [-o FILE.json]
#include <numbers>
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/campaign/critical_points.hpp"
#include "keepout/io/output.hpp"
#include "keepout/io/reports.hpp"

namespace keepout::cli {

namespace {

struct CertifyArgs {
  std::string scenario, out;
  std::vector<std::string> sets;
  CertifyOptions opt;
  double delta = 0.0;          // cos units; 0 = from the scenario's margins
  double clearance_deg = 0.0;  // alternative: delta = min_i cos(theta_i) - cos(theta_i + clearance)
};

double chooseDelta(const CertifyArgs& a, const Scenario& sc) {
  // NaN fails every comparison, so each range is written as what it must satisfy.
  if (!(a.delta >= 0.0 && a.delta < 2.0))
    throw ScenarioError(fmt::format("--delta = {}: must be in (0, 2) (cos units: a difference of two cosines)", a.delta));
  if (!(a.clearance_deg >= 0.0 && a.clearance_deg < 180.0))
    throw ScenarioError(fmt::format("--clearance-deg = {}: must be in (0, 180) deg", a.clearance_deg));
  if (a.delta > 0.0 && a.clearance_deg > 0.0) throw ScenarioError("--delta and --clearance-deg: give one of them");
  if (a.delta > 0.0) return a.delta;
  if (a.clearance_deg > 0.0) {
    double d = INFINITY;
    for (int i = 0; i < sc.cones.size(); ++i) {
      const double widened = sc.cones[i].half_angle + a.clearance_deg * std::numbers::pi / 180.0;  // [rad]
      if (!(widened < std::numbers::pi))
        throw ScenarioError(fmt::format("--clearance-deg = {}: cone {} ({:.6g} deg) widened by it reaches 180 deg; "
                                        "give less than {:.6g} deg",
                                        a.clearance_deg, i, sc.cones[i].half_angle * 180.0 / std::numbers::pi,
                                        180.0 - sc.cones[i].half_angle * 180.0 / std::numbers::pi));
      d = std::min(d, sc.cones[i].cos_half - std::cos(widened));
    }
    return d;
  }
  return computeBounds(sc.controller.ftsmc, sc.cones, sc.initial.R_NB, sc.R_ND0).delta;
}

int runCertify(const CertifyArgs& a) {
  const Scenario sc = loadScenario(a.scenario, parseOverrides(a.sets));
  if (a.opt.starts < 1) throw ScenarioError(fmt::format("--starts = {}: must be >= 1", a.opt.starts));
  if (sc.cones.empty()) throw ScenarioError(a.scenario + ": keep_out: certify needs at least one cone");
  const std::filesystem::path out_path(a.out);
  std::optional<OutputFiles> out;
  if (!a.out.empty())
    out.emplace(OutputFiles::prepare("--out", out_path.parent_path().string(), {out_path.filename().string()}));
  const double delta = chooseDelta(a, sc);
  const CertifyReport rep =
      certifyCriticalPoints(sc.cones.inFrame(sc.R_ND0), sc.controller.ftsmc.alpha, sc.controller.ftsmc.constrained, delta, a.opt);
  const CertifyRun run{sc.name, sc.controller.law, sc.controller.ftsmc.alpha, delta, a.opt};
  fmt::print("{}", certifyText(run, sc.cones, rep));
  if (out) {
    out->write(out_path.filename().string(), certifyJson(run, sc.cones, sc.R_ND0, rep).dump(2) + "\n");
    out->commit();
    fmt::print("wrote     {}\n", a.out);
  }
  return 0;
}

}  // namespace

void addCertifyCommand(CLI::App& app, Command& run) {
  auto a = std::make_shared<CertifyArgs>();
  auto* sub = app.add_subcommand("certify", "Map the potential's critical points on the admissible set "
                                            "(multi-start Levenberg-Marquardt on e_r = 0)");
  sub->add_option("scenario", a->scenario, "Scenario file (TOML)")->required();
  sub->add_option("--starts", a->opt.starts, "Number of deterministic starts")->capture_default_str();
  addSeedOption(sub, a->opt.seed, "Seed of the starts");
  sub->add_option("--delta", a->delta, "Clearance delta in cos units (default: the smallest initial/desired margin)");
  sub->add_option("--clearance-deg", a->clearance_deg,
                  "Clearance in degrees: delta = min_i cos(theta_i) - cos(theta_i + clearance)");
  sub->add_option("-o,--out", a->out, "Write the report as JSON to this file");
  sub->add_option("--set", a->sets, "Override a key (repeatable)");
  sub->callback([&run, a] { run = [a] { return runCertify(*a); }; });
}

}  // namespace keepout::cli
