#pragma once
// Independent low-precision oracles of the sky layer's ERFA calls, written
// for the tests from the published formulas (no ERFA, no library code):
//  * the Julian date of a UTC calendar date (Fliegel & Van Flandern 1968,
//    the integer algorithm), for the time-scale tests;
//  * the Sun: Meeus, Astronomical Algorithms (2nd ed., 1998), ch. 25, the
//    "low accuracy" geometric Sun (mean equinox of date), stated to 0.01 deg;
//  * the Moon: Meeus ch. 47, the truncated ELP-2000/82 series (the terms of
//    his tables 47.A and 47.B down to ~1 arcsec), stated to ~10 arcsec in
//    longitude and ~4 arcsec in latitude. This is the theory moon98 codes
//    too, so it checks our use of ERFA (time scale, frame, units), not the
//    theory;
//  * the frame: the mean ecliptic and equator of date to J2000 by the
//    obliquity of date and the IAU 1976 precession (Lieske 1977; Meeus
//    eqs. 21.3 and 22.2), good to ~0.1 arcsec over 2020-2040. J2000's mean
//    equator differs from the GCRS by the 23-mas frame bias, left out.

#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace sky_oracle {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;

/// The Julian date of 0h UTC of a Gregorian calendar date (integer
/// arithmetic), plus the time of day [d].
inline double julianDate(int y, int m, int d, double seconds_of_day) {
  const int a = (14 - m) / 12;
  const int yy = y + 4800 - a;
  const int mm = m + 12 * a - 3;
  const long jdn = d + (153 * mm + 2) / 5 + 365L * yy + yy / 4 - yy / 100 + yy / 400 - 32045;
  return static_cast<double>(jdn) - 0.5 + seconds_of_day / 86400.0;
}

// Frame rotations of coordinates (Meeus' convention): R3(a) turns the axes
// by a about z, R2(a) about y.
inline Mat3 R3(double a) {
  Mat3 R;
  R << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
inline Mat3 R2(double a) {
  Mat3 R;
  R << std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a);
  return R;
}

/// Mean equator and equinox of date -> J2000, T Julian centuries TT from J2000.
inline Mat3 precessionDateToJ2000(double T) {
  const double zeta = (2306.2181 * T + 0.30188 * T * T + 0.017998 * T * T * T) * kArcsec;
  const double z = (2306.2181 * T + 1.09468 * T * T + 0.018203 * T * T * T) * kArcsec;
  const double theta = (2004.3109 * T - 0.42665 * T * T - 0.041833 * T * T * T) * kArcsec;
  return (R3(-z) * R2(theta) * R3(-zeta)).transpose();  // the J2000 -> date matrix, transposed
}

/// A direction from ecliptic longitude and latitude of date to J2000 axes.
inline Vec3 eclipticOfDateToJ2000(double lambda, double beta, double T) {
  const double eps =
      (23.0 + 26.0 / 60.0 + 21.448 / 3600.0) * kDeg + (-46.8150 * T - 0.00059 * T * T + 0.001813 * T * T * T) * kArcsec;
  const Vec3 ecl(std::cos(beta) * std::cos(lambda), std::cos(beta) * std::sin(lambda), std::sin(beta));
  const Vec3 equ(ecl.x(), std::cos(eps) * ecl.y() - std::sin(eps) * ecl.z(),
                 std::sin(eps) * ecl.y() + std::cos(eps) * ecl.z());
  return precessionDateToJ2000(T) * equ;
}

/// The geocentric Sun's unit direction (J2000 axes) at the TT Julian date.
inline Vec3 sunDirection(double jd_tt) {
  const double T = (jd_tt - 2451545.0) / 36525.0;
  const double L0 = 280.46646 + 36000.76983 * T + 0.0003032 * T * T;
  const double M = (357.52911 + 35999.05029 * T - 0.0001537 * T * T) * kDeg;
  const double C = (1.914602 - 0.004817 * T - 0.000014 * T * T) * std::sin(M) +
                   (0.019993 - 0.000101 * T) * std::sin(2 * M) + 0.000289 * std::sin(3 * M);
  // The perturbations of Meeus' Astronomical Formulae for Calculators (4th
  // ed., 1988), ch. 18, in centuries T0 from 1900.0: Venus (A, B), Jupiter
  // (C), the Moon (D, the Earth about the Earth-Moon barycentre) and a long
  // period term (E) [deg].
  const double T0 = (jd_tt - 2415020.0) / 36525.0;
  const double A = (153.23 + 22518.7541 * T0) * kDeg;
  const double B = (216.57 + 45037.5082 * T0) * kDeg;
  const double Cj = (312.69 + 32964.3577 * T0) * kDeg;
  const double D = (350.74 + 445267.1142 * T0 - 0.00144 * T0 * T0) * kDeg;
  const double E = (231.19 + 20.20 * T0) * kDeg;
  const double dL = 0.00134 * std::cos(A) + 0.00154 * std::cos(B) + 0.00200 * std::cos(Cj) + 0.00179 * std::sin(D) +
                    0.00178 * std::sin(E);
  return eclipticOfDateToJ2000((L0 + C + dL) * kDeg, 0.0, T);
}

