#include "keepout/simulation/simulator.hpp"

#include <numbers>
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "keepout/control/law.hpp"
#include "keepout/dynamics/rigid_body.hpp"
#include "keepout/dynamics/reaction_wheels.hpp"
#include "keepout/limits.hpp"
#include "keepout/platform.hpp"
#include "keepout/simulation/checked.hpp"
#include "keepout/simulation/rk4.hpp"

namespace keepout {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Tracks each cone's smallest angular margin over every RK4 step. Cone i's
// margin, angle(y_i, b_i) - theta_i, falls as its cosine c_i = y_i . b_i
// rises (theta_i is fixed), so its smallest margin is at the step of its
// largest c_i: a step compares cosines only, keeping that step's c_i, time,
// boresight b_i and axis y_i, and the margins (an atan2 per cone) are taken
// from them once, at the end. The largest c_i orders the steps as the angle
// does to within the rounding of c_i (1.1e-16 / sin(phi) rad), and ties go
// to the earliest step and the lowest cone (docs/constraints.md, C6).
struct MarginTracker {
  const ConeSet& cones;
  ConeSet now;  // the cones at the last observed time, when their axes turn
  std::array<double, kMaxCones> c_max;  // each cone's largest c_i so far [-]
  std::array<double, kMaxCones> t_c_max{};  // ... and its time [s]
  std::array<Vec3, kMaxCones> b_c_max;  // ... and its boresight b_i [-]
  std::array<Vec3, kMaxCones> y_c_max;  // ... and its axis y_i [-]

  explicit MarginTracker(const ConeSet& c) : cones(c) { c_max.fill(-INFINITY); }

  void observe(const Mat3& R_NB, double t) {
    if (cones.moving()) now = cones.atTime(t);
    const ConeSet& set = cones.moving() ? now : cones;
    std::array<Vec3, kMaxSensors> b_N;  // each sensor's boresight, inertial frame
    for (int k = 0; k < set.sensorCount(); ++k) b_N[static_cast<std::size_t>(k)] = R_NB * set.boresight(k);
    for (int i = 0; i < set.size(); ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const Vec3& b = b_N[static_cast<std::size_t>(set[i].sensor)];
      const double c = set[i].axis.dot(b);
      if (c > c_max[ui]) {
        c_max[ui] = c;
        t_c_max[ui] = t;
        b_c_max[ui] = b;
        y_c_max[ui] = set[i].axis;
      }
    }
  }

  /// Cone i's smallest angular margin [rad] and its time [s].
  std::pair<double, double> coneMin(int i) const {
    const std::size_t ui = static_cast<std::size_t>(i);
    return {angleBetween(y_c_max[ui], b_c_max[ui]) - cones[i].half_angle, t_c_max[ui]};  // angularMarginOf's form
  }
};

// Whether the error angle so3::angle(R_DB) [deg] exceeds settle_tol, with
// the atan2 taken only when the cosine of the angle, c = (tr R_DB - 1)/2,
// is within kSlack of cos(settle_tol): outside that band the comparison of
// c decides it (|d acos/dc| >= 1 leaves a gap of kSlack rad, against ~1e-16
// of rounding), with the same answer. A tolerance of pi or more is always
// decided by the atan2.
class SettleGate {
 public:
  explicit SettleGate(double tol_deg) : tol_deg_(tol_deg) {
    const double tol_rad = tol_deg / kRadToDeg;
    gated_ = tol_rad >= 0.0 && tol_rad < std::numbers::pi - 1e-6;
    cos_tol_ = std::cos(tol_rad);
  }
  /// Whether the angle of R_DB = R_ND^T R_NB exceeds the tolerance. With
  /// exact (the last step), err_deg is always the atan2 angle [deg];
  /// otherwise only when it was needed. The gate's trace is the sum of the
  /// entrywise products, tr(R_ND^T R_NB), without forming the product.
  bool unsettled(const Mat3& R_ND, const Mat3& R_NB, bool exact, double& err_deg) const {
    if (gated_ && !exact) {
      const double c = 0.5 * (R_ND.cwiseProduct(R_NB).sum() - 1.0);
      if (c < cos_tol_ - kSlack) return true;
      if (c > cos_tol_ + kSlack) return false;
    }
    err_deg = so3::angle(Mat3(R_ND.transpose() * R_NB)) * kRadToDeg;
    return err_deg > tol_deg_;
  }

