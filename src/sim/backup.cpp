// The backup filter's setup for a problem (docs/safety.md, S10, "The filter
// in the simulator"): the margins' rate bounds, the harbour search over the
// run, the defaults, the filter at t = 0 and the start's barrier.

#include "keepout/simulation/backup.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "keepout/simulation/environment.hpp"
#include "keepout/sky/constants.hpp"
#include "keepout/tolerances.hpp"

namespace keepout {

namespace {

// Bounds of the bodies' geocentric motion, 1900-2100 (docs/safety.md, "The
// harbour check"): the Earth's orbital speed is at most 30.29 km/s (at
// perihelion) and the Sun at least 1.4709e8 km away; the Moon's geocentric
// speed is at most 1.08 km/s (at perigee) and its distance at least
// 356,400 km. Each rounded outward.
constexpr double kSunSpeedMax_km_s = 30.4;
constexpr double kSunDistanceMin_km = 1.47e8;
constexpr double kMoonSpeedMax_km_s = 1.1;
constexpr double kMoonDistanceMin_km = 3.56e5;

/// The orbit's speed and radius bounds (zero without an orbit: the
/// spacecraft at the geocentre).
struct OrbitBounds {
  double v_max = 0.0;      // |dr/dt| [km/s]
  double r_min = 0.0;      // perigee radius [km]
  double r_max = 0.0;      // apogee radius [km]
  double vr_max = 0.0;     // |d|r|/dt| [km/s]
  double frame_rate = 0.0; // |dOmega/dt| + |domega/dt|: the perifocal frame's turn [rad/s]
};

OrbitBounds orbitBounds(const Problem& p) {
  OrbitBounds b;
  if (!p.sky || !p.sky->orbit()) return b;
  const sky::Orbit& o = *p.sky->orbit();
  const double a = o.semiMajorAxis_km(), e = o.eccentricity(), n = o.keplerMeanMotion_rad_s();
  // r(t) = R(Omega(t), omega(t)) r_P(M(t)): the ellipse's point moves at
  // |dr_P/dM| M_dot, at most n a sqrt((1+e)/(1-e)) M_dot / n, and the frame
  // turns at most |Omega_dot| + |omega_dot|.
  const double m_ratio = std::abs(o.meanAnomalyRate_rad_s()) / n;
  b.r_min = a * (1.0 - e);
  b.r_max = a * (1.0 + e);
  b.frame_rate = std::abs(o.raanRate_rad_s()) + std::abs(o.argpRate_rad_s());
  b.v_max = n * a * std::sqrt((1.0 + e) / (1.0 - e)) * m_ratio + b.r_max * b.frame_rate;
  // The radial speed of the ellipse is at most mu e / h = e sqrt(mu / (a (1 - e^2))).
  b.vr_max = e * std::sqrt(sky::kMuEarth / (a * (1.0 - e * e))) * m_ratio;
  return b;
}

/// Fibonacci point k of N on the unit sphere.
Vec3 fibonacci(int k, int N) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - (2.0 * k + 1.0) / N;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double a = golden * k;
  return {r * std::cos(a), r * std::sin(a), z};
}

/// The cones over the run at the check's samples: each cone's stated axis
/// and half-angle at t_k = min(k dt, duration).
struct SkySamples {
  std::vector<std::array<Vec3, kMaxCones>> axis;
  std::vector<std::array<double, kMaxCones>> theta;
  double dt = 0.0, t1 = 0.0;
  double wdot_max = 0.0;  // the largest |axis_rate_dot| seen [rad/s^2]