// One term of Meeus' tables: multiples of D, M, M', F and the coefficient.
struct LunarTerm {
  int D, M, Mp, F;
  double coeff;
};

// Table 47.A, longitude [1e-6 deg] (the terms with arguments D M M' F).
inline constexpr LunarTerm kLongitude[] = {
    {0, 0, 1, 0, 6288774}, {2, 0, -1, 0, 1274027}, {2, 0, 0, 0, 658314}, {0, 0, 2, 0, 213618},
    {0, 1, 0, 0, -185116}, {0, 0, 0, 2, -114332},  {2, 0, -2, 0, 58793}, {2, -1, -1, 0, 57066},
    {2, 0, 1, 0, 53322},   {2, -1, 0, 0, 45758},   {0, 1, -1, 0, -40923}, {1, 0, 0, 0, -34720},
    {0, 1, 1, 0, -30383},  {2, 0, 0, -2, 15327},   {0, 0, 1, 2, -12528}, {0, 0, 1, -2, 10980},
    {4, 0, -1, 0, 10675},  {0, 0, 3, 0, 10034},    {4, 0, -2, 0, 8548},  {2, 1, -1, 0, -7888},
    {2, 1, 0, 0, -6766},   {1, 0, -1, 0, -5163},   {1, 1, 0, 0, 4987},   {2, -1, 1, 0, 4036},
    {2, 0, 2, 0, 3994},    {4, 0, 0, 0, 3861},     {2, 0, -3, 0, 3665},  {0, 1, -2, 0, -2689},
    {2, 0, -1, 2, -2602},  {2, -1, -2, 0, 2390},   {1, 0, 1, 0, -2348},  {2, -2, 0, 0, 2236},
    {0, 1, 2, 0, -2120},   {0, 2, 0, 0, -2069},    {2, -2, -1, 0, 2048}, {2, 0, 1, -2, -1773},
    {2, 0, 0, 2, -1595},   {4, -1, -1, 0, 1215},   {0, 0, 2, 2, -1110},  {3, 0, -1, 0, -892},
    {2, 1, 1, 0, -810},    {4, -1, -2, 0, 759},    {0, 2, -1, 0, -713},  {2, 2, -1, 0, -700},
    {2, 1, -2, 0, 691},    {2, -1, 0, -2, 596},    {4, 0, 1, 0, 549},    {0, 0, 4, 0, 537},
    {4, -1, 0, 0, 520},    {1, 0, -2, 0, -487},    {2, 1, 0, -2, -399},  {0, 0, 2, -2, -381},
    {1, 1, 1, 0, 351},     {3, 0, -2, 0, -340},    {4, 0, -3, 0, 330},   {2, -1, 2, 0, 327},
    {0, 2, 1, 0, -323},    {1, 1, -1, 0, 299},     {2, 0, 3, 0, 294},
};

