#pragma once
// The epoch of a run and its time scales (docs/sky.md, "Time"; docs/theory.md,
// SK1). A run's time t is SI seconds from the epoch, the UTC instant of
// t = 0. TAI, TT and TDB come from ERFA with its leap-second table:
//   TAI = UTC + (TAI - UTC)   (eraUtctai; a leap second inside a run is a
//                              second of t like any other)
//   TT  = TAI + 32.184 s      (eraTaitt's constant)
//   TDB = TT + dtdb(TT)       (eraDtdb, Fairhead & Bretagnon 1990, geocentric:
//                              +-3 ns of DE405's time ephemeris, 1950-2050)
// Dates are two-part Julian dates: a whole day plus a fraction, so that a
// date keeps ~1e-11 s of resolution (one part alone would keep 40 us).

#include <array>
#include <string_view>

#include "keepout/result.hpp"

namespace keepout::sky {

/// The first and the last year an epoch may have. ERFA's Earth ephemeris
/// (epv00) states its accuracy over 1900-2100, its Moon (moon98) over
/// 1950-2100; UTC itself is defined from 1960 (see Epoch).
inline constexpr int kMinEpochYear = 1900;
inline constexpr int kMaxEpochYear = 2099;

/// A UTC calendar instant.
struct UtcTime {
  int year = 2000;     // [1900, 2099]
  int month = 1;       // [1, 12]
  int day = 1;         // [1, days in the month]
  int hour = 0;        // [0, 23]
  int minute = 0;      // [0, 59]
  double second = 0;   // [0, 60), or [60, 61) at 23:59 of a day that ends with a leap second [s]
};

/// A two-part Julian date, jd1 + jd2 [d]. jd1 is a whole day at 0h
/// (n + 0.5), jd2 the fraction in [0, 1) (up to rounding).
struct JulianDate {
  double jd1 = 0;  // [d]
  double jd2 = 0;  // [d]
};

/// "YYYY-MM-DDTHH:MM:SS.fffZ": a UTC instant for output. Fixed storage, no
/// allocation; text is NUL-terminated.
struct UtcString {
  std::array<char, 40> text{};
  std::string_view view() const { return std::string_view(text.data()); }
};

/// The UTC instant of t = 0 of a run, and the time scales at t seconds from
/// it. Value type; the sky layer's one clock.
///
/// Before 1960 UTC did not exist: ERFA then takes TAI - UTC = 0, so an epoch
/// from 1900 to 1959 is read as a TAI instant. After ERFA's last table entry
/// (2017-01-01, TAI - UTC = 37 s, Debian's liberfa 2.0.0) TAI - UTC stays 37 s:
/// a leap second announced later is not known to it (docs/sky.md, "Time").
class Epoch {
 public:
  /// Domain: the fields of UtcTime as stated there. Refused (with the rule
  /// it broke) otherwise, and for a second >= 60 on a day without a leap
  /// second in ERFA's table.
  static Result<Epoch> fromUtc(const UtcTime& utc);

  /// A strict ISO 8601 UTC instant: "YYYY-MM-DDTHH:MM:SSZ" or with 1 to 9
  /// decimals of the second, "YYYY-MM-DDTHH:MM:SS.fffZ". Nothing else (no
  /// offset, no lower-case, no spaces). Then as fromUtc.
  static Result<Epoch> parse(std::string_view iso);

  /// The instant as it was given.
  const UtcTime& utc0() const { return utc0_; }

  /// TAI, TT and TDB at t seconds from the epoch. Domain: t finite.
  JulianDate tai(double t_s) const;
  JulianDate tt(double t_s) const;
  JulianDate tdb(double t_s) const;

  /// TAI - UTC at the epoch, ERFA's table [s] (37 from 2017 on).
  double taiMinusUtc0() const { return tai_minus_utc0_; }

  /// The UTC calendar instant t seconds from the epoch, across leap seconds
  /// (23:59:60.x inside one). Domain: t finite and the instant within
  /// 1900-01-01 to 2100-12-31; refused otherwise.
  Result<UtcTime> utc(double t_s) const;

  /// utc(t) as "YYYY-MM-DDTHH:MM:SS[.f]Z" with `decimals` in [0, 9] digits
  /// of the second, rounded (ERFA's d2dtf, which carries into the minute,
  /// the leap second and the day). Domain: as utc(), decimals in [0, 9].
  Result<UtcString> formatUtc(double t_s, int decimals = 3) const;

  /// The epoch dt_s seconds (of the run's t) after this one: the UTC
  /// instant utc(dt_s), to the nanosecond (the epoch's resolution), across
  /// leap seconds. A campaign's dispersed epoch (docs/montecarlo.md).
  /// Domain: dt_s finite, the instant a valid epoch (1900-2099); refused
  /// otherwise.
  Result<Epoch> shifted(double dt_s) const;

 private:
  Epoch() = default;  // through fromUtc or parse only

  UtcTime utc0_;
  double jd0_ = 0;              // the Julian date of 0h UTC of the epoch's day [d]
  double tai0_s_ = 0;           // TAI at t = 0, in SI seconds from jd0_ [s]
  double tai_minus_utc0_ = 0;   // [s]
};

}  // namespace keepout::sky
