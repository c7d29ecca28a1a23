#include "keepout/campaign/dispersion.hpp"

#include <numbers>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <fmt/format.h>

#include "keepout/potential/potential.hpp"
#include "keepout/simulation/backup.hpp"
#include "keepout/simulation/environment.hpp"

namespace keepout {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Rejection sampling gives up after this many draws for one run: with the
// documented limits the acceptance rate is far above 1e-4, so reaching it
// means the dispersion settings leave (almost) no admissible start.
constexpr int kMaxDraws = 100000;

// Independent streams of one run, one per dispersed quantity, so that turning
// one dispersion on or off does not change the draws of the others.
enum Stream : std::uint64_t { kDesired = 1, kInitial, kRate, kInertia, kDisturbance, kDesiredRate, kEpoch };

Vec3 gaussianVec(RunRng& rng, double sigma) { return sigma * Vec3(rng.normal(), rng.normal(), rng.normal()); }

// Every cone margin of R (body -> inertial) at least min_margin [rad].
bool clearOfCones(const ConeSet& cones, const Mat3& R, double min_margin) {
  for (int i = 0; i < cones.size(); ++i)
    if (!(cones.angularMargin(i, R) >= min_margin)) return false;
  return true;
}

// Admissible for the campaign: a drawn start keeps min_initial_margin_deg
// from every cone (a nominal one was validated by the loader), R_e is not
// within tr_margin of the antipode, and Psi(R_e) < psi_max.
bool acceptable(const Problem& s, const DispersionSpec& d, const Mat3& R_NB, const Mat3& R_ND, bool drawn) {
  if (drawn && !clearOfCones(s.cones, R_NB, d.min_initial_margin_deg * kRadPerDeg)) return false;
  const Mat3 R_DB = R_ND.transpose() * R_NB;
  if (R_DB.trace() < -1.0 + d.tr_margin) return false;
  const PotentialEval p =
      evaluatePotential(R_DB, s.cones.inFrame(R_ND), s.controller.ftsmc.alpha, s.controller.ftsmc.constrained, false);
  return p.status == DomainStatus::Ok && p.psi < s.controller.ftsmc.psi_max;
}

// The reference of the run: the nominal one moved to a drawn start attitude,
// or a spin with a drawn rate; redrawn until R_d(t) keeps out of every cone
// over the whole run (Assumption 2).
ReferenceTrajectory drawReference(const Problem& s, const DispersionSpec& d, RunRng& att, RunRng& rate) {
  const bool drawn_att = d.desired_attitude == AttitudeDispersion::Uniform;
  for (int n = 0; n < kMaxDraws; ++n) {
    const Mat3 R0 = drawn_att ? Mat3(att.uniformRotation().toRotationMatrix()) : s.R_ND0;
    if (drawn_att && !clearOfCones(s.cones, R0, d.min_initial_margin_deg * kRadPerDeg)) continue;
    // Moved only when drawn: startingAt(R_ND0) would round R_ND0 R_ND0^T.
    ReferenceTrajectory ref = drawn_att ? s.reference.startingAt(R0) : s.reference;
    if (d.desired_rate_max > 0.0) {
      Vec3 w;
      do w = Vec3(rate.uniform(-1.0, 1.0), rate.uniform(-1.0, 1.0), rate.uniform(-1.0, 1.0));
      while (w.squaredNorm() > 1.0);
      ref = ReferenceTrajectory::constant(R0, d.desired_rate_max * w);
    }
    if ((!ref.isStatic() || s.cones.moving()) && firstConeContact(ref, s.cones, s.sim.duration)) {
      if (!drawn_att && d.desired_rate_max == 0.0) break;  // the nominal reference: a redraw cannot help
      continue;
    }
    return ref;
  }
  throw DispersionError(
      "no admissible reference found: a drawn R_d(t) must keep montecarlo.min_initial_margin_deg from every cone at "
      "t = 0 and stay outside every cone for the whole run (reduce montecarlo.desired_rate_max?)");
}

Mat3 drawInitial(const Problem& s, const DispersionSpec& d, const Mat3& R_ND, RunRng& rng) {
  for (int n = 0; n < kMaxDraws; ++n) {
    Mat3 R = s.initial.R_NB;
    switch (d.initial_attitude) {
      case AttitudeDispersion::Nominal: R = s.initial.R_NB; break;
      case AttitudeDispersion::Uniform: R = rng.uniformRotation().toRotationMatrix(); break;
      case AttitudeDispersion::Gaussian: R = s.initial.R_NB * so3::exp(gaussianVec(rng, d.sigma_deg * kRadPerDeg)); break;
    }
    if (acceptable(s, d, R, R_ND, d.initial_attitude != AttitudeDispersion::Nominal)) return R;
    if (d.initial_attitude == AttitudeDispersion::Nominal) break;  // a redraw cannot help
  }
  throw DispersionError(
      "no admissible initial attitude found: the start must keep montecarlo.min_initial_margin_deg from every "
      "cone, tr R_e(0) >= -1 + montecarlo.tr_margin and Psi(R_e(0)) < controller.psi_max");
}

// The backup filter's harbours for the run's own sky (docs/safety.md, S10,
// "A dispersed epoch"): the nominal ones were checked over the nominal
// run, and the Moon alone moves 13 deg in a day.
void placeHarbours(Problem& s, double dt) {
  const HarbourSearch h = researchHarbours(s);
  if (h.n_kept > 0) return;
  const HarbourClearance& b = h.best;
  throw DispersionError(fmt::format(
      "no safe harbour for the backup filter at the dispersed epoch (+{:.9g} s): the best {} clears the constraints "
      "by {:.3f} deg over the run, the backup needs {:.3f} deg ({} blocks it at t = {:.1f} s; docs/safety.md S10): "
      "reduce montecarlo.epoch_spread_s or simulation.duration",
      dt, s.backup_harbours_given ? "[[safety.harbour]] direction" : "direction", b.clearance_rad * 180.0 / std::numbers::pi,
      h.required_rad * 180.0 / std::numbers::pi, b.cone >= 0 ? constraintLabel(s, b.cone) : std::string("no constraint"),
      b.t_worst_s));
}

// The nominal problem at the epoch dt later: the sky rebuilt at the new
// epoch with the orbit's phase moved with it, and every body cone placed
// where that sky is at t = 0, so that the draws of the start and the
// target see the cones of this run.
Problem atEpochOffset(const Problem& nominal, double dt) {
  Problem s = nominal;
  const sky::SkyModel& sky = *nominal.sky;
  const Result<sky::Epoch> epoch = sky.epoch().shifted(dt);
  if (!epoch)
    throw DispersionError(fmt::format("the dispersed epoch (+{:.9g} s) is refused: {}: reduce montecarlo.epoch_spread_s",
                                      dt, epoch.error().message));
  std::optional<sky::Orbit> orbit;
  if (sky.orbit()) orbit = sky.orbit()->shifted(dt);
  Result<sky::SkyModel> moved = sky::SkyModel::create(*epoch, orbit, sky.options());
  Status placed = moved ? moved->update(0.0) : Status(moved.error());
  if (placed) placed = placeBodyCones(s, moved->state(), s.cones);
  if (!placed)
    throw DispersionError(fmt::format("the sky at the dispersed epoch (+{:.9g} s) is refused: {}: reduce "
                                      "montecarlo.epoch_spread_s",
                                      dt, placed.error().message));
  s.sky = *moved;
  if (s.backup) placeHarbours(s, dt);
  return s;
}

// Principal moments scaled, principal axes rotated; redrawn until the
// moments satisfy the triangle inequality.
Mat3 drawInertia(const Problem& s, const DispersionSpec& d, RunRng& rng) {
  if (d.inertia_percent == 0.0 && d.inertia_axis_deg == 0.0) return s.inertia_B;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(s.inertia_B);
  for (int n = 0; n < kMaxDraws; ++n) {
    Vec3 lam = eig.eigenvalues();
    for (int k = 0; k < 3; ++k) lam[k] *= 1.0 + rng.uniform(-1.0, 1.0) * d.inertia_percent / 100.0;
    const Mat3 Q = so3::exp(gaussianVec(rng, d.inertia_axis_deg * kRadPerDeg)) * eig.eigenvectors();
    if (lam.maxCoeff() > lam.sum() - lam.maxCoeff()) continue;
    const Mat3 I = Q * lam.asDiagonal() * Q.transpose();
    return 0.5 * (I + I.transpose());
  }
  throw DispersionError("no physical inertia found: reduce montecarlo.inertia_percent");
}

// Amplitude and phase per axis. The paper's model is written as the sinusoid
// it is (a_k = 0.5, w = pi [1/5, 1/10, 1/20] rad/s, phi = [0, pi/2, 0]) when
// dispersed; undispersed it stays bit-identical to the nominal run.
Disturbance drawDisturbance(const Problem& s, const DispersionSpec& d, RunRng& rng) {
  Disturbance out = s.disturbance;
  if (d.disturbance_scale == 0.0 && d.disturbance_phase_deg == 0.0) return out;
  if (out.kind == DisturbanceKind::Paper)
    out = Disturbance::sinusoid(Vec3::Constant(0.5), std::numbers::pi * Vec3(1.0 / 5.0, 1.0 / 10.0, 1.0 / 20.0),
                                Vec3(0.0, std::numbers::pi / 2.0, 0.0));
  for (int k = 0; k < 3; ++k) {
    const double scale = 1.0 + rng.uniform(-1.0, 1.0) * d.disturbance_scale;
    const double shift = rng.uniform(-1.0, 1.0) * d.disturbance_phase_deg * kRadPerDeg;
    out.vector[k] *= scale;
    out.amplitude[k] *= scale;
    out.phase[k] += shift;
  }
  return out;
}

// The drawn plant, checked before it is simulated. Settings in their ranges
// keep it valid by construction, but a setting near the largest double
// (inertia_axis_deg = 1e308 overflows the axis rotation to NaN) does not:
// the run then gets status error with this reason, never a crash (the
// campaign's fault path, docs/montecarlo.md).
void checkDrawnPlant(const Problem& s, const DispersionSpec& d) {
  const Eigen::LLT<Mat3> llt(s.inertia_B);
  if (!s.inertia_B.allFinite() || llt.info() != Eigen::Success)
    throw DispersionError(fmt::format(
        "the drawn inertia is not a finite symmetric positive-definite matrix: reduce montecarlo.inertia_percent "
        "({:g}) or montecarlo.inertia_axis_deg ({:g})",
        d.inertia_percent, d.inertia_axis_deg));
  if (!s.initial.omega_BN_B.allFinite())
    throw DispersionError(
        fmt::format("the drawn initial rate is not finite: reduce montecarlo.omega_sigma ({:g})", d.omega_sigma));
  if (!s.disturbance.amplitude.allFinite() || !s.disturbance.vector.allFinite() || !s.disturbance.phase.allFinite())
    throw DispersionError(fmt::format(
        "the drawn disturbance is not finite: reduce montecarlo.disturbance_phase_deg ({:g})", d.disturbance_phase_deg));
}

}  // namespace

