#pragma once
// The run's environment (docs/architecture.md, "The simulator's
// components"): the constraint geometry at the current time. Every other
// part of the simulator reads the cones from here, never from the
// Problem, so that what moves the sky is in one place. Today that is the
// problem's cones with each turning axis (ConeT::axis_rate) where it is at
// t. The sky (the Sun, the Moon and the Earth from an ephemeris and an
// orbit, whose cones move and resize) replaces this component's insides,
// and gives the orbit to the gravity gradient, with the loop of simulate()
// unchanged.
//
// Lifecycle: construction from the Problem leaves it at t = 0; reset()
// returns there; step(t) advances it. Allocation-free.

#include "keepout/simulation/problem.hpp"

namespace keepout {

class Environment {
 public:
  /// At t = 0. The problem must outlive it. Domain: a validated problem.
  explicit Environment(const Problem& p) : cones_0_(p.cones), now_(p.cones), moving_(p.cones.moving()) { reset(); }

  void reset() { step(0.0); }

  /// Advances to time t [s]: cones() become the constraints at t (a
  /// ConeSet::atTime copy when some axis turns, nothing otherwise).
  /// Domain: finite t.
  void step(double t) {
    if (moving_) now_ = cones_0_.atTime(t);
  }

  /// The constraints at the last step's time: each cone's axis y_i in the
  /// inertial frame, its half-angle, and the sensors' body boresights.
  const ConeSet& cones() const { return moving_ ? now_ : cones_0_; }

 private:
  const ConeSet& cones_0_;  // the problem's cones, at t = 0
  ConeSet now_;             // ... at the last step's time, when an axis turns
  bool moving_;
};

}  // namespace keepout
