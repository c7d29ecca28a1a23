#pragma once
// The run's environment (docs/architecture.md, "The simulator's
// components"): the constraint geometry at the current time. Every other
// part of the simulator reads the cones from here, never from the
// Problem, so that what moves the sky is in one place:
//   a fixed cone stays where the problem put it;
//   a turning axis (ConeT::axis_rate) is at exp(t w^) y'(0) (ConeSet::atTime);
//   a body cone (`body = "sun" | "moon" | "earth"`, Problem::cone_bodies) is
//     where the sky puts it at t (docs/sky.md, "What the simulator does"):
//     axis u_N, axis_rate u x du, axis_rate_dot u x ddu, and for the Earth the
//     half-angle theta + rho_L with rho_L's two rates.
// The sky is the problem's SkyModel, copied: this component's times
// increase, so the copy refits once a knot segment at most.
//
// Lifecycle: construction from the Problem leaves it at t = 0; reset()
// returns there; step(t) advances it. Allocation-free.

#include <limits>

#include "keepout/simulation/problem.hpp"

namespace keepout {

/// Where the sky state s puts a body cone bound by b, as the zone is stated
/// (ConeSetT::setMotion mirrors a keep-in zone): the axis u_N of b.body,
/// axis_rate w = u x du (so du = w x u, du being perpendicular to u),
/// axis_rate_dot = u x ddu (= dw/dt), and the half-angle b.half_angle_rad,
/// to which the Earth's adds the limb radius rho_L with its two rates.
/// Domain: b.bound; s from a sky with an orbit when b.body is the Earth.
/// Inline: placeBodyCones runs it for each body cone at each step.
inline ConeMotion bodyConeMotion(const BodyBinding& b, const sky::SkyState& s) {
  const sky::Direction& d = s.body(b.body);
  ConeMotion m;
  m.axis = d.u_N;
  m.axis_rate = d.u_N.cross(d.du_N);
  m.axis_rate_dot = d.u_N.cross(d.ddu_N);
  m.half_angle = b.half_angle_rad;
  if (b.body == sky::Body::Earth) {
    const sky::LimbRadius& limb = s.earthLimb();
    m.half_angle += limb.rho_rad;
    m.half_angle_rate = limb.drho_rad_s;
    m.half_angle_accel = limb.ddrho_rad_s2;
  }
  return m;
}

/// Sets every body cone of `cones` (the cones of p, or a copy of them) where
/// s puts it (bodyConeMotion). Domain: as bodyConeMotion, for a validated p
/// (the loader checks that every Earth cone's theta + rho_L stays below pi);
/// a refusal of ConeSet::setMotion is returned, the cones then partly set.
Status placeBodyCones(const Problem& p, const sky::SkyState& s, ConeSet& cones);

/// Whether some cone of p is bound to a body.
bool hasBodyCones(const Problem& p);

class Environment {
 public:
  /// At t = 0. The problem must outlive it. Domain: a validated problem.
  explicit Environment(const Problem& p);

  void reset() {
    t_ = std::numeric_limits<double>::quiet_NaN();
    step(0.0);
  }

  /// Advances to time t [s]: cones() become the constraints at t (a
  /// ConeSet::atTime copy when some axis turns at axis_rate, each body cone
  /// where the sky is at t; nothing when every cone is fixed, or when t is
  /// the last step's time, the same double: an RK4 step's end is often the
  /// next control instant, and the cones are a function of t alone). Domain:
  /// finite t in [0, the run's duration] (the sky's domain).
  void step(double t) {
    if (moving_ && t != t_) stepMoving(t);  // inline: a fixed sky costs the loop nothing
  }

  /// The constraints at the last step's time: each cone's axis y_i in the
  /// inertial frame, its half-angle (and the rates of both), and the
  /// sensors' body boresights.
  const ConeSet& cones() const { return moving_ ? now_ : cones_0_; }

 private:
  void stepMoving(double t);

  const Problem& p_;
  const ConeSet& cones_0_;            // the problem's cones, at t = 0
  ConeSet now_;                       // ... at the last step's time, when some cone moves
  bool moving_;                       // some cone moves
  bool turning_;                      // some cone turns at a constant axis_rate (not a body cone)
  bool bodies_;                       // some cone is bound to a body
  std::optional<sky::SkyModel> sky_;  // the problem's sky, this component's own copy
  double t_ = 0.0;                    // the last step's time [s]; NaN after reset() until its step
};

}  // namespace keepout
