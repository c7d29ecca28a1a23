#pragma once
// Each cone's smallest angular margin over every RK4 step (the run metrics).
// Cone i's margin, angle(y_i, b_i) - theta_i, falls as its cosine
// c_i = y_i . b_i rises (theta_i is fixed), so its smallest margin is at the
// step of its largest c_i: a step compares cosines only, keeping that step's
// c_i, time, boresight b_i and axis y_i, and the margins (an atan2 per cone)
// are taken from them once, at the end. The largest c_i orders the steps as
// the angle does to within the rounding of c_i (1.1e-16 / sin(phi) rad), and
// ties go to the earliest step and the lowest cone (docs/constraints.md, C6).
// A cone whose half-angle changes over the run (the sky's Earth limb) breaks
// the premise: such a tracker compares the margins themselves.

#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "keepout/constraints/cone.hpp"

namespace keepout::sim {

class MarginTracker {
 public:
  MarginTracker() { reset(); }

  void reset() {
    c_max_.fill(-std::numeric_limits<double>::infinity());
    t_c_max_.fill(0.0);
  }

  /// The attitude R_NB at time t [s] against the cones at t (Environment).
  void observe(const Mat3& R_NB, double t, const ConeSet& set) {
    std::array<Vec3, kMaxSensors> b_N;  // each sensor's boresight, inertial frame
    for (int k = 0; k < set.sensorCount(); ++k) b_N[static_cast<std::size_t>(k)] = R_NB * set.boresight(k);
    for (int i = 0; i < set.size(); ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const Vec3& b = b_N[static_cast<std::size_t>(set[i].sensor)];
      const double c = set[i].axis.dot(b);
      if (c > c_max_[ui]) {
        c_max_[ui] = c;
        t_c_max_[ui] = t;
        b_c_max_[ui] = b;
        y_c_max_[ui] = set[i].axis;
      }
    }
  }

  /// Cone i's smallest angular margin [rad] and its time [s], for its
  /// half-angle theta_i [rad]. Domain: cone i observed at least once.
  std::pair<double, double> coneMin(int i, double theta_i) const {
    const std::size_t ui = static_cast<std::size_t>(i);
    return {angleBetween(y_c_max_[ui], b_c_max_[ui]) - theta_i, t_c_max_[ui]};  // angularMarginOf's form
  }

 private:
  std::array<double, kMaxCones> c_max_{};    // each cone's largest c_i so far [-]
  std::array<double, kMaxCones> t_c_max_{};  // ... and its time [s]
  std::array<Vec3, kMaxCones> b_c_max_{};    // ... and its boresight b_i [-]
  std::array<Vec3, kMaxCones> y_c_max_{};    // ... and its axis y_i [-]
};

}  // namespace keepout::sim
