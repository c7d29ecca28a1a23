#pragma once
// The physical constants of the sky layer, each with its source
// (docs/sky.md, "Constants"). Lengths in km, times in SI seconds.

namespace keepout::sky {

// Earth's gravitational parameter GM, atmosphere included [km^3/s^2]:
// 3.986004418e14 m^3/s^2, the value of the IERS Conventions (2010), Table 1.1,
// and of WGS 84 (NGA.STND.0036, 2014).
inline constexpr double kMuEarth = 398600.4418;

// Earth's equatorial radius R_E [km]: the semi-major axis of the WGS 84 and
// GRS 80 ellipsoids, 6378137 m. The sky takes the Earth as a sphere of this
// radius (the limb's error from it is in docs/sky.md, "Neglected").
inline constexpr double kEarthRadius = 6378.137;

// Earth's second zonal harmonic J2 [-]: EGM96 (Lemoine et al., NASA/TP-1998-
// 206861), J2 = -sqrt(5) C20 with the normalised C20 = -4.84165371736e-4.
inline constexpr double kJ2 = 1.08262668e-3;

// The astronomical unit [km], exact by IAU 2012 Resolution B2. ERFA returns
// positions in au and velocities in au per day.
inline constexpr double kAu = 149597870.7;

// Seconds per day: ERFA's Julian dates count days of 86400 SI seconds [s].
inline constexpr double kSecondsPerDay = 86400.0;

// TT - TAI, exact by definition (IAU 1991 Resolution A4) [s].
inline constexpr double kTtMinusTai = 32.184;

}  // namespace keepout::sky
