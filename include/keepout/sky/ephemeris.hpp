#pragma once
// The geocentric Sun and Moon from ERFA, in N = the GCRF (docs/sky.md,
// "Bodies"; docs/theory.md, SK5-SK6). Geometric positions: no aberration,
// no light time (their size is in docs/sky.md, "Neglected").
//   Sun:  -(the Earth's heliocentric position) of eraEpv00 (VSOP2000
//         simplified; against DE405 over 1900-2100, at most 11.2 km, 5 mm/s),
//         at TDB;
//   Moon: eraMoon98 (Meeus's ELP-2000/82 series, GCRS; against ELP/MPP02
//         over 1950-2100, RMS 2.9 arcsec and at most 18.3 arcsec in
//         direction, 31.7 km, 0.17 m/s), at TT.
// Each call costs ERFA's series (about 35 us for the Sun, 9 us for the Moon's
// three, 9 us for TDB on this machine): the per-step path interpolates them
// (sky/sky_model.hpp).

#include "keepout/geometry/so3.hpp"
#include "keepout/sky/epoch.hpp"

namespace keepout::sky {

/// A body's geocentric position and velocity, in N.
struct BodyPositionVelocity {
  Vec3 r_N_km = Vec3::Zero();    // [km]
  Vec3 v_N_km_s = Vec3::Zero();  // [km/s]
};

/// The geocentric Sun at TDB. Domain: a date in 1900-2100 for the stated
/// accuracy (ERFA extrapolates outside it, a factor 2 worse by 1800 and 2200).
BodyPositionVelocity sunGeocentric(const JulianDate& tdb);

/// The step of the Moon's velocity, the central difference of moon98's
/// positions over +-this [s]. Its truncation, h^2/6 |d^3r/dt^3|, is ~1.5e-9
/// km/s; its rounding, that of moon98's positions (~2e-7 km, from series
/// arguments of ~1e4 rad) over 2h, ~3e-9 km/s. Both are 1e-3 of the 3 mm/s
/// that moon98's own velocity leaves out.
inline constexpr double kMoonVelocityStep_s = 30.0;

/// The geocentric Moon at TT: moon98's position, and its derivative (not
/// moon98's velocity, which leaves out the rate of its frame's precession,
/// up to 3 mm/s). Domain: as sunGeocentric (stated for 1950-2100).
BodyPositionVelocity moonGeocentric(const JulianDate& tt);

}  // namespace keepout::sky
