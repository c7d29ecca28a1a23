// The geocentric Sun and Moon through ERFA (include/keepout/sky/ephemeris.hpp).

#include "keepout/sky/ephemeris.hpp"

#include <erfa.h>

#include "keepout/sky/constants.hpp"

namespace keepout::sky {
namespace {

// ERFA's au and au/day to km and km/s.
BodyPositionVelocity fromErfa(const double pv[2][3], double sign) {
  constexpr double kVelocity = kAu / kSecondsPerDay;
  BodyPositionVelocity b;
  b.r_N_km = sign * kAu * Vec3(pv[0][0], pv[0][1], pv[0][2]);
  b.v_N_km_s = sign * kVelocity * Vec3(pv[1][0], pv[1][1], pv[1][2]);
  return b;
}

}  // namespace

BodyPositionVelocity sunGeocentric(const JulianDate& tdb) {
  double heliocentric[2][3], barycentric[2][3];
  // Status +1 is ERFA's warning for a date outside 1900-2100; the epoch's
  // domain keeps runs inside it, and the header states the accuracy outside.
  (void)eraEpv00(tdb.jd1, tdb.jd2, heliocentric, barycentric);
  return fromErfa(heliocentric, -1.0);  // the Sun from the Earth: minus the Earth from the Sun
}

BodyPositionVelocity moonGeocentric(const JulianDate& tt) {
  // moon98 rotates its velocity from the ecliptic of date to the GCRS but
  // leaves out the rate of that rotation (the precession, 50 arcsec/yr: up
  // to 3 mm/s at the Moon's distance), so its velocity is not the
  // derivative of its position. The velocity is taken as the central
  // difference of the positions instead: the interpolant and the direction
  // rates are then those of the positions (docs/sky.md, "Bodies").
  constexpr double h_d = kMoonVelocityStep_s / kSecondsPerDay;
  double pv[2][3], after[2][3], before[2][3];
  eraMoon98(tt.jd1, tt.jd2, pv);
  eraMoon98(tt.jd1, tt.jd2 + h_d, after);
  eraMoon98(tt.jd1, tt.jd2 - h_d, before);
  for (int i = 0; i < 3; ++i) pv[1][i] = (after[0][i] - before[0][i]) / (2.0 * h_d);
  return fromErfa(pv, 1.0);
}

}  // namespace keepout::sky
