#include "law_stage.hpp"

namespace keepout::sim {

namespace {

// The one place the simulator builds a safety filter, for either scalar.
template <class T>
std::optional<SafetyFilterT<T>> makeFilter(const Problem& p) {
  return SafetyFilterT<T>::make(p.safety, p.cones, p.inertia_B, brakingEnvelope(p), p.sim.control_period);
}

}  // namespace

FilterStage::FilterStage(const Problem& p) {
  if (!p.safety.enabled) return;
  if (p.controller.scalar == ScalarKind::Float)
    f_ = makeFilter<float>(p);
  else
    d_ = makeFilter<double>(p);
}

void FilterStage::setBuffer(double buffer_rad) {
  if (d_) d_->setBuffer(buffer_rad);
  if (f_) f_->setBuffer(static_cast<float>(buffer_rad));
}

LawStage::LawStage(const Problem& p, const StateEstimator& est, const ReferenceSource& reference)
    : p_(p),
      est_(est),
      reference_(reference),
      ctrl_(makeController(p.controller, p.cones)),
      filter_(p),
      brake_(brakingEnvelope(p).guaranteedBrake()),
      has_z_(ctrl_->hasInternalState()) {}

void LawStage::reset() {
  ctrl_->reset();
  filter_.setBuffer(p_.safety.buffer_rad);
  t_ctrl_ = 0.0;
  z_next_ = Vec3::Zero();
  out_ = LawStep{};
}

const LawStep& LawStage::step(const AttitudeState& seen, const AttitudeReference& ref, double t,
                              const StoredMomentum& stored) {
  t_ctrl_ = t;
  if (const SensingLoop* s = est_.sensing(); s && filter_.on()) {
    out_.est_margin_rad = s->estimationMargin(p_.inertia_B, brake_);
    filter_.setBuffer(p_.safety.buffer_rad + out_.est_margin_rad);
  }
  ControlOutput& u = out_.u;
  u = ctrl_->update(seen, ref, t);
  out_.z = ctrl_->internalState();
  z_next_ = out_.z;
  SafetyStep& f = out_.f;
  f = SafetyStep{};
  f.tau_B = u.tau_B;
  out_.filtered = filter_.on() && u.diag.status == DomainStatus::Ok;
  if (!out_.filtered) return out_;
  if (stored.active) {
    // The filter shapes the reaction torque -G u = tau + omega x G h; the
    // gyroscopic part does no work (docs/safety.md).
    const Vec3 gyro = seen.omega_BN_B.cross(stored.h_B);
    f = filter_.apply(seen, Vec3(u.tau_B + gyro), stored.h_B.norm());
    f.tau_B = f.active || f.clipped ? Vec3(f.tau_B - gyro) : u.tau_B;
  } else {
    f = filter_.apply(seen, u.tau_B, 0.0);
  }
  return out_;
}

}  // namespace keepout::sim
