// keepout export RUN_DIR --format aem|csv-mrp [-o FILE] [--epoch ISO] [...]:
// a finished run's attitudes for other tools (docs/export.md).
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "keepout/io/export.hpp"
#include "keepout/io/output.hpp"

namespace keepout::cli {

namespace {

struct ExportArgs {
  std::string run_dir, format, out, epoch = "2000-01-01T12:00:00", creation_date, object_name, object_id = "NONE",
                                    center = "EARTH", frame_a = "EME2000", frame_b = "SC_BODY_1";
};

int runExport(const ExportArgs& a) {
  if (a.format != "aem" && a.format != "csv-mrp")
    throw ScenarioError(fmt::format("--format = {}: must be aem or csv-mrp", a.format));
  AemOptions o;
  try {
    o.epoch = UtcEpoch::parse(a.epoch);
    if (!a.creation_date.empty()) UtcEpoch::parse(a.creation_date);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(fmt::format("--epoch/--creation-date: {}", e.what()));
  }
  const AttitudeHistory h = readAttitudeHistory(a.run_dir);
  // CREATION_DATE defaults to the epoch, not the clock, so that the same run
  // always exports the same bytes.
  o.creation_date = a.creation_date.empty() ? o.epoch.plus(0.0) : a.creation_date;
  o.object_name = a.object_name.empty() ? h.scenario : a.object_name;
  o.object_id = a.object_id;
  o.center_name = a.center;
  o.ref_frame_a = a.frame_a;
  o.ref_frame_b = a.frame_b;
  const std::string out = !a.out.empty() ? a.out
                          : (std::filesystem::path(a.run_dir) / (a.format == "aem" ? "attitude.aem" : "attitude_mrp.csv")).string();
  const std::filesystem::path out_path(out);
  OutputFiles files = OutputFiles::prepare(a.out.empty() ? "output file" : "--out", out_path.parent_path().string(),
                                           {out_path.filename().string()});
  files.write(out_path.filename().string(), a.format == "aem" ? aemText(h, o) : mrpCsvText(h));
  files.commit();
  fmt::print("wrote {} ({} samples, {} to {} s)\n", out, h.t_s.size(), h.t_s.front(), h.t_s.back());
  return 0;
}

}  // namespace

void addExportCommand(CLI::App& app, Command& run) {
  auto a = std::make_shared<ExportArgs>();
  auto* sub = app.add_subcommand("export", "Export a run's attitudes: a CCSDS AEM (--format aem) or Basilisk MRPs "
                                           "(--format csv-mrp); docs/export.md");
  sub->add_option("run_dir", a->run_dir, "Run directory written by `keepout simulate`")->required();
  sub->add_option("--format", a->format, "aem | csv-mrp")->required();
  sub->add_option("-o,--out", a->out, "Output file (default: RUN_DIR/attitude.aem or RUN_DIR/attitude_mrp.csv)");
  sub->add_option("--epoch", a->epoch, "UTC time of the run's t = 0, YYYY-MM-DDThh:mm:ss[.ffffff] (aem)")
      ->capture_default_str();
  sub->add_option("--creation-date", a->creation_date, "CREATION_DATE (aem; default: the epoch, for reproducible bytes)");
  sub->add_option("--object-name", a->object_name, "OBJECT_NAME (aem; default: the scenario's name)");
  sub->add_option("--object-id", a->object_id, "OBJECT_ID (aem)")->capture_default_str();
  sub->add_option("--center", a->center, "CENTER_NAME (aem)")->capture_default_str();
  sub->add_option("--ref-frame-a", a->frame_a, "REF_FRAME_A: the scenario's inertial frame (aem)")->capture_default_str();
  sub->add_option("--ref-frame-b", a->frame_b, "REF_FRAME_B: the body frame (aem)")->capture_default_str();
  sub->callback([&run, a] { run = [a] { return runExport(*a); }; });
}

}  // namespace keepout::cli