 private:
  static constexpr double kSlack = 1e-9;
  double tol_deg_;
  double cos_tol_ = 1.0;
  bool gated_ = false;
};

// The wheels between the filter and the body (docs/actuators.md): their
// momentum h, and this period's net torques a = u + f.
struct WheelLoop {
  const WheelArray& w;
  WheelVec h;  // absolute axial momenta [N*m*s]
  WheelVec a;  // held net axial torques [N*m]
  Vec3 H_N0 = Vec3::Zero();
  double max_speed = 0.0;    // [rad/s]
  double max_drift = 0.0;    // [N*m*s]

  Vec3 momentumN(const RigidBody& body, const RigidState& x) const {
    return x.R_NB * (body.inertia() * x.omega_BN_B + w.storedMomentumB(h));
  }
  void observe(const RigidBody& body, const RigidState& x) {
    max_speed = std::max(max_speed, w.speed(h, x.omega_BN_B).cwiseAbs().maxCoeff());
    max_drift = std::max(max_drift, (momentumN(body, x) - H_N0).norm());
  }
};

// The reference R_ND(t). A static reference (holds only, as in the paper's
// examples) is the same at every instant, bit for bit: it is evaluated once,
// for the control instants and the internal state's RK4 stages alike. Always
// inlined: out of line, the loop's copy of the reference went through a
// call, and the 1 kHz run took 10 % longer.
class ReferenceSource {
 public:
  explicit ReferenceSource(const Problem& p) : p_(p), static_(p.reference.isStatic()), ref0_(p.referenceAt(0.0)) {}
  KEEPOUT_ALWAYS_INLINE AttitudeReference operator()(double t) const { return static_ ? ref0_ : p_.referenceAt(t); }

 private:
  const Problem& p_;
  bool static_;
  AttitudeReference ref0_;
};

TrajectorySample makeSample(const Problem& sc, double t, const RigidState& x, const Mat3& R_ND,
                            const ControlOutput& u, const SafetyStep& f, const Vec3& tau, const Vec3& tau_d,
                            const Vec3& delta_hat, const RigidBody& body, const WheelLoop* wl) {
  TrajectorySample s;
  s.t = t;
  s.q_NB = so3::toQuaternion(x.R_NB);
  s.omega_B = x.omega_BN_B;
  const Mat3 R_DB = R_ND.transpose() * x.R_NB;
  s.tr_Re = R_DB.trace();
  s.err_angle_deg = so3::angle(R_DB) * kRadToDeg;
  s.psi = u.diag.psi;
  s.psi_x = u.diag.psi_x;
  s.e_w = u.diag.e_w;
  s.tau_nom = u.tau_B;
  s.tau_cmd = f.tau_B;
  s.filter_active = f.active;
  s.h_min = f.h_min;
  s.tau = tau;
  s.tau_d = tau_d;
  s.S = u.diag.S;
  s.delta_hat = delta_hat;
  s.status = u.diag.status;
  s.b_N = x.R_NB * sc.cones.boresight();
  for (int k = 0; k < sc.cones.sensorCount(); ++k) s.sensor_b_N[static_cast<std::size_t>(k)] = x.R_NB * sc.cones.boresight(k);
  s.min_margin_deg = INFINITY;
  const ConeSet at_t = sc.cones.moving() ? sc.cones.atTime(t) : ConeSet();
  const ConeSet& cones = sc.cones.moving() ? at_t : sc.cones;
  for (int i = 0; i < cones.size(); ++i) {
    s.margin_deg[static_cast<std::size_t>(i)] = cones.angularMargin(i, x.R_NB) * kRadToDeg;
    s.min_margin_deg = std::min(s.min_margin_deg, s.margin_deg[static_cast<std::size_t>(i)]);
  }
  if (wl) {
    const WheelVec Om = wl->w.speed(wl->h, x.omega_BN_B);
    for (int i = 0; i < wl->w.size(); ++i) {
      s.wheel_speed[static_cast<std::size_t>(i)] = Om[i];
      s.wheel_torque[static_cast<std::size_t>(i)] = wl->a[i];
    }
    s.H_N = wl->momentumN(body, x);
  }
  return s;
}

}  // namespace