const char* toString(AttitudeDispersion d) {
  switch (d) {
    case AttitudeDispersion::Nominal: return "nominal";
    case AttitudeDispersion::Uniform: return "uniform";
    case AttitudeDispersion::Gaussian: return "gaussian";
  }
  return "nominal";
}

double epochOffset(const DispersionSpec& d, std::uint64_t seed, long k) {
  if (d.epoch_spread_s == 0.0) return 0.0;
  RunRng epoch(seed, static_cast<std::uint64_t>(k), kEpoch);
  return std::round(epoch.uniform(0.0, d.epoch_spread_s) * 1e9) / 1e9;
}

Problem disperse(const Problem& nominal_at_epoch, const DispersionSpec& d, std::uint64_t seed, long k) {
  // Everything below is drawn against the run's own sky.
  std::optional<Problem> moved;
  if (d.epoch_spread_s > 0.0 && nominal_at_epoch.sky) moved = atEpochOffset(nominal_at_epoch, epochOffset(d, seed, k));
  const Problem& nominal = moved ? *moved : nominal_at_epoch;
  Problem s = nominal;
  const auto run = static_cast<std::uint64_t>(k);
  RunRng desired(seed, run, kDesired), initial(seed, run, kInitial), rate(seed, run, kRate),
      inertia(seed, run, kInertia), dist(seed, run, kDisturbance), desired_rate(seed, run, kDesiredRate);
  s.reference = drawReference(nominal, d, desired, desired_rate);
  s.R_ND0 = s.reference.at(0.0).R_ND;
  s.omega_DN_D = s.reference.at(0.0).omega_DN_D;
  s.initial.R_NB = drawInitial(nominal, d, s.R_ND0, initial);
  s.initial.omega_BN_B = nominal.initial.omega_BN_B + gaussianVec(rate, d.omega_sigma);
  s.inertia_B = drawInertia(nominal, d, inertia);
  s.disturbance = drawDisturbance(nominal, d, dist);
  s.name = fmt::format("{} [mc run {}, seed {}]", nominal.name, k, seed);
  // The sensors draw from the run's own streams (docs/sensing.md, E7).
  s.sensing.seed = seed;
  s.sensing.run = run;
  checkDrawnPlant(s, d);
  resolveAutoLambda(s);
  return s;
}

}  // namespace keepout
