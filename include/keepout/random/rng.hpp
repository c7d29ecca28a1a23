#pragma once
// Counter-based random streams. A stream is named by (seed, run, component)
// alone, so what a run draws never depends on the thread count, on
// scheduling, or on which other streams exist. Used by the Monte Carlo
// dispersions and by certify's multi-start.

#include <cstdint>

#include "keepout/geometry/so3.hpp"

namespace keepout {

/// xoshiro256** seeded by SplitMix64 of (seed, run, component).
/// Platform-independent: the uniform and normal draws are defined here, not
/// by the standard library's distributions.
class RunRng {
 public:
  RunRng(std::uint64_t seed, std::uint64_t run, std::uint64_t component);
  std::uint64_t next();
  double uniform();                    // [0, 1)
  double uniform(double lo, double hi);
  double normal();                     // N(0, 1), Box-Muller
  Quat uniformRotation();              // Shoemake's subgroup algorithm

 private:
  std::uint64_t s_[4]{};
};

}  // namespace keepout
