#include "keepout/io/reports.hpp"

#include <numbers>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "keepout/campaign/montecarlo.hpp"
#include "keepout/control/bounds.hpp"

namespace keepout {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string num(const std::optional<double>& v) { return v ? fmt::format("{}", *v) : std::string(); }

std::string cell(const std::optional<double>& v, const char* spec) {
  return v ? fmt::format(fmt::runtime(spec), *v) : std::string("-");
}

// A CSV field that may hold commas (an array value of a swept key).
std::string csvField(const std::string& v) { return v.find(',') != std::string::npos ? "\"" + v + "\"" : v; }

}  // namespace

std::string sweepCsv(const std::vector<std::string>& keys, const std::vector<SweepPoint>& points) {
  std::string csv;
  for (const std::string& k : keys) csv += k + ",";
  // Over the runs of a point: the smallest margin, the largest settle time,
  // final error and peak torque, and the mean effort (the suffix says which).
  csv += "runs,min_margin_deg_min,settle_time_s_max,final_err_angle_deg_max,peak_torque_Nm_max,effort_Nms_mean,"
         "violations,not_settled,errors\n";
  for (const SweepPoint& p : points) {
    for (const std::string& v : p.values) csv += csvField(v) + ",";
    csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", p.runs, num(p.min_margin_deg), num(p.settle_time_s),
                       p.final_err_angle_deg, p.peak_torque_Nm, p.effort_Nms, p.violations, p.not_settled, p.errors);
  }
  return csv;
}

std::string sweepMarkdown(const std::vector<std::string>& keys, const std::vector<SweepPoint>& points) {
  std::string md = "|";
  for (const std::string& k : keys) md += " " + k + " |";
  md += " runs | min margin, smallest [deg] | settle, largest [s] | final error, largest [deg] | peak torque, largest "
        "[N*m] | effort, mean [N*m*s] | violations | not settled |\n|";
  for (std::size_t i = 0; i < keys.size() + 8; ++i) md += " --- |";
  md += "\n";
  for (const SweepPoint& p : points) {
    md += "|";
    for (const std::string& v : p.values) md += " " + v + " |";
    md += fmt::format(" {} | {} | {} | {:.3g} | {:.3f} | {:.1f} | {} | {} |\n", p.runs, cell(p.min_margin_deg, "{:.3f}"),
                      cell(p.settle_time_s, "{:.2f}"), p.final_err_angle_deg, p.peak_torque_Nm, p.effort_Nms,
                      p.violations, p.not_settled);
  }
  return md;
}

std::string compareCsv(const std::vector<CompareRow>& rows) {
  std::string csv =
      "scenario,law,status,detail,min_margin_deg,violated,settle_time_s,final_err_angle_deg,peak_torque_Nm,"
      "effort_Nms,chattering_Nm_per_s,eval_ns,run_dir\n";
  for (const CompareRow& r : rows) {
    const RunSummary& s = r.summary;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.scenario, r.law, toString(outcomeOf(s)),
                       toString(s.status),
                       num(s.min_margin_deg), s.violated ? "true" : "false", num(s.settle_time_s), s.final_err_angle_deg,
                       s.peak_torque_Nm, s.effort_Nms, s.chattering_Nm_per_s, r.eval_ns, r.run_dir);
  }
  return csv;
}

std::string compareMarkdown(const std::vector<CompareRow>& rows) {
  std::string md =
      "| scenario | law | status | min margin [deg] | violated | settle [s] | final error [deg] | peak torque [N*m] | "
      "effort [N*m*s] | chattering [N*m/s] | eval [ns] |\n"
      "| --- | --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const CompareRow& r : rows) {
    const RunSummary& s = r.summary;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.3g} | {:.4g} | {:.4g} | {:.4g} | {:.0f} |\n", r.scenario, r.law,
                      toString(outcomeOf(s)), cell(s.min_margin_deg, "{:.3f}"), s.violated ? "yes" : "no",
                      cell(s.settle_time_s, "{:.2f}"), s.final_err_angle_deg, s.peak_torque_Nm, s.effort_Nms,
                      s.chattering_Nm_per_s, r.eval_ns);
  }
  return md;
}

