#pragma once
// The flight computer's control step: the law, and the braking-aware safety
// filter between it and the actuator (docs/safety.md), in the law's scalar:
// with controller.scalar = "float" both run in float, as a single-precision
// flight build runs them (docs/precision.md). With an estimator the filter's
// buffer grows by the estimation margin each step (E9); with an actuator that
// keeps momentum in the body (wheels) it shapes the reaction torque (S8).
// The law's internal state, when it has one, is integrated by the plant
// with the rate given here.
//
// Lifecycle: construction from the Problem leaves the law at its initial
// condition; reset() returns there; step() at each control instant and
// endPeriod() after the period's RK4 substeps. Allocation-free after
// construction.

#include <memory>
#include <optional>

#include "keepout/control/law.hpp"
#include "keepout/control/safety_filter.hpp"
#include "keepout/simulation/problem.hpp"
#include "keepout/simulation/rk4.hpp"
#include "reference_source.hpp"
#include "state_estimator.hpp"

namespace keepout::sim {

/// The control step's outputs at t.
struct LawStep {
  ControlOutput u;               // the law's
  SafetyStep f;                  // the filter's; f.tau_B is the command (u.tau_B when the filter did not run)
  bool filtered = false;         // the filter ran (it is on and u's status is Ok)
  double est_margin_rad = 0.0;   // the estimation margin added to the filter's buffer (E9); 0 without [rad]
  Vec3 z = Vec3::Zero();         // the law's internal state at t (zero without) [N*m]
};

/// The safety filter in the law's scalar, or none; with moving cones the
/// backup-set filter (S10, double only: the loader refuses float).
class FilterStage {
 public:
  explicit FilterStage(const Problem& p);
  bool on() const { return d_ || f_ || b_; }
  bool backup() const { return b_.has_value(); }
  void reset() {
    if (b_) b_->reset();
  }
  /// beta, the angle kept from every cone edge [rad], rounded to the filter's scalar.
  void setBuffer(double buffer_rad);
  /// SafetyFilterT::apply in the filter's scalar, widened back. Domain: on().
  SafetyStep apply(const AttitudeState& x, const Vec3& tau_nom_B, double h_w) const {
    if (d_) return d_->apply(x, tau_nom_B, h_w);
    return f_->apply(x.cast<float>(), tau_nom_B.cast<float>(), static_cast<float>(h_w)).cast<double>();
  }
  /// The backup filter's step at t: each moving cone of cones_N (the
  /// Environment's at t) to the filter, the system's momentum H_N with
  /// wheels, then apply(); its answer in SafetyStep's terms (h_min = h,
  /// infeasible = the backup's torque applied). Domain: backup().
  SafetyStep applyBackup(const AttitudeState& x, const Vec3& tau_nom_B, const ConeSet& cones_N, double t,
                         const Vec3& H_N);

 private:
  std::optional<BackupFilter> b_;
  std::array<bool, kMaxCones> moves_{};  // cone i moves: its motion goes to the backup filter each step
  int n_cones_ = 0;
  std::optional<SafetyFilter> d_;
  std::optional<SafetyFilterT<float>> f_;
};

/// dz/dt of the law's internal state at an RK4 stage. With an estimator it
/// reads what the flight computer knows between two control instants: the
/// estimate dead-reckoned with its rate (E7).
struct InternalStateRate {
  const AttitudeController& law;
  const StateEstimator& est;
  const ReferenceSource& reference;
  double t_ctrl;  // the last control instant [s]

  Vec3 operator()(const Mat3& R_NB, const Vec3& omega_B, const Vec3& z, double ts) const {
    if (const SensingLoop* s = est.sensing())
      return law.internalStateRate(AttitudeState{s->predicted(ts - t_ctrl), est.seen().omega_BN_B}, z,
                                   reference(ts), ts);
    return law.internalStateRate(AttitudeState{R_NB, omega_B}, z, reference(ts), ts);
  }
};

class LawStage {
 public:
  /// The problem, the estimator and the reference must outlive it.
  LawStage(const Problem& p, const StateEstimator& est, const ReferenceSource& reference);

  void reset();

  /// At control instant t: the law at the state it reads and the
  /// reference, then the filter; stored is the actuator's momentum inside
  /// the body at t (Actuator::stored()). cones_N are the constraints at t
  /// (Environment::cones()), held over the period.
  LawStep step(const AttitudeState& seen, const AttitudeReference& ref, const ConeSet& cones_N, double t,
               const StoredMomentum& stored);

