// The loader's states: [initial] and the reference trajectory of [desired]
// with its [[desired.segment]] tables (docs/scenario.md, tracking.md).

#include <filesystem>

#include "loader_parts.hpp"
#include "keepout/io/profile.hpp"
#include "keepout/tolerances.hpp"

namespace keepout::detail {

namespace {

/// One [[desired.segment]]: spin (omega, duration_s), slew (final_attitude,
/// duration_s) or hold (duration_s). Rate continuity with the previous
/// segment is required.
void appendSegment(const Section& g, ReferenceTrajectory& r, std::vector<std::string>& warnings) {
  const std::string model = g.choice("model");
  g.rejectUnused(model);
  if (model == "spin") r.appendSpin(g.vec3("omega"), g.number("duration_s"));
  else if (model == "slew") r.appendSlew(readAttitude(g, warnings, "final_attitude"), g.number("duration_s"));
  else r.appendHold(g.number("duration_s"));
  const std::size_t i = r.segments().size() - 1;
  if (i == 0) return;
  const Vec3 before = r.rateAtEnd(i - 1), after = r.rateAtStart(i);
  if ((before - after).norm() > tol::kRateJump)
    g.fail("model", fmt::format("omega_d jumps from [{:.6g}, {:.6g}, {:.6g}] to [{:.6g}, {:.6g}, {:.6g}] rad/s at "
                                "t = {:.6g} s: a segment must start with the rate the previous one ends with",
                                before.x(), before.y(), before.z(), after.x(), after.y(), after.z(),
                                r.segments()[i].t_start));
}

/// [desired] model = "table": the profile file, relative to the scenario's
/// directory (docs/scenario.md, "Reference profiles").
void readTable(const Section& d, Scenario& s) {
  const std::string given = d.string("file", "");
  if (given.empty()) d.fail("file", "required for model = \"table\": the profile's CSV file");
  const std::filesystem::path file = std::filesystem::path(given).is_absolute()
                                         ? std::filesystem::path(given)
                                         : std::filesystem::path(s.source).parent_path() / given;
  const ReferenceProfile p = readProfile(file.string());
  s.reference = ReferenceTrajectory::table(p.t_s, p.R_ND, p.omega_D);
}

/// [desired]: the reference trajectory.
void readReference(const Section& d, Scenario& s) {
  const std::string name = d.choice("model");
  d.rejectUnused(name);
  ReferenceModel model = ReferenceModel::Constant;
  if (!referenceModelFromString(name, model))  // the schema's choices are the models' names
    d.fail("model", mustText(d.entry("model")));
  if (model == ReferenceModel::Table) {
    readTable(d, s);  // the first row is R_ND0: no desired.attitude
  } else {
    const Mat3 R0 = readAttitude(d, s.warnings);
    switch (model) {
      case ReferenceModel::Spin:
        if (!d.has("omega"))
          d.fail("omega", fmt::format("required for model = \"spin\" [{}, desired frame]", d.entry("omega").unit));
        [[fallthrough]];
      case ReferenceModel::Constant: s.reference = ReferenceTrajectory::constant(R0, d.vec3("omega")); break;
      case ReferenceModel::Slew: {
        const double t0 = d.number("start_s");
        s.reference =
            ReferenceTrajectory::slew(R0, readAttitude(d, s.warnings, "final_attitude"), t0, d.number("duration_s"));
        break;
      }
      case ReferenceModel::Sequence: {
        const std::size_t n = d.tableCount("segment");
        s.reference = ReferenceTrajectory(R0);
        for (std::size_t i = 0; i < n; ++i) appendSegment(d.subAt("segment", i), s.reference, s.warnings);
        break;
      }
      case ReferenceModel::Table: break;  // read above
    }
  }
  s.reference.model = model;
  // R_d(0) is the stated attitude exactly (every model starts with exp(0) = I).
  const AttitudeReference at0 = s.reference.at(0.0);
  s.R_ND0 = at0.R_ND;
  s.omega_DN_D = at0.omega_DN_D;
}

}  // namespace

void readStates(const Section& top, Scenario& s) {
  const Section initial = top.sub("initial");
  s.initial.R_NB = readAttitude(initial, s.warnings);
  s.initial.omega_BN_B = initial.vec3("omega");
  readReference(top.sub("desired"), s);
}

}  // namespace keepout::detail
