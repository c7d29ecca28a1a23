#pragma once
// What the law and the safety filter read (docs/sensing.md, E7 to E10): the
// true state, or the MEKF's estimate from the run's gyro and star tracker
// (SensingLoop). The gyro integrates the true motion over its intervals, so
// the estimator follows every RK4 substep.
//
// Lifecycle: construction from the Problem leaves it at the run's start
// (the sensors' noise streams at their first draw); reset() returns there;
// step() at each control instant, substep() after each RK4 substep.
// Allocation-free after construction.

#include <optional>

#include "keepout/simulation/problem.hpp"
#include "keepout/simulation/rk4.hpp"
#include "keepout/simulation/sensing.hpp"

namespace keepout::sim {

class StateEstimator {
 public:
  /// The problem must outlive it.
  explicit StateEstimator(const Problem& p)
      : p_(p), per_gyro_(p.sim.substeps / p.sensing.gyro_per_period) {
    reset();
  }

  void reset() {
    sensing_.reset();
    if (p_.sensing.estimated())
      sensing_.emplace(p_.sensing, p_.initial.R_NB, p_.initial.omega_BN_B, p_.sim.control_period);
  }

  /// At control step k, with the true state x: the state the law and the
  /// filter read (with the MEKF, the tracker's measurement folded in when
  /// one is due, E3).
  const AttitudeState& step(long k, const RigidState& x) {
    if (!sensing_) {
      seen_ = AttitudeState{x.R_NB, x.omega_BN_B};
      return seen_;
    }
    R_gyro0_NB_ = x.R_NB;
    const Estimate e = sensing_->atControl(k, x.R_NB);
    seen_ = AttitudeState{e.R_NB, e.omega_BN_B};
    return seen_;
  }

  /// After RK4 substep j (0-based) of the period, which ended at x: a gyro
  /// interval ends every substeps / gyro_per_period substeps (E5, E2).
  void substep(int j, const RigidState& x) {
    if (sensing_ && (j + 1) % per_gyro_ == 0) {
      sensing_->gyroInterval(R_gyro0_NB_, x.R_NB);
      R_gyro0_NB_ = x.R_NB;
    }
  }

  /// What the law read at the last control instant.
  const AttitudeState& seen() const { return seen_; }
  /// The sensors and the MEKF; null when the law reads the truth.
  const SensingLoop* sensing() const { return sensing_ ? &*sensing_ : nullptr; }

 private:
  const Problem& p_;
  int per_gyro_;                 // RK4 steps per gyro interval
  std::optional<SensingLoop> sensing_;
  AttitudeState seen_;
  Mat3 R_gyro0_NB_ = Mat3::Identity();  // the true attitude at the start of the gyro's interval
};

}  // namespace keepout::sim
