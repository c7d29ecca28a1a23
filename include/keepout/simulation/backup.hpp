#pragma once
// The backup-set safety filter of a problem whose cones move (docs/safety.md,
// S10 and "The filter in the simulator"): the harbour search over the run,
// the defaults of the backup's gains and horizon from the inertia and the
// torque box, the filter where the sky is at t = 0, and the start's
// viability. The loader calls the search and the defaults once; the
// simulator and the checks build the filter from Problem::backup.

#include <array>
#include <numbers>
#include <vector>

#include "keepout/control/backup_filter.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout {

namespace defaults::backup {
// The backup's defaults (docs/safety.md, S10 "The defaults").
// pi_H's PD saturates, from rest, beyond this angle from its harbour: k_p =
// a_b / sin(it). 20 deg leaves S (Phi_T below) unsaturated with a factor 2.5
// for the gyroscopic torque (S's torque bound is about 2.24 k_p Phi_T lambda_max).
inline constexpr double kSaturationAngle = 20.0 * std::numbers::pi / 180.0;  // [rad]
// Phi_T: S keeps the boresight within it of the harbour [rad] (3.5 deg).
inline constexpr double kTerminalHalfAngle = 3.5 * std::numbers::pi / 180.0;
// The backup's RK4 step [s]: the prototype's 1-4 s kept the Hermite minimum
// within 0.02 deg of the margin at the orbit rate.
inline constexpr double kStep = 2.0;
// The slew that sets the horizon starts this far from the harbour [rad]
// (175 deg: the antipode itself is pi_H's unstable equilibrium).
inline constexpr double kWorstStartAngle = 175.0 * std::numbers::pi / 180.0;
// The horizon is this many times that slew's time [-].
inline constexpr double kHorizonFactor = 1.5;
// motion_jerk_bound for the sky [rad/s^3]: |w''| of the Sun, the Moon (its
// parallax) and the Earth (J2) in LEO are below 3e-11 (S10, "The prediction").
inline constexpr double kMotionJerkBound = 1e-10;
// Each harbour after the first is at least this far from every other [rad]:
// closer ones add little that the first does not give.
inline constexpr double kSeparation = 60.0 * std::numbers::pi / 180.0;
}  // namespace defaults::backup

/// A bound of |d m_i / dt| for constraint i over the run, m_i the angular
/// margin of a fixed direction [rad/s]: the rate of its axis plus the rate of
/// its half-angle (docs/safety.md, "The harbour check"). Fixed: 0; turning
/// at axis_rate: |axis_rate|; the Sun and the Moon: their geocentric speed
/// bound plus the spacecraft's over their least distance less the orbit's
/// apogee; the Earth: the orbit's angular rate bound, and its limb radius's
/// rate bound for the half-angle. Domain: a validated problem, 0 <= i <
/// cones.size().
double coneMarginRateBound(const Problem& p, int i);

/// One direction's clearance over the run: min over the cones of
/// checkHarbour(d, ..., 0, duration, dt, coneMarginRateBound).
struct HarbourClearance {
  Vec3 d_N = Vec3::UnitZ();  // the direction, inertial, unit [-]
  double clearance_rad = -1e300;  // the lower bound of its smallest margin over the run [rad]
  int cone = -1;                  // the cone of that margin (0-based)
  double t_worst_s = 0.0;         // the sample where it is smallest [s]
};

/// The harbour search at load (S10, "The harbour check").
struct HarbourSearch {
  std::array<HarbourClearance, limits::kMaxHarbours> kept{};  // the harbours, best first
  int n_kept = 0;
  HarbourClearance best;       // the best candidate, kept or not
  double required_rad = 0.0;   // the clearance a harbour needs: Phi_T + beta + the prediction's charge + a margin [rad]
  int candidates = 0;          // directions checked [-]
  double dt_s = 0.0;           // the check's sample step [s]
};

/// Checks the candidates over [0, duration] and keeps, among those that
/// clear required_rad, the best, then in turn the one farthest from those
/// kept (at least defaults::backup::kSeparation from each; the clearance
/// breaks ties), up to limits::kMaxHarbours; or, when `user_N` is not
/// empty, checks those directions only and keeps each that clears (in the
/// given order). Candidates: +-n (the orbit
/// normal at the epoch), +- each turning axis's rotation axis, and a
/// Fibonacci grid of limits::kHarbourGrid directions. Domain: a validated
/// problem with `cfg` its backup's (Phi_T, beta, horizon) and unit user_N.
HarbourSearch searchHarbours(const Problem& p, const BackupFilterConfig& cfg, const std::vector<Vec3>& user_N);

/// Problem::backup's harbours again for the problem's own sky (a campaign
/// run's dispersed epoch, docs/montecarlo.md): the given directions
/// (backup_harbours_given) re-checked, each kept that clears, or else the
/// search's best two; Problem::backup's harbours are replaced by what is
/// kept. Returns the search; n_kept = 0 leaves Problem::backup unchanged.
/// Domain: p.backup set, p validated.
HarbourSearch researchHarbours(Problem& p);

/// The backup's defaults for the problem's inertia and envelope (S10, "The
/// defaults"): U_b = torque_fraction (U_bar - d_bar), a_b = knee U_b /
/// lambda_max, k_p = a_b / sin(kSaturationAngle), k_d = 2 sqrt(k_p),
/// the horizon from pi_H's own slew from kWorstStartAngle, and with
/// wheels the momentum bound. Harbours are not set. Domain: a validated
/// problem whose envelope is finite with guaranteedBrake() > 0.
BackupFilterConfig defaultBackupConfig(const Problem& p);

/// The default horizon for cfg's gains and step: kHorizonFactor times
/// backupSlewTime, in whole steps, at most limits::kBackupMaxSteps of them
/// (all of them when the slew does not end there) [s].
double defaultBackupHorizon(const Problem& p, const BackupFilterConfig& cfg);

/// The time pi_H takes, with cfg's gains, from rest with the boresight
/// kWorstStartAngle from its harbour to the early stop deep in S
/// (the larger of two start axes), measured by the filter's own RK4 over at
/// most limits::kBackupMaxSteps steps of cfg.step [s]; +inf when it does not
/// get there. Domain: as BackupFilter::make for cfg with one harbour.
double backupSlewTime(const Problem& p, const BackupFilterConfig& cfg);

/// The moving cones as the sky puts them at t: the Environment's cones,
/// each as its zone is stated (ConeSetT::setMotion's argument).
ConeMotion coneMotionOf(const Cone& c);

/// Problem::backup's filter with the cones where the sky puts them at t = 0
/// (Environment at 0). Domain: p.backup set (the loader checked that make()
/// accepts it); an Error otherwise.
Result<BackupFilter> makeBackupFilter(const Problem& p);

/// The backup barrier at the start (S10, "viable_start"): h(x(0), 0) with
/// the wheels' initial momentum. Domain: p.backup set.
struct BackupStart {
  double h_rad = 0.0;        // h(x(0), 0) [rad]
  double h_terminal_rad = 0.0;  // its terminal term [rad]
  int cone = -1;             // the cone of h, -1 the terminal term
  int harbour = -1;          // the harbour of h (0-based)
  bool viable = false;       // h >= 0
};
BackupStart backupStart(const Problem& p);

}  // namespace keepout
