// The backup-set filter of [safety] on moving cones (docs/safety.md, S10,
// "The filter in the simulator"): its keys with their derived defaults, the
// harbours, and the refusals that name why.

#include <numbers>

#include "keepout/simulation/backup.hpp"
#include "loader_parts.hpp"

namespace keepout::detail {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kBackupKeys[] = {"backup_kp", "backup_kd", "backup_step_s", "backup_horizon_s",
                                       "backup_terminal_deg"};

bool movingCones(const Scenario& s) {
  if (s.cones.moving()) return true;
  for (int i = 0; i < s.cones.size(); ++i)
    if (s.cone_bodies[static_cast<std::size_t>(i)].bound) return true;
  return false;
}

std::string vecText(const Vec3& v) { return fmt::format("[{:.4f}, {:.4f}, {:.4f}]", v.x(), v.y(), v.z()); }

/// What the backup does not take yet, each refused on the filter key.
void refuseUnsupported(const Section& f, const Scenario& s) {
  const char* what = nullptr;
  if (s.controller.scalar == ScalarKind::Float)
    what = "runs in double only: set controller.scalar = \"double\"";
  else if (s.sensing.estimated())
    what = "reads the true state only: set estimator.type = \"truth\"";
  for (int i = 0; i < s.cones.size() && !what; ++i)
    if (s.cones[i].sensor != 0) what = "keeps the constraints of the first sensor only: move the others' to it";
  if (what)
    f.failAs("filter", "\"cbf\"",
             fmt::format("with moving constraints is the backup filter (docs/safety.md, S10), which {}", what));
}

/// The [[safety.harbour]] directions, normalised.
std::vector<Vec3> userHarbours(const Section& f, Scenario& s) {
  std::vector<Vec3> out;
  const std::size_t n = f.tableCount("harbour");
  for (std::size_t k = 0; k < n; ++k) out.push_back(readDirection(f.subAt("harbour", k), "direction", s.warnings));
  return out;
}

[[noreturn]] void failNoHarbour(const Section& f, const Scenario& s, const HarbourSearch& h, bool user) {
  const HarbourClearance& b = h.best;
  f.failAs("filter", "\"cbf\"",
           fmt::format("no safe harbour: {} {} (inertial) clears the constraints by {:.3f} deg over the run "
                       "[0, {:.6g}] s, and the backup needs {:.3f} deg (backup_terminal_deg + buffer_deg + 0.5 deg + the prediction's charge); "
                       "{} blocks it at t = {:.1f} s ({} directions checked, docs/safety.md S10); {}",
                       user ? "[[safety.harbour]] direction" : "the best direction", vecText(b.d_N),
                       b.clearance_rad / kDeg, s.sim.duration, h.required_rad / kDeg, constraintLabel(s, b.cone),
                       b.t_worst_s, h.candidates,
                       user ? "give another direction" : "shorten the run, narrow the cones or lower backup_terminal_deg"));
}

}  // namespace

void readBackup(const Section& f, Scenario& s) {
  if (!s.safety.enabled || !movingCones(s)) {
    for (const char* k : kBackupKeys)
      if (f.has(k)) f.fail(k, "is used by the backup filter only: [safety] filter = \"cbf\" with moving constraints");
    if (f.has("harbour"))
      f.fail("harbour", "is used by the backup filter only: [safety] filter = \"cbf\" with moving constraints");
    return;
  }
  refuseUnsupported(f, s);
  BackupFilterConfig cfg = defaultBackupConfig(s);
  cfg.k_p = f.number("backup_kp", cfg.k_p);
  cfg.k_d = f.number("backup_kd", 2.0 * std::sqrt(cfg.k_p));
  cfg.step = f.number("backup_step_s");
  cfg.terminal_half_angle = f.number("backup_terminal_deg") * kDeg;
  cfg.horizon = f.number("backup_horizon_s", defaultBackupHorizon(s, cfg));
  // The filter's own checks (the gains' terminal set, the horizon's steps)
  // before the search, with a placeholder harbour.
  cfg.n_harbours = 1;
  cfg.harbours_N[0] = Vec3::UnitZ();
  s.backup = cfg;
  if (const Result<BackupFilter> made = makeBackupFilter(s); !made)
    f.failAs("filter", "\"cbf\"",
             fmt::format("with moving constraints is the backup filter (docs/safety.md, S10), which refuses these "
                         "settings: {} (k_p = {:.6g} 1/s^2, k_d = {:.6g} 1/s, horizon {:.6g} s in steps of {:.6g} s)",
                         made.error().message, cfg.k_p, cfg.k_d, cfg.horizon, cfg.step));
  const std::vector<Vec3> user = userHarbours(f, s);
  for (const Vec3& d : user)  // each on its own: the one that fails is named
    if (const HarbourSearch one = searchHarbours(s, cfg, {d}); one.n_kept == 0) failNoHarbour(f, s, one, true);
  const HarbourSearch h = searchHarbours(s, cfg, user);
  if (h.n_kept == 0) failNoHarbour(f, s, h, false);
  cfg.n_harbours = h.n_kept;
  for (int k = 0; k < h.n_kept; ++k)
    cfg.harbours_N[static_cast<std::size_t>(k)] = h.kept[static_cast<std::size_t>(k)].d_N;
  s.backup = cfg;
  s.backup_harbours_given = !user.empty();
}

}  // namespace keepout::detail
