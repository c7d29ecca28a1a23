#pragma once
// Kepler's equation M = E - e sin E, solved for the eccentric anomaly E to
// machine precision (docs/theory.md, SK2).
//
// How. By symmetry E(-M) = -E(M) and E(M + 2 pi k) = E(M) + 2 pi k, so the
// solver works on M in [0, pi], where f(E) = E - e sin E - M is increasing
// and convex (f'' = e sin E >= 0). Newton's method started right of the
// root then decreases monotonically onto it. The start is the least of four
// upper bounds of the root, min(pi, M + e, M/(1-e), cbrt(12 M)), each from
// sin E <= 1, sin E <= E and E - sin E >= E^3/12 on [0, pi]; it is within a
// factor 2 of the root for every e in [0, 1) (docs/theory.md, SK2). The
// iteration stops when a step no longer decreases E, which happens within
// tol::kKeplerMaxIterations steps (the bound is tested over a dense grid of
// e and M, tests/test_sky_orbit.cpp).
//
// Precision. f is evaluated as (1-e) E + e (E - sin E), with E - sin E from
// its Taylor series below tol::kKeplerSeriesAngle, and f' as
// (1-e) + 2 e sin^2(E/2): so near e = 1 and E = 0, where E - e sin E is a
// small difference of close numbers, both keep their full relative
// precision.

namespace keepout::sky {

/// The eccentric anomaly and its sine and cosine.
struct KeplerSolution {
  double E = 0;       // eccentric anomaly, in [-pi, pi] [rad]
  double sin_E = 0;   // [-]
  double cos_E = 1;   // [-]
  int iterations = 0; // Newton steps taken (at most tol::kKeplerMaxIterations)
};

/// E with E - e sin E = M (mod 2 pi), E in [-pi, pi]. Domain: M finite,
/// e in [0, 1). (The orbit checks e; M is reduced with std::remainder.)
KeplerSolution solveKepler(double M_rad, double e);

}  // namespace keepout::sky
