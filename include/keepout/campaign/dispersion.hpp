#pragma once
// Monte Carlo dispersions: the [montecarlo] table of a scenario, and the
// dispersed scenario of run k. Run k draws from its own random streams,
// derived from (seed, k, component) only, so a run's inputs never depend on
// the thread count, on scheduling, or on which other dispersions are on.

#include <cstdint>
#include <stdexcept>

#include "keepout/random/rng.hpp"
#include "keepout/simulation/problem.hpp"

namespace keepout {

enum class AttitudeDispersion { Nominal, Uniform, Gaussian };
const char* toString(AttitudeDispersion d);

/// The [montecarlo] table (docs/montecarlo.md lists every key and default).
struct DispersionSpec {
  AttitudeDispersion initial_attitude = AttitudeDispersion::Uniform;  // nominal | uniform | gaussian
  double sigma_deg = 5.0;               // gaussian: per-axis std of the rotation-vector perturbation [deg]
  double min_initial_margin_deg = 1.0;  // reject starts closer than this to any cone [deg]
  double tr_margin = 0.1;               // reject tr R_e(0) < -1 + tr_margin [-]
  AttitudeDispersion desired_attitude = AttitudeDispersion::Nominal;  // nominal | uniform
  double omega_sigma = 0.01;            // per-axis Gaussian std added to the initial rate [rad/s]
  double inertia_percent = 0.0;         // each principal moment scaled by 1 + U(-p, p)/100 [%]
  double inertia_axis_deg = 0.0;        // principal axes rotated by exp(d^), d_k ~ N(0, sigma) [deg]
  double disturbance_scale = 0.0;       // each axis amplitude scaled by 1 + U(-s, s) [-]
  double disturbance_phase_deg = 0.0;   // each axis phase shifted by U(-p, p) [deg]
  double desired_rate_max = 0.0;        // > 0: the reference becomes a spin with a rate uniform in the ball of this radius [rad/s]
  double epoch_spread_s = 0.0;          // > 0: the epoch (with the whole sky) moved by U(0, spread), to the ns [s]; needs [epoch]
};

/// A run whose dispersion cannot be sampled (rejection gave up).
class DispersionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Run k's epoch after the nominal one [s]: U(0, d.epoch_spread_s) from the
/// run's own stream, rounded to the nanosecond (the epoch's resolution, so
/// that the UTC instant with 9 decimals replays it); 0 when the spread is 0.
/// Domain: epoch_spread_s finite and >= 0.
double epochOffset(const DispersionSpec& d, std::uint64_t seed, long k);

/// The problem of Monte Carlo run k: the nominal one with the dispersions of
/// d applied. A dispersed epoch moves the whole sky: the epoch and the
/// orbit's phase (Orbit::shifted) by epochOffset, the body cones placed at
/// t = 0 of the new epoch before the start is drawn against them. The plant gets the dispersed inertia and
/// disturbance; the controller keeps the nominal inertia and tau_bar_d (it
/// does not know the dispersion). lambda = "auto" is recomputed for the new
/// initial state. Throws DispersionError, naming the key to change, when no
/// admissible start is found or when the drawn plant is not valid (an
/// inertia that is not finite and symmetric positive-definite, a rate or a
/// disturbance that is not finite, a dispersed epoch the sky refuses).
Problem disperse(const Problem& nominal, const DispersionSpec& d, std::uint64_t seed, long k);

}  // namespace keepout