// Table 47.B, latitude [1e-6 deg].
inline constexpr LunarTerm kLatitude[] = {
    {0, 0, 0, 1, 5128122}, {0, 0, 1, 1, 280602},  {0, 0, 1, -1, 277693}, {2, 0, 0, -1, 173237},
    {2, 0, -1, 1, 55413},  {2, 0, -1, -1, 46271}, {2, 0, 0, 1, 32573},   {0, 0, 2, 1, 17198},
    {2, 0, 1, -1, 9266},   {0, 0, 2, -1, 8822},   {2, -1, 0, -1, 8216},  {2, 0, -2, -1, 4324},
    {2, 0, 1, 1, 4200},    {2, 1, 0, -1, -3359},  {2, -1, -1, 1, 2463},  {2, -1, 0, 1, 2211},
    {2, -1, -1, -1, 2065}, {0, 1, -1, -1, -1870}, {4, 0, -1, -1, 1828},  {0, 1, 0, 1, -1794},
    {0, 0, 0, 3, -1749},   {0, 1, -1, 1, -1565},  {1, 0, 0, 1, -1491},   {0, 1, 1, 1, -1475},
    {0, 1, 1, -1, -1410},  {0, 1, 0, -1, -1344},  {1, 0, 0, -1, -1335},  {0, 0, 3, 1, 1107},
    {4, 0, 0, -1, 1021},   {4, 0, -1, 1, 833},    {0, 0, 1, -3, 777},    {4, 0, -2, 1, 671},
    {2, 0, 0, -3, 607},    {2, 0, 2, -1, 596},    {2, -1, 1, -1, 491},   {2, 0, -2, 1, -451},
    {0, 0, 3, -1, 439},    {2, 0, 2, 1, 422},     {2, 0, -3, -1, 421},   {2, 1, -1, 1, -366},
    {2, 1, 0, 1, -351},    {4, 0, 0, 1, 331},     {2, -1, 1, 1, 315},    {2, -2, 0, -1, 302},
    {0, 0, 1, 3, -283},    {2, 1, 1, -1, -229},   {1, 1, 0, -1, 223},    {1, 1, 0, 1, 223},
    {0, 1, -2, -1, -220},  {2, 1, -1, -1, -220},  {1, 0, 1, 1, -185},    {2, -1, -2, -1, 181},
    {0, 1, 2, 1, -177},    {4, 0, -2, -1, 176},   {4, -1, -1, -1, 166},  {1, 0, 1, -1, -164},
    {4, 0, 1, -1, 132},    {1, 0, -1, -1, -119},  {4, -1, 0, -1, 115},   {2, -2, 0, 1, 107},
};

/// The geocentric Moon's unit direction (J2000 axes) at the TT Julian date.
inline Vec3 moonDirection(double jd_tt) {
  const double T = (jd_tt - 2451545.0) / 36525.0;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T;
  // Meeus' L' includes the light time's constant -0.70 arcsec; moon98 and
  // ERFA's geometric positions do not, so it is added back.
  const double Lp = 218.3164477 + 481267.88123421 * T - 0.0015786 * T2 + T3 / 538841.0 - T4 / 65194000.0 +
                    0.70 / 3600.0;
  const double D = (297.8501921 + 445267.1114034 * T - 0.0018819 * T2 + T3 / 545868.0 - T4 / 113065000.0) * kDeg;
  const double M = (357.5291092 + 35999.0502909 * T - 0.0001536 * T2 + T3 / 24490000.0) * kDeg;
  const double Mp = (134.9633964 + 477198.8675055 * T + 0.0087414 * T2 + T3 / 69699.0 - T4 / 14712000.0) * kDeg;
  const double F = (93.2720950 + 483202.0175233 * T - 0.0036539 * T2 - T3 / 3526000.0 + T4 / 863310000.0) * kDeg;
  const double A1 = (119.75 + 131.849 * T) * kDeg;
  const double A2 = (53.09 + 479264.290 * T) * kDeg;
  const double A3 = (313.45 + 481266.484 * T) * kDeg;
  const double E = 1.0 - 0.002516 * T - 0.0000074 * T2;  // the eccentricity factor of terms in M
  auto sum = [&](const auto& table) {
    double s = 0;
    for (const LunarTerm& k : table) {
      const double scale = k.M == 0 ? 1.0 : (std::abs(k.M) == 1 ? E : E * E);
      s += scale * k.coeff * std::sin(k.D * D + k.M * M + k.Mp * Mp + k.F * F);
    }
    return s;
  };
  const double Lp_rad = Lp * kDeg;
  const double sl = sum(kLongitude) + 3958 * std::sin(A1) + 1962 * std::sin(Lp_rad - F) + 318 * std::sin(A2);
  const double sb = sum(kLatitude) - 2235 * std::sin(Lp_rad) + 382 * std::sin(A3) + 175 * std::sin(A1 - F) +
                    175 * std::sin(A1 + F) + 127 * std::sin(Lp_rad - Mp) - 115 * std::sin(Lp_rad + Mp);
  return eclipticOfDateToJ2000((Lp + sl * 1e-6) * kDeg, sb * 1e-6 * kDeg, T);
}

/// TDB - TT, the Astronomical Almanac's two-term approximation (about 30 us
/// over 1980-2050) [s].
inline double tdbMinusTt(double jd_tt) {
  const double d = jd_tt - 2451545.0;
  const double g = (357.53 + 0.98560028 * d) * kDeg;
  const double dL = (246.11 + 0.90251792 * d) * kDeg;
  return 0.001657 * std::sin(g) + 0.000022 * std::sin(dL);
}

}  // namespace sky_oracle
