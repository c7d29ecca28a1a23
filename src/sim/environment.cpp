#include "keepout/simulation/environment.hpp"

namespace keepout {

Status placeBodyCones(const Problem& p, const sky::SkyState& s, ConeSet& cones) {
  for (int i = 0; i < cones.size(); ++i) {
    const BodyBinding& b = p.cone_bodies[static_cast<std::size_t>(i)];
    if (!b.bound) continue;
    const Status set = cones.setMotion(i, bodyConeMotion(b, s));
    if (!set) return set;
  }
  return Status::success();
}

bool hasBodyCones(const Problem& p) {
  for (int i = 0; i < p.cones.size(); ++i)
    if (p.cone_bodies[static_cast<std::size_t>(i)].bound) return true;
  return false;
}

namespace {

// Whether some cone turns at a constant axis_rate of its own (a body cone's
// axis_rate is the sky's instantaneous one, not a constant turn).
bool turnsAtAxisRate(const Problem& p) {
  for (int i = 0; i < p.cones.size(); ++i)
    if (!p.cone_bodies[static_cast<std::size_t>(i)].bound && p.cones[i].axis_rate != Vec3::Zero()) return true;
  return false;
}

}  // namespace

Environment::Environment(const Problem& p)
    : p_(p),
      cones_0_(p.cones),
      now_(p.cones),
      moving_(p.cones.moving()),
      turning_(turnsAtAxisRate(p)),
      bodies_(hasBodyCones(p)),
      sky_(p.sky) {
  reset();
}

void Environment::stepMoving(double t) {
  t_ = t;
  if (turning_) now_ = cones_0_.atTime(t);
  if (!bodies_ || !sky_->update(t)) return;
  // Cannot fail for a validated problem within its duration (docs/sky.md,
  // "Integration"; the loader checks every Earth cone's theta + rho_L < pi).
  const Status placed = placeBodyCones(p_, sky_->state(), now_);
  static_cast<void>(placed);
}

}  // namespace keepout
