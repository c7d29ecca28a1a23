// keepout certify SCENARIO [--starts N] [--seed S] [--delta D | --clearance-deg X] [-o FILE.json]
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "keepout/control/bounds.hpp"
#include "keepout/campaign/critical_points.hpp"
#include "keepout/io/output.hpp"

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
  if (a.delta < 0.0 || a.clearance_deg < 0.0) throw ScenarioError("--delta / --clearance-deg: must be > 0");
  if (a.delta > 0.0 && a.clearance_deg > 0.0) throw ScenarioError("--delta and --clearance-deg: give one of them");
  if (a.delta > 0.0) return a.delta;
  if (a.clearance_deg > 0.0) {
    double d = INFINITY;
    for (int i = 0; i < sc.cones.size(); ++i)
      d = std::min(d, sc.cones[i].cos_half - std::cos(sc.cones[i].half_angle + a.clearance_deg * M_PI / 180.0));
    return d;
  }
  return computeBounds(sc.controller.ftsmc, sc.cones, sc.initial.R_NB, sc.R_ND0).delta;
}

nlohmann::ordered_json pointJson(const CriticalPoint& c, const Scenario& sc) {
  const Quat q = so3::toQuaternion(sc.R_ND0 * c.R_DB);
  const Quat qe = so3::toQuaternion(c.R_DB);
  nlohmann::ordered_json margins = nlohmann::ordered_json::array();
  for (int i = 0; i < sc.cones.size(); ++i) margins.push_back(c.margin_deg[static_cast<std::size_t>(i)]);
  return {{"type", c.type},
          {"psi", c.psi},
          {"tr_Re", c.R_DB.trace()},
          {"err_angle_deg", so3::angle(c.R_DB) * 180.0 / M_PI},
          {"q_NB", {q.w(), q.x(), q.y(), q.z()}},
          {"q_Re", {qe.w(), qe.x(), qe.y(), qe.z()}},
          {"margin_deg", margins},
          {"hessian_eigenvalues", {c.hessian_eigenvalues[0], c.hessian_eigenvalues[1], c.hessian_eigenvalues[2]}},
          {"index", c.index},
          {"in_delta_set", c.in_delta_set},
          {"residual", c.residual},
          {"hits", c.hits}};
}

int runCertify(const CertifyArgs& a) {
  const Scenario sc = loadScenario(a.scenario, parseOverrides(a.sets));
  if (a.opt.starts < 1) throw ScenarioError(fmt::format("--starts = {}: must be >= 1", a.opt.starts));
  if (sc.cones.empty()) throw ScenarioError(a.scenario + ": keep_out: certify needs at least one cone");
  const double delta = chooseDelta(a, sc);
  const CertifyReport rep =
      certifyCriticalPoints(sc.cones.inFrame(sc.R_ND0), sc.controller.ftsmc.alpha, sc.controller.ftsmc.constrained, delta, a.opt);
  fmt::print("scenario  {}\nlaw       {} (alpha = {:.6g})\n", sc.name, toString(sc.controller.law), sc.controller.ftsmc.alpha);
  fmt::print("starts    {} (seed {}): {} converged, {} did not\n", a.opt.starts, a.opt.seed, rep.converged, rep.failed);
  fmt::print("delta     {:.6g} (cos units); alpha_1*(delta) = {:.6g}, alpha_2*(delta) = {:.6g}\n", delta,
             alpha1Star(sc.cones, delta), alpha2Star(sc.cones, delta));
  fmt::print("Hessian at the identity: eigenvalues {:.6g}, {:.6g}, {:.6g} (smallest {:.6g})\n",
             rep.hessian_at_identity[0], rep.hessian_at_identity[1], rep.hessian_at_identity[2],
             rep.hessian_at_identity[0]);
  fmt::print("{:>3} {:<10} {:>11} {:>9} {:>10} {:>12} {:>36} {:>7} {:>6}\n", "#", "type", "Psi", "tr_Re", "angle_deg",
             "min_marg_deg", "Hessian eigenvalues", "in_set", "hits");
  for (std::size_t i = 0; i < rep.points.size(); ++i) {
    const CriticalPoint& c = rep.points[i];
    const double mm = *std::min_element(c.margin_deg.begin(), c.margin_deg.begin() + sc.cones.size());
    fmt::print("{:>3} {:<10} {:>11.6g} {:>9.5f} {:>10.4f} {:>12.5f} {:>11.4g} {:>11.4g} {:>11.4g} {:>7} {:>6}\n", i + 1,
               c.type, c.psi, c.R_DB.trace(), so3::angle(c.R_DB) * 180.0 / M_PI, mm, c.hessian_eigenvalues[0],
               c.hessian_eigenvalues[1], c.hessian_eigenvalues[2], c.in_delta_set ? "yes" : "no", c.hits);
  }
  if (!a.out.empty()) {
    nlohmann::ordered_json j;
    j["scenario"] = sc.name;
    j["law"] = toString(sc.controller.law);
    j["alpha"] = sc.controller.ftsmc.alpha;
    j["starts"] = a.opt.starts;
    j["seed"] = a.opt.seed;
    j["converged"] = rep.converged;
    j["failed"] = rep.failed;
    j["delta"] = delta;
    j["alpha1_star"] = alpha1Star(sc.cones, delta);
    j["alpha2_star"] = alpha2Star(sc.cones, delta);
    j["hessian_at_identity"] = {rep.hessian_at_identity[0], rep.hessian_at_identity[1], rep.hessian_at_identity[2]};
    j["points"] = nlohmann::ordered_json::array();
    for (const CriticalPoint& c : rep.points) j["points"].push_back(pointJson(c, sc));
    const std::filesystem::path p(a.out);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    writeFileAtomic(a.out, j.dump(2) + "\n");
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
  sub->add_option("--seed", a->opt.seed, "Seed of the starts")->capture_default_str();
  sub->add_option("--delta", a->delta, "Clearance delta in cos units (default: the smallest initial/desired margin)");
  sub->add_option("--clearance-deg", a->clearance_deg,
                  "Clearance in degrees: delta = min_i cos(theta_i) - cos(theta_i + clearance)");
  sub->add_option("-o,--out", a->out, "Write the report as JSON to this file");
  sub->add_option("--set", a->sets, "Override a key (repeatable)");
  sub->callback([&run, a] { run = [a] { return runCertify(*a); }; });
}

}  // namespace keepout::cli
