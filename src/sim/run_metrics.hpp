#pragma once
// The run's record (summary.json, trajectory.csv): the cones' margins over
// every RK4 step (MarginTracker), the settle time (SettleGate), the reach
// time, the saturation and filter counts, the torque figures, the
// estimation metrics, the samples, the warnings and why a run stopped. The
// actuator adds what only it knows (Actuator::record, Actuator::finish).
//
// Lifecycle: construction from the Problem writes the summary's fixed
// fields and reserves the samples; step() at each control instant,
// observe() after each RK4 substep, finish() once. Allocation-free in the
// loop: the samples go into the reserve, and the warnings are written only
// where the run stops.

#include <algorithm>
#include <limits>

#include "keepout/simulation/actuator.hpp"
#include "keepout/simulation/environment.hpp"
#include "keepout/simulation/simulator.hpp"
#include "disturbance_source.hpp"
#include "law_stage.hpp"
#include "margin_tracker.hpp"
#include "settle_gate.hpp"
#include "state_estimator.hpp"

namespace keepout::sim {

/// What happened at control step k, for the record.
struct ControlInstant {
  long k;
  double t;                      // [s]
  const RigidState& x;           // the true state at t
  const AttitudeReference& ref;  // R_ND(t)
  const LawStep& law;
  const ActuatorOutput& act;
};

class RunMetrics {
 public:
  /// Writes into res; the problem, options and components must outlive it.
  RunMetrics(const Problem& p, const SimulationOptions& opt, SimulationResult& res, const Environment& env,
             const StateEstimator& est, const Actuator& act, const DisturbanceSource& dist);

  /// The true attitude at time t [s] against the environment's cones (t = 0
  /// and the end of every RK4 substep).
  void observe(double t, const RigidState& x) { margins_.observe(x.R_NB, t, env_.cones()); }

  /// At a control instant: the settle test, the sample, the counts.
  /// Returns whether the run ends here: the last step, or the law's domain
  /// left (its status is the run's, with a warning).
  bool step(const ControlInstant& c);

  /// The integration of [t, t + T] diverged to a non-finite state (RK4 step h) [s].
  void diverged(double t, double T, double h);

  /// The summary's run figures after k control steps.
  void finish(long k);

 private:
  // The estimate's error at t [deg], accumulated into the estimation metrics.
  double observeEstimate(const ControlInstant& c, const SensingLoop& s);
  void record(const ControlInstant& c, double est_err_deg);
  void count(const ControlInstant& c);
  void stopped(const ControlInstant& c);
  void finishMargins();

  const Problem& p_;
  const SimulationOptions& opt_;
  SimulationResult& res_;
  RunSummary& sum_;
  const Environment& env_;
  const StateEstimator& est_;
  const Actuator& act_;
  const DisturbanceSource& dist_;
  const long n_steps_;
  const double T_;      // control period [s]
  const double t_end_;  // [s]
  const bool has_S_;    // geometric-pd has no sliding variable (S = 0): no reach time
  const SettleGate settle_;
  MarginTracker margins_;
  long last_unsettled_ = -1;      // the last control step with error angle > settle_tol
  double err_deg_ = 0.0;          // the error angle at the last control instant [deg]
  Vec3 final_e_w_ = Vec3::Zero(); // the rate error there [rad/s]
  double min_barrier_ = std::numeric_limits<double>::infinity(); // [rad]
  double max_est_margin_ = 0.0;   // [rad]
  double est_err_sq_ = 0.0, est_err_max_ = 0.0;  // [deg^2], [deg]
  long n_est_ = 0;                // control instants with an estimate
  double blind_s_ = 0.0;          // the tracker's blind time: each blind epoch until the next, or the run's end [s]
  Vec3 tau_prev_ = Vec3::Zero();  // the applied torque of the previous control step [N*m]
  double torque_variation_ = 0.0; // sum of ||tau_k - tau_(k-1)|| [N*m]
};

// step() is always inlined and count() inline: they run at every control instant. As calls,
// step() and LawStage::step cost Example 1's run 3.6 % (docs/performance.md, "The simulator as components").
KEEPOUT_ALWAYS_INLINE bool RunMetrics::step(const ControlInstant& c) {
  const SensingLoop* s = est_.sensing();
  const double est_err_deg = s ? observeEstimate(c, *s) : 0.0;
  const ControlOutput& u = c.law.u;
  max_est_margin_ = std::max(max_est_margin_, c.law.est_margin_rad);
  if (c.law.filtered) min_barrier_ = std::min(min_barrier_, c.law.f.h_min);
  const bool ok = u.diag.status == DomainStatus::Ok;
  const bool last = c.k == n_steps_ || !ok;
  if (settle_.unsettled(c.ref.R_ND, c.x.R_NB, last, err_deg_)) last_unsettled_ = c.k;
  if (ok && has_S_ && !sum_.reach_time_s && u.diag.S.norm() <= kReachTol) sum_.reach_time_s = c.t;
  if (opt_.keep_trajectory && (c.k % p_.sim.output_every == 0 || last)) record(c, est_err_deg);
  // The last control instant's values are the final ones.
  sum_.final_delta_hat = c.law.z;
  final_e_w_ = u.diag.e_w;
  sum_.final_psi = u.diag.psi;
  if (!ok) {
    stopped(c);
    return true;
  }
  if (last) return true;
  count(c);
  return false;
}

inline void RunMetrics::count(const ControlInstant& c) {
  const SafetyStep& f = c.law.f;
  if (c.act.clipped || f.clipped) ++sum_.saturated_steps;
  if (c.act.torque_limited) ++sum_.wheel_torque_saturated_steps;
  if (c.act.speed_limited) ++sum_.wheel_speed_saturated_steps;
  if (f.active) ++sum_.filter_active_steps;
  if (f.infeasible) ++sum_.filter_infeasible_steps;
  const Vec3& tau = c.act.tau_B;
  const double tn = tau.norm();
  sum_.peak_torque_Nm = std::max(sum_.peak_torque_Nm, tau.cwiseAbs().maxCoeff());
  sum_.peak_torque_norm_Nm = std::max(sum_.peak_torque_norm_Nm, tn);
  sum_.effort_Nms += tn * T_;
  if (c.k > 0) torque_variation_ += (tau - tau_prev_).norm();
  tau_prev_ = tau;
}

}  // namespace keepout::sim