  /// The internal state the plant integrates over the period, from the
  /// last step's z; null when the law has none.
  Vec3* integrated() { return has_z_ ? &z_next_ : nullptr; }
  InternalStateRate rate() const { return {*ctrl_, est_, reference_, t_ctrl_}; }
  /// After the period's substeps: the integrated internal state back into the law.
  void endPeriod() {
    if (has_z_) ctrl_->setInternalState(z_next_);
  }
  /// Whether the integrated internal state is finite.
  bool finite() const { return allCoeffsFinite(z_next_); }
  bool filterOn() const { return filter_.on(); }

 private:
  const Problem& p_;
  const StateEstimator& est_;
  const ReferenceSource& reference_;
  std::unique_ptr<AttitudeController> ctrl_;
  FilterStage filter_;
  double brake_;      // the envelope's guaranteed brake U_bar - d_bar, for the estimation margin [N*m]
  bool has_z_;
  bool sky_cones_;                   // some cone is bound to a body: the law is fed the cones at t
  double t_ctrl_ = 0.0;              // [s]
  Vec3 z_next_ = Vec3::Zero();       // the internal state as the plant integrates it
};

// Always inlined: it runs at every control instant, and compiled as a call
// (plain `inline`) it and RunMetrics::step cost Example 1's run 3.6 %. The law's output is built in
// place (the return slot of update() is the step's own u): assigned into a
// member instead, it went through a copy on the chain from the state to the
// torque, and Example 1's run took 5 % longer (docs/performance.md, "The
// simulator as components").
KEEPOUT_ALWAYS_INLINE LawStep LawStage::step(const AttitudeState& seen, const AttitudeReference& ref,
                              const ConeSet& cones_N, double t, const StoredMomentum& stored) {
  t_ctrl_ = t;
  // The law reads the sky's cones where they are at t, with their rates
  // (setCones; docs/theory.md, T35). Cones that only turn at a constant
  // axis_rate need no feeding: the law turns them itself from t = 0, as
  // before the sky (bit for bit). A validated problem's cones keep the
  // law's shape, so the call cannot be refused. With moving cones the
  // filter is the backup one, fed the cones at t too (applyBackup).
  if (sky_cones_) (void)ctrl_->setCones(cones_N, t);
  double est_margin_rad = 0.0;
  if (const SensingLoop* s = est_.sensing(); s && filter_.on()) {
    est_margin_rad = s->estimationMargin(p_.inertia_B, brake_);
    filter_.setBuffer(p_.safety.buffer_rad + est_margin_rad);
  }
  LawStep out{ctrl_->update(seen, ref, t), SafetyStep{}, false, est_margin_rad, ctrl_->internalState()};
  z_next_ = out.z;
  const ControlOutput& u = out.u;
  SafetyStep& f = out.f;
  f.tau_B = u.tau_B;
  out.filtered = filter_.on() && u.diag.status == DomainStatus::Ok;
  if (!out.filtered) return out;
  if (filter_.backup()) {
    // With wheels the filter's torque is the wheels' reaction torque, as
    // below, and its backup keeps the system's momentum (S10, "With wheels").
    const Vec3 gyro = stored.active ? Vec3(seen.omega_BN_B.cross(stored.h_B)) : Vec3::Zero();
    const Vec3 H_N = seen.R_NB * (p_.inertia_B * seen.omega_BN_B + stored.h_B);
    f = filter_.applyBackup(seen, Vec3(u.tau_B + gyro), cones_N, t, H_N);
    if (stored.active) f.tau_B = f.active || f.clipped ? Vec3(f.tau_B - gyro) : u.tau_B;
    return out;
  }
  if (stored.active) {
    // The filter shapes the reaction torque -G u = tau + omega x G h; the
    // gyroscopic part does no work (docs/safety.md).
    const Vec3 gyro = seen.omega_BN_B.cross(stored.h_B);
    f = filter_.apply(seen, Vec3(u.tau_B + gyro), stored.h_B.norm());
    f.tau_B = f.active || f.clipped ? Vec3(f.tau_B - gyro) : u.tau_B;
  } else {
    f = filter_.apply(seen, u.tau_B, 0.0);
  }
  return out;
}

}  // namespace keepout::sim
