#include "law_stage.hpp"

#include <algorithm>

#include "keepout/simulation/backup.hpp"
#include "keepout/simulation/checked.hpp"

namespace keepout::sim {

namespace {

// The one place the simulator builds a safety filter, for either scalar.
template <class T>
std::optional<SafetyFilterT<T>> makeFilter(const Problem& p) {
  return checked(SafetyFilterT<T>::make(p.safety, p.cones, p.inertia_B, brakingEnvelope(p), p.sim.control_period),
                 "safety.filter = \"cbf\"");
}

// Whether a cone of the problem moves by itself (a turning axis, a changing half-angle).
bool moves(const Cone& c) {
  return c.axis_rate != Vec3::Zero() || c.axis_rate_dot != Vec3::Zero() || c.half_angle_rate != 0.0 ||
         c.half_angle_accel != 0.0;
}

}  // namespace

FilterStage::FilterStage(const Problem& p) : n_cones_(p.cones.size()) {
  if (!p.safety.enabled) return;
  if (p.backup) {
    b_ = checked(makeBackupFilter(p), "safety.filter = \"cbf\" (the backup filter on moving cones)");
    for (int i = 0; i < n_cones_; ++i)
      moves_[static_cast<std::size_t>(i)] = p.cone_bodies[static_cast<std::size_t>(i)].bound || moves(p.cones[i]);
    return;
  }
  if (p.controller.scalar == ScalarKind::Float)
    f_ = makeFilter<float>(p);
  else
    d_ = makeFilter<double>(p);
}

SafetyStep FilterStage::applyBackup(const AttitudeState& x, const Vec3& tau_nom_B, const ConeSet& cones_N, double t,
                                    const Vec3& H_N) {
  for (int i = 0; i < n_cones_; ++i)  // the cones of a validated problem: setMotion cannot refuse them
    if (moves_[static_cast<std::size_t>(i)]) (void)b_->setMotion(i, coneMotionOf(cones_N[i]), t);
  b_->setStoredMomentum(H_N);
  const BackupStep s = b_->apply(x, tau_nom_B, t);
  SafetyStep f;
  f.tau_B = s.tau_B;
  f.h_min = s.h;
  f.cone = s.cone;
  f.active = s.active || s.backup_used;
  f.infeasible = s.backup_used;
  f.clipped = s.tau_B != tau_nom_B && !f.active;
  return f;
}

void FilterStage::setBuffer(double buffer_rad) {
  if (d_) d_->setBuffer(buffer_rad);
  if (f_) f_->setBuffer(static_cast<float>(buffer_rad));
}

LawStage::LawStage(const Problem& p, const StateEstimator& est, const ReferenceSource& reference)
    : p_(p),
      est_(est),
      reference_(reference),
      ctrl_(checked(makeController(p.controller, p.cones))),
      filter_(p),
      brake_(brakingEnvelope(p).guaranteedBrake()),
      has_z_(ctrl_->hasInternalState()),
      sky_cones_(std::any_of(p.cone_bodies.begin(), p.cone_bodies.begin() + p.cones.size(),
                             [](const BodyBinding& b) { return b.bound; })) {
  reset();
}

void LawStage::reset() {
  ctrl_->reset();
  filter_.reset();
  filter_.setBuffer(p_.safety.buffer_rad);
  t_ctrl_ = 0.0;
  z_next_ = Vec3::Zero();
}

}  // namespace keepout::sim