SimulationResult simulate(const Problem& sc, const SimulationOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult res;
  RunSummary& sum = res.summary;
  sum.scenario = sc.name;
  sum.law = sc.controller.law;
  sum.n_cones = sc.cones.size();
  sum.assumption3_holds = sc.assumption3_holds;
  sum.lambda = sc.controller.ftsmc.lambda;
  sum.lambda_smallest = sc.controller.lambda_smallest;
  sum.lambda_auto = sc.controller.lambda_auto;
  sum.bounds = computeBounds(sc.controller.ftsmc, sc.cones, sc.initial.R_NB, sc.R_ND0);
  sum.warnings = sc.warnings;
  sum.viable_start = viableStart(sc);
  sum.filter = sc.safety.enabled;
  sum.n_wheels = sc.wheels ? sc.wheels->size() : 0;
  sum.estimator = sc.sensing.estimator;

  const RigidBody body = RigidBody::fromInertia(sc.inertia_B);
  // The gravity gradient acts on the whole mass distribution: the wheels locked.
  Disturbance dist = sc.disturbance;
  if (dist.gravity_gradient)
    dist.gravity_gradient->inertia_B = sc.inertia_B + (sc.wheels ? sc.wheels->spinInertiaB() : Mat3::Zero());
  const std::unique_ptr<AttitudeController> ctrl = makeController(sc.controller, sc.cones);
  // The safety filter sits between the law and the actuator (docs/safety.md).
  // With controller.scalar = "float" it runs in float too, as the law does:
  // the two are what a single-precision flight build runs (docs/precision.md).
  std::optional<SafetyFilter> filter;
  std::optional<SafetyFilterT<float>> filter_float;
  constexpr const char* kFilterKey = "safety.filter = \"cbf\"";
  if (sc.safety.enabled && sc.controller.scalar == ScalarKind::Float)
    filter_float = checked(
        SafetyFilterT<float>::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period),
        kFilterKey);
  else if (sc.safety.enabled)
    filter = checked(SafetyFilter::make(sc.safety, sc.cones, sc.inertia_B, brakingEnvelope(sc), sc.sim.control_period),
                     kFilterKey);
  const auto applyFilter = [&](const AttitudeState& s, const Vec3& tau_nom_B, double h_w) {
    if (filter) return filter->apply(s, tau_nom_B, h_w);
    return filter_float->apply(s.cast<float>(), tau_nom_B.cast<float>(), static_cast<float>(h_w)).cast<double>();
  };
  double min_barrier = INFINITY;
  // What the law reads (docs/sensing.md): the truth, or the MEKF's estimate
  // from the run's gyro and tracker.
  std::optional<SensingLoop> sensing;
  if (sc.sensing.estimated()) sensing.emplace(sc.sensing, sc.initial.R_NB, sc.initial.omega_BN_B, sc.sim.control_period);
  AttitudeState seen;   // the state the law and the filter read at the control instant
  double t_ctrl = 0.0;  // the last control instant [s]
  const ReferenceSource referenceAt(sc);
  // The law's internal state (kulumani-lee's delta_hat) is integrated with
  // the plant by the same RK4 stages; the torque uses its value at the
  // control instant and is held over the period. With an estimator its rate
  // reads what the flight computer knows between two control instants: the
  // estimate dead-reckoned with its rate (E7).
  const bool has_z = ctrl->hasInternalState();
  const auto z_rate = [&](const Mat3& R_NB, const Vec3& w_B, const Vec3& z, double ts) {
    if (sensing)
      return ctrl->internalStateRate(AttitudeState{sensing->predicted(ts - t_ctrl), seen.omega_BN_B}, z,
                                     referenceAt(ts), ts);
    return ctrl->internalStateRate(AttitudeState{R_NB, w_B}, z, referenceAt(ts), ts);
  };
  // The filter's buffer: the configured beta, plus the estimation margin
  // (E9) each step with an estimator.
  const double brake = brakingEnvelope(sc).guaranteedBrake();
  double max_est_margin = 0.0;  // [rad]
  // The commands in flight (E10): the one applied at step k was computed
  // at step k - delay_steps; zero torque before the first arrives.
  const int delay = sc.sensing.delay_steps;
  std::array<Vec3, limits::kMaxDelaySteps + 1> in_flight;
  in_flight.fill(Vec3::Zero());
  const double quantum = sc.sensing.torque_quantum;
  const auto quantise = [quantum](const auto& v) {
    using V = std::decay_t<decltype(v)>;
    return quantum > 0.0 ? V((v.array() / quantum).round() * quantum) : v;
  };
  double est_err_sq = 0.0, est_err_max = 0.0;  // [deg^2], [deg]
  long n_est = 0;                              // control instants with an estimate
  double blind_s = 0.0;  // the tracker's blind time [s]: each blind epoch until the next, or the run's end
  const double t_end = static_cast<double>(sc.sim.steps()) * sc.sim.control_period;
  const int per_gyro = sc.sim.substeps / sc.sensing.gyro_per_period;  // RK4 steps per gyro interval
  // geometric-pd has no sliding variable (S = 0): no reach time.
  const bool has_S = sc.controller.law != LawKind::GeometricPd;

  const long n_steps = sc.sim.steps();
  const double T = sc.sim.control_period;
  const int substeps = sc.sim.substeps;
  const double h = T / substeps;
  const double settle_tol = sc.sim.settle_tol_deg;
  // The reserve is capped: a caller that keeps a longer trajectory grows it,
  // rather than asking for all of it up front (io's requireTrajectoryFits
  // refuses such runs at the boundary).
  if (opt.keep_trajectory)
    res.samples.reserve(static_cast<std::size_t>(
        std::min(static_cast<double>(sc.sim.trajectoryRows()), limits::kMaxTrajectoryRows)));

  RigidState x{sc.initial.R_NB, sc.initial.omega_BN_B};
  MarginTracker margins{sc.cones};
  margins.observe(x.R_NB, 0.0);
  std::optional<WheelLoop> wl;
  if (sc.wheels) {
    wl.emplace(WheelLoop{*sc.wheels, sc.wheels->momentum(sc.wheels->initialSpeed(), x.omega_BN_B),
                         WheelVec::Zero(sc.wheels->size())});
    wl->H_N0 = wl->momentumN(body, x);
    wl->observe(body, x);
  }

  long last_unsettled = -1;  // last control step with error angle > settle_tol
  long k = 0;
  ControlOutput u;
  double err_deg = 0.0;  // the error angle at the last control instant [deg]
  const SettleGate settle(settle_tol);
  DisturbanceSampler stages(dist, h);  // next(): one sincos per 64 steps
  Vec3 tau_prev = Vec3::Zero();  // applied torque of the previous control step
  double torque_variation = 0.0; // sum of ||tau_k - tau_(k-1)|| [N*m]
  const long progress_every = std::max(1L, n_steps / 100);
  for (;; ++k) {
    const double t = static_cast<double>(k) * T;
    const AttitudeReference ref = referenceAt(t);
    t_ctrl = t;
    seen = AttitudeState{x.R_NB, x.omega_BN_B};
    double est_err_deg = 0.0;  // [deg]
    if (sensing) {
      const Estimate e = sensing->atControl(k, x.R_NB);
      seen = AttitudeState{e.R_NB, e.omega_BN_B};
      est_err_deg = so3::angle(Mat3(e.R_NB.transpose() * x.R_NB)) * kRadToDeg;
      est_err_sq += est_err_deg * est_err_deg;
      ++n_est;
      est_err_max = std::max(est_err_max, est_err_deg);
      if (sensing->trackerBlind()) blind_s += std::min(sensing->trackerPeriod(), t_end - t);
      if (filter || filter_float) {
        const double m = sensing->estimationMargin(sc.inertia_B, brake);
        max_est_margin = std::max(max_est_margin, m);
        if (filter) filter->setBuffer(sc.safety.buffer_rad + m);
        if (filter_float) filter_float->setBuffer(static_cast<float>(sc.safety.buffer_rad + m));
      }
    }
    u = ctrl->update(seen, ref, t);
    const Vec3 z = ctrl->internalState();
    bool clipped = false;
    SafetyStep f;
    f.tau_B = u.tau_B;
    const Vec3 Gh = wl ? wl->w.storedMomentumB(wl->h) : Vec3::Zero();  // the wheels' momentum at t [N*m*s]
    if ((filter || filter_float) && u.diag.status == DomainStatus::Ok) {
      if (wl) {
        // With wheels the filter shapes the reaction torque -G u = tau +
        // omega x G h; the gyroscopic part does no work (docs/safety.md).
        const Vec3 gyro = seen.omega_BN_B.cross(Gh);
        f = applyFilter(seen, Vec3(u.tau_B + gyro), Gh.norm());
        f.tau_B = f.active || f.clipped ? Vec3(f.tau_B - gyro) : u.tau_B;
      } else {
        f = applyFilter(seen, u.tau_B, 0.0);
      }
      min_barrier = std::min(min_barrier, f.h_min);
    }
    Vec3 cmd_B = f.tau_B;  // the command that reaches the actuator at t [N*m]
    if (delay > 0) {
      in_flight[static_cast<std::size_t>(k % (delay + 1))] = cmd_B;
      cmd_B = in_flight[static_cast<std::size_t>((k + 1) % (delay + 1))];
    }
    Vec3 tau;  // what the body receives at t [N*m]
    Vec3 tau_hold = Vec3::Zero();  // held over the period: the box's output, or -G a with wheels
    StoredMomentum stored;
    bool torque_limited = false, speed_limited = false;  // a wheel limit bound this step
    if (wl) {
      const WheelArray& w = wl->w;
      const WheelVec Om = w.speed(wl->h, x.omega_BN_B);
      const WheelVec fr = w.friction(Om, T);
      const WheelCommand cmd = allocateWheels(w, cmd_B, x.omega_BN_B, wl->h, Om, fr, T);
      WheelLimitFlags lim;
      wl->a = w.limit(quantise(cmd.u), Om, fr, T, &lim) + fr;
      torque_limited = cmd.flags.torque || lim.torque;
      speed_limited = cmd.flags.speed || lim.speed;
      clipped = torque_limited || speed_limited;
      tau_hold = -(w.axes() * wl->a);
      tau = tau_hold - x.omega_BN_B.cross(Gh);  // tau_w of (W1) at t
      stored = StoredMomentum{Gh, w.axes() * wl->a, true};
    } else {
      tau = saturate(quantise(cmd_B), sc.actuator, clipped);
      tau_hold = tau;
    }
    clipped = clipped || f.clipped;
    const bool ok = u.diag.status == DomainStatus::Ok;
    const bool last = k == n_steps || !ok;
    if (settle.unsettled(ref.R_ND, x.R_NB, last, err_deg)) last_unsettled = k;
    if (ok && has_S && !sum.reach_time_s && u.diag.S.norm() <= kReachTol) sum.reach_time_s = t;
    if (opt.keep_trajectory && (k % sc.sim.output_every == 0 || last)) {
      res.samples.push_back(makeSample(sc, t, x, ref.R_ND, u, f, tau, dist.at(t, x.R_NB), z, body, wl ? &*wl : nullptr));
      if (sensing) {
        TrajectorySample& s = res.samples.back();
        s.est_err_deg = est_err_deg;
        s.bias_est_B = sensing->filter().bias();
        s.est_3sigma_deg = 3.0 * sensing->filter().attitudeSigmaMax() * kRadToDeg;
        s.tracker_valid = sensing->trackerValid();
        s.est_nees = sensing->filter().attitudeNees(x.R_NB);
      }
    }
    sum.final_delta_hat = z;  // the last control instant's value is the final one
    if (!ok) {
      sum.status = u.diag.status;
      sum.terminated_t_s = t;
      std::string where = u.diag.cone >= 0 ? " (" + constraintLabel(sc, u.diag.cone) + ")" : "";
      sum.warnings.push_back(fmt::format("run stopped at t = {:.6g} s: the {} left the domain of {}: {}{}", t,
                                         sensing ? "estimated state (what the law reads)" : "state",
                                         toString(sum.law), toString(sum.status), where));
      break;
    }
    if (last) break;
    if (clipped) ++sum.saturated_steps;
    if (torque_limited) ++sum.wheel_torque_saturated_steps;
    if (speed_limited) ++sum.wheel_speed_saturated_steps;
    if (f.active) ++sum.filter_active_steps;
    if (f.infeasible) ++sum.filter_infeasible_steps;
    const double tn = tau.norm();
    sum.peak_torque_Nm = std::max(sum.peak_torque_Nm, tau.cwiseAbs().maxCoeff());
    sum.peak_torque_norm_Nm = std::max(sum.peak_torque_norm_Nm, tn);
    sum.effort_Nms += tn * T;
    if (k > 0) torque_variation += (tau - tau_prev).norm();
    tau_prev = tau;
    Vec3 z_next = z;
    Mat3 R_gyro0 = x.R_NB;  // the attitude at the start of the gyro's interval
    for (int j = 0; j < substeps; ++j) {
      const double ts = t + j * h;
      const StageTorques td = stages.next(ts);
      x = has_z ? rk4StepAugmented(body, x, tau_hold, dist, td, ts, h, z_next, z_rate, stored)
                : rk4Step(body, x, tau_hold, dist, td, ts, h, stored);
      margins.observe(x.R_NB, ts + h);
      if (sensing && (j + 1) % per_gyro == 0) {
        sensing->gyroInterval(R_gyro0, x.R_NB);
        R_gyro0 = x.R_NB;
      }
      if (wl) {
        wl->h += h * wl->a;  // exact: a is held over the period
        stored.h_B = wl->w.storedMomentumB(wl->h);
        wl->observe(body, x);
      }
    }
    if (has_z) ctrl->setInternalState(z_next);
    // A diverged integration (a step too long for the scenario's dynamics)
    // stops here, so that no sample and no summary figure is computed from
    // a non-finite state: the samples end at the last finite instant t.
    if (!allCoeffsFinite(x.R_NB, x.omega_BN_B, z_next) || (wl && !allCoeffsFinite(wl->h))) {
      ++k;
      sum.status = DomainStatus::NonFinite;
      sum.terminated_t_s = t + T;
      sum.warnings.push_back(fmt::format(
          "run stopped at t = {:.6g} s: the integration of [{:.6g}, {:.6g}] s diverged to a non-finite state (RK4 "
          "step h = {:.6g} s); raise simulation.substeps or shorten simulation.control_period",
          t + T, t, t + T, h));
      break;
    }
    if (opt.progress && k % progress_every == 0) opt.progress(static_cast<double>(k) / n_steps);
  }
  sum.steps = k;
  if (sum.status == DomainStatus::Ok && last_unsettled < n_steps)
    sum.settle_time_s = static_cast<double>(last_unsettled + 1) * T;
  sum.final_err_angle_deg = err_deg;
  sum.final_ew_norm = u.diag.e_w.norm();
  sum.final_psi = u.diag.psi;
  // Total variation of the applied (piecewise-constant) torque over the
  // simulated time k T, per second.
  if (k > 0) sum.chattering_Nm_per_s = torque_variation / (static_cast<double>(k) * T);
  if (!sc.cones.empty()) {
    // The run's smallest margin is its cones' smallest; a tie goes to the first cone.
    double least = INFINITY, t_least = 0.0;  // [rad], [s]
    for (int i = 0; i < sc.cones.size(); ++i) {
      const auto [m, t_m] = margins.coneMin(i);
      sum.cone_min_margin_deg[static_cast<std::size_t>(i)] = m * kRadToDeg;
      sum.cone_min_margin_t_s[static_cast<std::size_t>(i)] = t_m;
      if (m < least) {
        least = m;
        t_least = t_m;
        sum.min_margin_cone = i;
      }
    }
    sum.min_margin_deg = least * kRadToDeg;
    sum.min_margin_t_s = t_least;
    sum.violated = least <= 0.0;
  }
  if ((filter || filter_float) && std::isfinite(min_barrier)) sum.min_barrier = min_barrier;
  if (sensing) {
    sum.est_err_rms_deg = std::sqrt(est_err_sq / static_cast<double>(n_est));
    sum.est_err_max_deg = est_err_max;
    sum.tracker_blind_s = blind_s;
    if (filter || filter_float) sum.max_estimation_margin_deg = max_est_margin * kRadToDeg;
  }
  if (wl) {
    sum.max_wheel_speed_rpm = wl->max_speed * 30.0 / std::numbers::pi;
    sum.momentum_drift_Nms = wl->max_drift;
  }
  if (sum.saturated_steps > 0)
    sum.warnings.push_back("actuator limit clipped the torque on " + std::to_string(sum.saturated_steps) +
                           " control steps");
  if (sum.wheel_speed_saturated_steps > 0)
    sum.warnings.push_back(fmt::format("a wheel reached its speed limit on {} control steps: the wheels are "
                                       "saturated with momentum",
                                       sum.wheel_speed_saturated_steps));
  if (opt.progress) opt.progress(1.0);
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace keepout