  int index(double t) const {
    if (t >= t1) return static_cast<int>(axis.size()) - 1;
    return static_cast<int>(std::lround(t / dt));
  }
};

SkySamples sampleSky(const Problem& p, double dt) {
  SkySamples s;
  s.dt = dt;
  s.t1 = p.sim.duration;
  const int count = static_cast<int>(std::ceil(s.t1 / dt)) + 1;
  s.axis.resize(static_cast<std::size_t>(count));
  s.theta.resize(static_cast<std::size_t>(count));
  Environment env(p);
  for (int k = 0; k < count; ++k) {  // count <= limits::kMaxHarbourSamples
    const double t = std::min(k * dt, s.t1);
    env.step(t);
    for (int i = 0; i < p.cones.size(); ++i) {
      const ConeMotion m = coneMotionOf(env.cones()[i]);
      s.axis[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = m.axis;
      s.theta[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = m.half_angle;
      s.wdot_max = std::max(s.wdot_max, m.axis_rate_dot.norm());
    }
  }
  return s;
}

HarbourClearance clearanceOf(const Problem& p, const SkySamples& s, const std::array<double, kMaxCones>& L,
                             const Vec3& d) {
  HarbourClearance out;
  out.d_N = d;
  out.clearance_rad = std::numeric_limits<double>::infinity();
  for (int i = 0; i < p.cones.size(); ++i) {
    const std::size_t ui = static_cast<std::size_t>(i);
    auto motion = [&](double t) {
      const int k = s.index(t);
      ConeMotion m;
      m.axis = s.axis[static_cast<std::size_t>(k)][ui];
      m.half_angle = s.theta[static_cast<std::size_t>(k)][ui];
      return m;
    };
    const HarbourCheck c = checkHarbour(d, p.cones[i].kind, motion, 0.0, s.t1, s.dt, L[ui]);
    if (c.clearance < out.clearance_rad) {
      out.clearance_rad = c.clearance;
      out.cone = i;
      out.t_worst_s = c.t_worst;
    }
  }
  return out;
}

/// The harbours after the best (S10, "The harbours"): each next the clear
/// candidate farthest from those kept (its least angle to them the
/// largest; the clearance breaks ties), at least kSeparation from each,
/// until limits::kMaxHarbours are kept or none is left. Spread over the
/// free sky, one of them is near any start, on a path the cones leave open.
void keepSpread(const std::vector<HarbourClearance>& checked, HarbourSearch& out) {
  out.kept[0] = out.best;
  out.n_kept = 1;
  while (out.n_kept < limits::kMaxHarbours) {  // at most kMaxHarbours - 1 passes
    const HarbourClearance* next = nullptr;
    double next_gap = 0.0;
    for (const HarbourClearance& c : checked) {
      if (!(c.clearance_rad >= out.required_rad)) continue;
      double gap = std::numeric_limits<double>::infinity();
      for (int k = 0; k < out.n_kept; ++k) gap = std::min(gap, angleBetween(c.d_N, out.kept[static_cast<std::size_t>(k)].d_N));
      if (gap < defaults::backup::kSeparation) continue;
      if (!next || gap > next_gap || (gap == next_gap && c.clearance_rad > next->clearance_rad)) {
        next = &c;
        next_gap = gap;
      }
    }
    if (!next) return;
    out.kept[static_cast<std::size_t>(out.n_kept++)] = *next;
  }
}

}  // namespace

double coneMarginRateBound(const Problem& p, int i) {
  const BodyBinding& b = p.cone_bodies[static_cast<std::size_t>(i)];
  if (!b.bound) return p.cones[i].axis_rate.norm() + std::abs(p.cones[i].half_angle_rate);
  const OrbitBounds o = orbitBounds(p);
  switch (b.body) {
    case sky::Body::Sun:  // |d((R_s - r)/|R_s - r|)/dt| <= |R_s' - r'| / |R_s - r|
      return (kSunSpeedMax_km_s + o.v_max) / (kSunDistanceMin_km - o.r_max);
    case sky::Body::Moon:
      return (kMoonSpeedMax_km_s + o.v_max) / (kMoonDistanceMin_km - o.r_max);
    case sky::Body::Earth: {
      // -r/|r| turns at |v_perp|/|r| <= v_max / r_min; rho_L = asin(R_E/|r|)
      // changes at R_E |r|' / (|r| sqrt(|r|^2 - R_E^2)).
      const double R = sky::kEarthRadius;
      return o.v_max / o.r_min + R * o.vr_max / (o.r_min * std::sqrt(o.r_min * o.r_min - R * R));
    }
  }
  return std::numeric_limits<double>::infinity();
}

ConeMotion coneMotionOf(const Cone& c) {
  const double sign = c.kind == ConstraintKind::KeepIn ? -1.0 : 1.0;
  ConeMotion m;
  m.axis = c.zoneAxis();
  m.axis_rate = c.axis_rate;
  m.axis_rate_dot = c.axis_rate_dot;
  m.half_angle = c.zoneHalfAngle();
  m.half_angle_rate = sign * c.half_angle_rate;
  m.half_angle_accel = sign * c.half_angle_accel;
  return m;
}

HarbourSearch searchHarbours(const Problem& p, const BackupFilterConfig& cfg, const std::vector<Vec3>& user_N) {
  HarbourSearch out;
  std::array<double, kMaxCones> L{};
  double L_max = 0.0;
  for (int i = 0; i < p.cones.size(); ++i) {
    L[static_cast<std::size_t>(i)] = coneMarginRateBound(p, i);
    L_max = std::max(L_max, L[static_cast<std::size_t>(i)]);
  }
  // Samples dt apart charge L dt / 2: at most tol::kHarbourSampleCharge.
  double dt = L_max > 0.0 ? 2.0 * tol::kHarbourSampleCharge / L_max : p.sim.duration;
  dt = std::max({dt, p.sim.duration / (limits::kMaxHarbourSamples - 2), tol::kHarbourMinStep});
  out.dt_s = dt;
  const SkySamples s = sampleSky(p, dt);
  // The prediction's charge at the horizon's end plus a control period (S10, "The prediction").
  const double span = cfg.horizon + p.sim.control_period;
  out.required_rad = cfg.terminal_half_angle + cfg.buffer_rad + tol::kHarbourMargin + tol::kSkyInterpolation +
                     0.5 * s.wdot_max * span * span + cfg.motion_jerk_bound * span * span * span / 6.0;
  std::vector<Vec3> candidates = user_N;
  if (user_N.empty()) {
    if (p.sky && p.sky->orbit()) {
      const sky::OrbitState x = p.sky->orbit()->at(0.0);
      const Vec3 n = x.r_N_km.cross(x.v_N_km_s).normalized();
      candidates.insert(candidates.end(), {n, -n});
    }
    for (int i = 0; i < p.cones.size(); ++i)
      if (!p.cone_bodies[static_cast<std::size_t>(i)].bound && p.cones[i].axis_rate != Vec3::Zero()) {
        const Vec3 k = p.cones[i].axis_rate.normalized();
        candidates.insert(candidates.end(), {k, -k});
      }
    for (int k = 0; k < limits::kHarbourGrid; ++k) candidates.push_back(fibonacci(k, limits::kHarbourGrid));
  }
  out.candidates = static_cast<int>(candidates.size());
  std::vector<HarbourClearance> checked;
  checked.reserve(candidates.size());
  for (const Vec3& d : candidates) checked.push_back(clearanceOf(p, s, L, d));
  for (const HarbourClearance& c : checked)
    if (c.clearance_rad > out.best.clearance_rad) out.best = c;
  if (!user_N.empty()) {
    for (const HarbourClearance& c : checked)
      if (c.clearance_rad >= out.required_rad && out.n_kept < limits::kMaxHarbours)
        out.kept[static_cast<std::size_t>(out.n_kept++)] = c;
    return out;
  }
  if (!(out.best.clearance_rad >= out.required_rad)) return out;
  keepSpread(checked, out);
  return out;
}

HarbourSearch researchHarbours(Problem& p) {
  BackupFilterConfig& cfg = *p.backup;
  std::vector<Vec3> given;
  if (p.backup_harbours_given)
    given.assign(cfg.harbours_N.begin(), cfg.harbours_N.begin() + cfg.n_harbours);
  HarbourSearch h = searchHarbours(p, cfg, given);  // not const: returned by move
  if (h.n_kept == 0) return h;
  cfg.n_harbours = h.n_kept;
  for (int k = 0; k < limits::kMaxHarbours; ++k)
    cfg.harbours_N[static_cast<std::size_t>(k)] =
        k < h.n_kept ? h.kept[static_cast<std::size_t>(k)].d_N : Vec3::Zero();
  return h;
}

double backupSlewTime(const Problem& p, const BackupFilterConfig& cfg) {
  Environment env(p);
  const Vec3& g = p.cones.boresight(0);
  const Vec3 k1 = g.unitOrthogonal(), k2 = g.cross(k1);
  double worst = 0.0;
  for (const Vec3& k : {k1, k2}) {
    BackupFilterConfig c = cfg;
    c.n_harbours = 1;
    c.harbours_N[0] = Eigen::AngleAxisd(defaults::backup::kWorstStartAngle, k) * g;
    c.horizon = c.step * limits::kBackupMaxSteps;
    const Result<BackupFilter> f = BackupFilter::make(c, env.cones(), p.inertia_B, brakingEnvelope(p));
    if (!f) return std::numeric_limits<double>::infinity();
    const BackupFilter::Evaluation ev = f.value().evaluate(0, AttitudeState{Mat3::Identity(), Vec3::Zero()}, 0.0);
    if (ev.steps >= limits::kBackupMaxSteps) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, ev.steps * c.step);
  }
  return worst;
}

BackupFilterConfig defaultBackupConfig(const Problem& p) {
  BackupFilterConfig cfg;
  const BrakingEnvelope env = brakingEnvelope(p);
  const double lambda_max = Eigen::SelfAdjointEigenSolver<Mat3>(p.inertia_B).eigenvalues().maxCoeff();
  const double U_b = cfg.torque_fraction * env.guaranteedBrake();
  const double a_b = cfg.saturation_knee * U_b / lambda_max;  // pi_H's unsaturated acceleration [rad/s^2]
  cfg.k_p = a_b / std::sin(defaults::backup::kSaturationAngle);
  cfg.k_d = 2.0 * std::sqrt(cfg.k_p);
  cfg.terminal_half_angle = defaults::backup::kTerminalHalfAngle;
  cfg.step = defaults::backup::kStep;
  // The hold: the torque is held over a control period T, so a row met at
  // t_k (dh/dt >= 0 at h = 0) lets the margin dip by at most |m''| T^2 / 2
  // before t_k + T, |m''| <= |omega'| + |omega|^2 + the sky's terms; the
  // buffer keeps a_max T^2 (twice |omega'|'s part) from every edge.
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Mat3>(p.inertia_B).eigenvalues().minCoeff();
  const double T = p.sim.control_period;
  cfg.buffer_rad = p.safety.buffer_rad + env.max_torque_B.norm() / lambda_min * T * T;
  cfg.motion_jerk_bound = defaults::backup::kMotionJerkBound;
  cfg.horizon = defaultBackupHorizon(p, cfg);
  return cfg;
}

double defaultBackupHorizon(const Problem& p, const BackupFilterConfig& cfg) {
  const double slew = backupSlewTime(p, cfg);
  const double steps = std::isfinite(slew) ? std::ceil(defaults::backup::kHorizonFactor * slew / cfg.step)
                                           : static_cast<double>(limits::kBackupMaxSteps);
  return std::clamp(steps, 1.0, static_cast<double>(limits::kBackupMaxSteps)) * cfg.step;
}

Result<BackupFilter> makeBackupFilter(const Problem& p) {
  if (!p.backup) return Error{ErrorCode::InvalidArgument, "the problem has no backup filter (Problem::backup)"};
  BackupFilterConfig cfg = *p.backup;
  const BrakingEnvelope env = brakingEnvelope(p);
  Vec3 H_N = Vec3::Zero();
  if (p.wheels) {
    // |H_N(t)| <= |H_N(0)| + d_bar t: the wheels exchange momentum with the
    // body only (their friction too), the disturbance changes it.
    const WheelArray& w = *p.wheels;
    const WheelVec h0 = w.momentum(w.initialSpeed(), p.initial.omega_BN_B);
    H_N = p.initial.R_NB * (p.inertia_B * p.initial.omega_BN_B + w.storedMomentumB(h0));
    cfg.momentum_bound = H_N.norm() + p.disturbance_bound * p.sim.duration;
  }
  Environment sky(p);
  Result<BackupFilter> f = BackupFilter::make(cfg, sky.cones(), p.inertia_B, env);
  if (f) f.value().setStoredMomentum(H_N);
  return f;
}

BackupStart backupStart(const Problem& p) {
  BackupStart out;
  Result<BackupFilter> made = makeBackupFilter(p);
  if (!made) return out;
  BackupFilter& f = made.value();
  // The cones hold their motion at t = 0 (makeBackupFilter). h is the
  // largest over the harbours, as apply() takes it when the first fails.
  out.h_rad = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < p.backup->n_harbours; ++k) {
    const BackupFilter::Evaluation ev = f.evaluate(k, p.initial, 0.0);
    if (ev.h > out.h_rad) {
      out.h_rad = ev.h;
      out.h_terminal_rad = ev.h_i[static_cast<std::size_t>(p.cones.size())];
      out.cone = ev.worst == p.cones.size() ? -1 : ev.worst;
      out.harbour = k;
    }
  }
  out.viable = out.h_rad >= 0.0;
  return out;
}

}  // namespace keepout