namespace {

nlohmann::ordered_json pointJson(const CriticalPoint& c, const ConeSet& cones_N, const Mat3& R_ND0) {
  const Quat q = so3::toQuaternion(R_ND0 * c.R_DB);
  const Quat qe = so3::toQuaternion(c.R_DB);
  nlohmann::ordered_json margins = nlohmann::ordered_json::array();
  for (int i = 0; i < cones_N.size(); ++i) margins.push_back(c.margin_deg[static_cast<std::size_t>(i)]);
  return {{"type", toString(c.type)},
          {"psi", c.psi},
          {"tr_Re", c.R_DB.trace()},
          {"err_angle_deg", so3::angle(c.R_DB) * kRadToDeg},
          {"q_NB", {q.w(), q.x(), q.y(), q.z()}},
          {"q_Re", {qe.w(), qe.x(), qe.y(), qe.z()}},
          {"margin_deg", margins},
          {"hessian_eigenvalues", {c.hessian_eigenvalues[0], c.hessian_eigenvalues[1], c.hessian_eigenvalues[2]}},
          {"index", c.index},
          {"in_delta_set", c.in_delta_set},
          {"residual", c.residual},
          {"hits", c.hits}};
}

}  // namespace

nlohmann::ordered_json certifyJson(const CertifyRun& run, const ConeSet& cones_N, const Mat3& R_ND0,
                                   const CertifyReport& rep) {
  nlohmann::ordered_json j;
  j["scenario"] = run.scenario;
  j["law"] = toString(run.law);
  j["alpha"] = run.alpha;
  j["starts"] = run.options.starts;
  j["seed"] = run.options.seed;
  j["converged"] = rep.converged;
  j["failed"] = rep.failed;
  j["delta"] = run.delta;
  j["alpha1_star"] = alpha1Star(cones_N, run.delta);
  j["alpha2_star"] = alpha2Star(cones_N, run.delta);
  j["hessian_at_identity"] = {rep.hessian_at_identity[0], rep.hessian_at_identity[1], rep.hessian_at_identity[2]};
  j["points"] = nlohmann::ordered_json::array();
  for (const CriticalPoint& c : rep.points) j["points"].push_back(pointJson(c, cones_N, R_ND0));
  return j;
}

std::string certifyText(const CertifyRun& run, const ConeSet& cones_N, const CertifyReport& rep) {
  std::string out = fmt::format("scenario  {}\nlaw       {} (alpha = {:.6g})\n", run.scenario, toString(run.law), run.alpha);
  out += fmt::format("starts    {} (seed {}): {} converged, {} did not\n", run.options.starts, run.options.seed,
                     rep.converged, rep.failed);
  out += fmt::format("delta     {:.6g} (cos units); alpha_1*(delta) = {:.6g}, alpha_2*(delta) = {:.6g}\n", run.delta,
                     alpha1Star(cones_N, run.delta), alpha2Star(cones_N, run.delta));
  out += fmt::format("Hessian at the identity: eigenvalues {:.6g}, {:.6g}, {:.6g} (smallest {:.6g})\n",
                     rep.hessian_at_identity[0], rep.hessian_at_identity[1], rep.hessian_at_identity[2],
                     rep.hessian_at_identity[0]);
  out += fmt::format("{:>3} {:<10} {:>11} {:>9} {:>10} {:>12} {:>36} {:>7} {:>6}\n", "#", "type", "Psi", "tr_Re",
                     "angle_deg", "min_marg_deg", "Hessian eigenvalues", "in_set", "hits");
  for (std::size_t i = 0; i < rep.points.size(); ++i) {
    const CriticalPoint& c = rep.points[i];
    const double mm = *std::min_element(c.margin_deg.begin(), c.margin_deg.begin() + cones_N.size());
    out += fmt::format("{:>3} {:<10} {:>11.6g} {:>9.5f} {:>10.4f} {:>12.5f} {:>11.4g} {:>11.4g} {:>11.4g} {:>7} {:>6}\n",
                       i + 1, toString(c.type), c.psi, c.R_DB.trace(), so3::angle(c.R_DB) * kRadToDeg, mm,
                       c.hessian_eigenvalues[0], c.hessian_eigenvalues[1], c.hessian_eigenvalues[2],
                       c.in_delta_set ? "yes" : "no", c.hits);
  }
  return out;
}

}  // namespace keepout
