// Kepler's equation (include/keepout/sky/kepler.hpp).

#include "keepout/sky/kepler.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "keepout/tolerances.hpp"

namespace keepout::sky {
namespace {

// E - sin E, with full relative precision at small E: its Taylor series
// E^3/3! - E^5/5! + ... to E^19/19! below kKeplerSeriesAngle (the next
// term, E^21/21!, is below 2e-20 there, 1e-19 of the sum), sin otherwise
// (where E - sin E >= 0.158 and the subtraction loses under 3 bits).
double eMinusSinE(double E) {
  if (E >= tol::kKeplerSeriesAngle) return E - std::sin(E);
  const double x = E * E;
  // Horner in x from the highest term: 1/3! - x (1/5! - x (1/7! - ...)).
  constexpr double kInvFact[9] = {1.0 / 6.0,          1.0 / 120.0,          1.0 / 5040.0,
                                  1.0 / 362880.0,     1.0 / 39916800.0,     1.0 / 6227020800.0,
                                  1.0 / 1307674368000.0, 1.0 / 355687428096000.0, 1.0 / 121645100408832000.0};
  double s = kInvFact[8];
  for (int k = 7; k >= 0; --k) s = kInvFact[k] - x * s;
  return E * x * s;
}

// E in [0, pi] for M in [0, pi].
double solveHalf(double M, double e, int& iterations) {
  iterations = 0;
  if (M == 0.0 || e == 0.0) return M;
  const double one_minus_e = 1.0 - e;  // exact for e >= 0.5 (Sterbenz)
  double E = std::min({std::numbers::pi, M + e, M / one_minus_e, std::cbrt(12.0 * M)});
  while (iterations < tol::kKeplerMaxIterations) {
    const double f = one_minus_e * E + e * eMinusSinE(E) - M;
    const double s = std::sin(0.5 * E);
    const double df = one_minus_e + 2.0 * e * s * s;
    const double next = E - f / df;
    ++iterations;
    // From right of the root the exact iterates decrease; once rounding
    // stops them (a step of zero or upward), E is the root to an ulp or so.
    if (!(next < E)) break;
    E = next;
  }
  return E;
}

}  // namespace

KeplerSolution solveKepler(double M_rad, double e) {
  const double M = std::remainder(M_rad, 2.0 * std::numbers::pi);  // [-pi, pi]
  KeplerSolution out;
  const double E_half = solveHalf(std::fabs(M), e, out.iterations);
  out.E = std::copysign(E_half, M);
  out.sin_E = std::sin(out.E);
  out.cos_E = std::cos(out.E);
  return out;
}

}  // namespace keepout::sky
