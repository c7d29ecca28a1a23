#include "keepout/random/rng.hpp"

#include <numbers>
#include <cmath>

namespace keepout {

namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

RunRng::RunRng(std::uint64_t seed, std::uint64_t run, std::uint64_t component) {
  std::uint64_t x = seed;
  x = splitmix64(x) ^ run;
  x = splitmix64(x) ^ component;
  for (auto& w : s_) w = splitmix64(x);
}

std::uint64_t RunRng::next() {
  const std::uint64_t r = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return r;
}

double RunRng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double RunRng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double RunRng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Quat RunRng::uniformRotation() {
  const double u1 = uniform(), u2 = uniform(), u3 = uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const Quat q(b * std::cos(2.0 * std::numbers::pi * u3), a * std::sin(2.0 * std::numbers::pi * u2), a * std::cos(2.0 * std::numbers::pi * u2),
               b * std::sin(2.0 * std::numbers::pi * u3));
  return q.normalized();
}

}  // namespace keepout
