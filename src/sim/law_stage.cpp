#include "law_stage.hpp"

#include <algorithm>

#include "keepout/simulation/checked.hpp"

namespace keepout::sim {

namespace {

// The one place the simulator builds a safety filter, for either scalar.
template <class T>
std::optional<SafetyFilterT<T>> makeFilter(const Problem& p) {
  return checked(SafetyFilterT<T>::make(p.safety, p.cones, p.inertia_B, brakingEnvelope(p), p.sim.control_period),
                 "safety.filter = \"cbf\"");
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
  filter_.setBuffer(p_.safety.buffer_rad);
  t_ctrl_ = 0.0;
  z_next_ = Vec3::Zero();
}

}  // namespace keepout::sim
