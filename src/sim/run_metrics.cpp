#include "run_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "keepout/limits.hpp"

namespace keepout::sim {

RunMetrics::RunMetrics(const Problem& p, const SimulationOptions& opt, SimulationResult& res, const Environment& env,
                       const StateEstimator& est, const Actuator& act, const DisturbanceSource& dist)
    : p_(p),
      opt_(opt),
      res_(res),
      sum_(res.summary),
      env_(env),
      est_(est),
      act_(act),
      dist_(dist),
      n_steps_(p.sim.steps()),
      T_(p.sim.control_period),
      t_end_(static_cast<double>(p.sim.steps()) * p.sim.control_period),
      has_S_(p.controller.law != LawKind::GeometricPd),
      settle_(p.sim.settle_tol_deg) {
  sum_.scenario = p.name;
  sum_.law = p.controller.law;
  sum_.n_cones = p.cones.size();
  sum_.assumption3_holds = p.assumption3_holds;
  sum_.lambda = p.controller.ftsmc.lambda;
  sum_.lambda_smallest = p.controller.lambda_smallest;
  sum_.lambda_auto = p.controller.lambda_auto;
  sum_.bounds = computeBounds(p.controller.ftsmc, p.cones, p.initial.R_NB, p.R_ND0);
  sum_.warnings = p.warnings;
  sum_.viable_start = viableStart(p);
  sum_.filter = p.safety.enabled;
  sum_.n_wheels = p.wheels ? p.wheels->size() : 0;
  sum_.estimator = p.sensing.estimator;
  // The reserve is capped: a caller that keeps a longer trajectory grows it,
  // rather than asking for all of it up front (io's requireTrajectoryFits
  // refuses such runs at the boundary).
  if (opt.keep_trajectory)
    res.samples.reserve(static_cast<std::size_t>(
        std::min(static_cast<double>(p.sim.trajectoryRows()), limits::kMaxTrajectoryRows)));
}

double RunMetrics::observeEstimate(const ControlInstant& c, const SensingLoop& s) {
  const double err_deg = so3::angle(Mat3(est_.seen().R_NB.transpose() * c.x.R_NB)) * kRadToDeg;
  est_err_sq_ += err_deg * err_deg;
  ++n_est_;
  est_err_max_ = std::max(est_err_max_, err_deg);
  if (s.trackerBlind()) blind_s_ += std::min(s.trackerPeriod(), t_end_ - c.t);
  return err_deg;
}

void RunMetrics::record(const ControlInstant& c, double est_err_deg) {
  const ControlOutput& u = c.law.u;
  const SafetyStep& f = c.law.f;
  const RigidState& x = c.x;
  const ConeSet& cones = env_.cones();
  TrajectorySample s;
  s.t = c.t;
  s.q_NB = so3::toQuaternion(x.R_NB);
  s.omega_B = x.omega_BN_B;
  const Mat3 R_DB = c.ref.R_ND.transpose() * x.R_NB;
  s.tr_Re = R_DB.trace();
  s.err_angle_deg = so3::angle(R_DB) * kRadToDeg;
  s.psi = u.diag.psi;
  s.psi_x = u.diag.psi_x;
  s.e_w = u.diag.e_w;
  s.tau_nom = u.tau_B;
  s.tau_cmd = f.tau_B;
  s.filter_active = f.active;
  s.h_min = f.h_min;
  s.tau = c.act.tau_B;
  s.tau_d = dist_.at(c.t, x.R_NB);
  s.S = u.diag.S;
  s.delta_hat = c.law.z;
  s.status = u.diag.status;
  s.b_N = x.R_NB * cones.boresight();
  for (int k = 0; k < cones.sensorCount(); ++k) s.sensor_b_N[static_cast<std::size_t>(k)] = x.R_NB * cones.boresight(k);
  s.min_margin_deg = std::numeric_limits<double>::infinity();
  for (int i = 0; i < cones.size(); ++i) {
    s.margin_deg[static_cast<std::size_t>(i)] = cones.angularMargin(i, x.R_NB) * kRadToDeg;
    s.min_margin_deg = std::min(s.min_margin_deg, s.margin_deg[static_cast<std::size_t>(i)]);
  }
  act_.record(x, s);
  if (const SensingLoop* e = est_.sensing()) {
    s.est_err_deg = est_err_deg;
    s.bias_est_B = e->filter().bias();
    s.est_3sigma_deg = 3.0 * e->filter().attitudeSigmaMax() * kRadToDeg;
    s.tracker_valid = e->trackerValid();
    s.est_nees = e->filter().attitudeNees(x.R_NB);
  }
  res_.samples.push_back(s);
}

void RunMetrics::stopped(const ControlInstant& c) {
  const ControlOutput& u = c.law.u;
  sum_.status = u.diag.status;
  sum_.terminated_t_s = c.t;
  const std::string where = u.diag.cone >= 0 ? " (" + constraintLabel(p_, u.diag.cone) + ")" : "";
  sum_.warnings.push_back(fmt::format("run stopped at t = {:.6g} s: the {} left the domain of {}: {}{}", c.t,
                                      est_.sensing() ? "estimated state (what the law reads)" : "state",
                                      toString(sum_.law), toString(sum_.status), where));
}

// A diverged integration (a step too long for the scenario's dynamics)
// stops the run, so that no sample and no summary figure is computed from
// a non-finite state: the samples end at the last finite instant t.
void RunMetrics::diverged(double t, double T, double h) {
  sum_.status = DomainStatus::NonFinite;
  sum_.terminated_t_s = t + T;
  sum_.warnings.push_back(fmt::format(
      "run stopped at t = {:.6g} s: the integration of [{:.6g}, {:.6g}] s diverged to a non-finite state (RK4 "
      "step h = {:.6g} s); raise simulation.substeps or shorten simulation.control_period",
      t + T, t, t + T, h));
}

void RunMetrics::finish(long k) {
  sum_.steps = k;
  if (sum_.status == DomainStatus::Ok && last_unsettled_ < n_steps_)
    sum_.settle_time_s = static_cast<double>(last_unsettled_ + 1) * T_;
  sum_.final_err_angle_deg = err_deg_;
  sum_.final_ew_norm = final_e_w_.norm();
  // Total variation of the applied (piecewise-constant) torque over the
  // simulated time k T, per second.
  if (k > 0) sum_.chattering_Nm_per_s = torque_variation_ / (static_cast<double>(k) * T_);
  finishMargins();
  if (p_.safety.enabled && std::isfinite(min_barrier_)) sum_.min_barrier = min_barrier_;
  if (est_.sensing()) {
    sum_.est_err_rms_deg = std::sqrt(est_err_sq_ / static_cast<double>(n_est_));
    sum_.est_err_max_deg = est_err_max_;
    sum_.tracker_blind_s = blind_s_;
    if (p_.safety.enabled) sum_.max_estimation_margin_deg = max_est_margin_ * kRadToDeg;
  }
  act_.finish(sum_);
  if (sum_.saturated_steps > 0)
    sum_.warnings.push_back("actuator limit clipped the torque on " + std::to_string(sum_.saturated_steps) +
                            " control steps");
  if (sum_.wheel_speed_saturated_steps > 0)
    sum_.warnings.push_back(fmt::format("a wheel reached its speed limit on {} control steps: the wheels are "
                                        "saturated with momentum",
                                        sum_.wheel_speed_saturated_steps));
}

void RunMetrics::finishMargins() {
  const ConeSet& cones = env_.cones();
  if (cones.empty()) return;
  // The run's smallest margin is its cones' smallest; a tie goes to the first cone.
  double least = std::numeric_limits<double>::infinity(), t_least = 0.0;  // [rad], [s]
  for (int i = 0; i < cones.size(); ++i) {
    const auto [m, t_m] = margins_.coneMin(i, cones[i].half_angle);
    sum_.cone_min_margin_deg[static_cast<std::size_t>(i)] = m * kRadToDeg;
    sum_.cone_min_margin_t_s[static_cast<std::size_t>(i)] = t_m;
    if (m < least) {
      least = m;
      t_least = t_m;
      sum_.min_margin_cone = i;
    }
  }
  sum_.min_margin_deg = least * kRadToDeg;
  sum_.min_margin_t_s = t_least;
  sum_.violated = least <= 0.0;
}

}  // namespace keepout::sim
