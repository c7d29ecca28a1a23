// The epoch and its time scales through ERFA (include/keepout/sky/epoch.hpp).

#include "keepout/sky/epoch.hpp"

#include <erfa.h>

#include <cmath>
#include <cstdio>

#include "keepout/sky/constants.hpp"

namespace keepout::sky {
namespace {

constexpr Error kBadFormat{ErrorCode::InvalidArgument,
                           "expected an ISO 8601 UTC instant YYYY-MM-DDTHH:MM:SS[.fff]Z "
                           "(1 to 9 decimals, a capital T and Z), for example 2027-06-01T00:00:00Z"};
constexpr Error kBadYear{ErrorCode::InvalidArgument,
                         "the year must be 1900 to 2099 (ERFA's ephemerides hold over 1900-2100)"};
constexpr Error kBadMonth{ErrorCode::InvalidArgument, "the month must be 1 to 12"};
constexpr Error kBadDay{ErrorCode::InvalidArgument, "the day is not in the month"};
constexpr Error kBadHour{ErrorCode::InvalidArgument, "the hour must be 0 to 23"};
constexpr Error kBadMinute{ErrorCode::InvalidArgument, "the minute must be 0 to 59"};
constexpr Error kBadSecond{ErrorCode::InvalidArgument,
                           "the second must be finite, in [0, 60), or in [60, 61) at 23:59 of a day "
                           "that ends with a leap second in ERFA's table (2016-12-31 is one)"};
constexpr Error kBadUtcTime{ErrorCode::InvalidArgument,
                         "the time from the epoch must be finite and stay within 1900-01-01 to 2100-12-31"};
constexpr Error kBadDecimals{ErrorCode::InvalidArgument, "a UTC string has 0 to 9 decimals of the second"};

// n decimal digits of s from position at, or -1 if one is not a digit.
int digits(std::string_view s, std::size_t at, std::size_t n) {
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    v = 10 * v + (s[i] - '0');
  }
  return v;
}

bool isLeapYear(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int daysInMonth(int y, int m) {
  constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return (m == 2 && isLeapYear(y)) ? 29 : kDays[m - 1];
}

// Rounds a time in seconds to the nanosecond, the resolution of the input:
// the TAI of a whole-second epoch is then a whole number of seconds, as the
// leap-second arithmetic expects, instead of a fraction of a day times 86400.
double toNanosecond(double s) { return std::round(s * 1e9) / 1e9; }

// A Julian date from jd0 + s seconds, with its fraction of a day in [0, 1).
JulianDate fromSeconds(double jd0, double s) {
  const double days = std::floor(s / kSecondsPerDay);
  return JulianDate{jd0 + days, (s - days * kSecondsPerDay) / kSecondsPerDay};
}

}  // namespace

Result<Epoch> Epoch::fromUtc(const UtcTime& u) {
  if (u.year < kMinEpochYear || u.year > kMaxEpochYear) return kBadYear;
  if (u.month < 1 || u.month > 12) return kBadMonth;
  if (u.day < 1 || u.day > daysInMonth(u.year, u.month)) return kBadDay;
  if (u.hour < 0 || u.hour > 23) return kBadHour;
  if (u.minute < 0 || u.minute > 59) return kBadMinute;
  if (!std::isfinite(u.second) || u.second < 0.0 || u.second >= 61.0) return kBadSecond;
  if (u.second >= 60.0 && (u.hour != 23 || u.minute != 59)) return kBadSecond;
  double utc1 = 0, utc2 = 0;
  // dtf2d: +1 is a "dubious year" (past ERFA's table or before 1960, where
  // TAI - UTC is taken as stated in the header), +2 a time past the end of a
  // day, which for a second in [60, 61) means that the day has no leap second.
  const int j = eraDtf2d("UTC", u.year, u.month, u.day, u.hour, u.minute, u.second, &utc1, &utc2);
  if (j < 0 || (j & 2) != 0) return kBadSecond;
  double tai1 = 0, tai2 = 0;
  if (eraUtctai(utc1, utc2, &tai1, &tai2) < 0) return kBadYear;
  Epoch e;
  e.utc0_ = u;
  e.jd0_ = utc1;  // dtf2d's first part is the day's Julian date at 0h
  e.tai0_s_ = toNanosecond(((tai1 - utc1) + tai2) * kSecondsPerDay);
  e.tai_minus_utc0_ = e.tai0_s_ - (3600.0 * u.hour + 60.0 * u.minute + u.second);
  return e;
}

Result<Epoch> Epoch::parse(std::string_view s) {
  // YYYY-MM-DDTHH:MM:SS is 19 characters; then ".f" with 1 to 9 digits; then Z.
  if (s.size() < 20 || s.back() != 'Z') return kBadFormat;
  if (s[4] != '-' || s[7] != '-' || s[10] != 'T' || s[13] != ':' || s[16] != ':') return kBadFormat;
  UtcTime u;
  u.year = digits(s, 0, 4);
  u.month = digits(s, 5, 2);
  u.day = digits(s, 8, 2);
  u.hour = digits(s, 11, 2);
  u.minute = digits(s, 14, 2);
  const int whole = digits(s, 17, 2);
  if (u.year < 0 || u.month < 0 || u.day < 0 || u.hour < 0 || u.minute < 0 || whole < 0) return kBadFormat;
  double fraction = 0.0;
  if (s.size() > 20) {
    const std::size_t n = s.size() - 21;  // the digits between '.' and 'Z'
    if (s[19] != '.' || n < 1 || n > 9) return kBadFormat;
    const int f = digits(s, 20, n);
    if (f < 0) return kBadFormat;
    fraction = f / std::pow(10.0, static_cast<double>(n));
  }
  u.second = whole + fraction;
  return fromUtc(u);
}

JulianDate Epoch::tai(double t_s) const { return fromSeconds(jd0_, tai0_s_ + t_s); }

JulianDate Epoch::tt(double t_s) const { return fromSeconds(jd0_, (tai0_s_ + kTtMinusTai) + t_s); }

JulianDate Epoch::tdb(double t_s) const {
  JulianDate d = tt(t_s);
  // Geocentric: no observer offset (u = v = 0), so UT1 and the longitude
  // drop out. The spacecraft's own term, (v_E/c).(r/c), is below 3 us in
  // LEO: the Moon moves 3 mm in it.
  d.jd2 += eraDtdb(d.jd1, d.jd2, 0.0, 0.0, 0.0, 0.0) / kSecondsPerDay;
  return d;
}

// The UTC calendar fields of a TAI date, the second rounded to `decimals`
// (eraD2dtf carries the rounding into the minute, a leap second and the
// day). False outside the domain of Epoch::utc.
static bool utcFields(const JulianDate& tai, int decimals, int& y, int& m, int& d, int hmsf[4]) {
  double utc1 = 0, utc2 = 0;
  if (eraTaiutc(tai.jd1, tai.jd2, &utc1, &utc2) < 0) return false;
  if (eraD2dtf("UTC", decimals, utc1, utc2, &y, &m, &d, hmsf) < 0) return false;
  return y >= kMinEpochYear && y <= kMaxEpochYear + 1;
}

Result<UtcTime> Epoch::utc(double t_s) const {
  int y = 0, m = 0, d = 0, hmsf[4] = {0, 0, 0, 0};
  if (!std::isfinite(t_s) || !utcFields(tai(t_s), 9, y, m, d, hmsf)) return kBadUtcTime;
  return UtcTime{y, m, d, hmsf[0], hmsf[1], hmsf[2] + hmsf[3] * 1e-9};
}

Result<UtcString> Epoch::formatUtc(double t_s, int decimals) const {
  if (decimals < 0 || decimals > 9) return kBadDecimals;
  int y = 0, m = 0, d = 0, hmsf[4] = {0, 0, 0, 0};
  if (!std::isfinite(t_s) || !utcFields(tai(t_s), decimals, y, m, d, hmsf)) return kBadUtcTime;
  UtcString out;
  char* p = out.text.data();
  const std::size_t size = out.text.size();
  int n = std::snprintf(p, size, "%04d-%02d-%02dT%02d:%02d:%02d", y, m, d, hmsf[0], hmsf[1], hmsf[2]);
  if (decimals > 0) n += std::snprintf(p + n, size - n, ".%0*d", decimals, hmsf[3]);
  std::snprintf(p + n, size - n, "Z");
  return out;
}

Result<Epoch> Epoch::shifted(double dt_s) const {
  const Result<UtcTime> u = utc(dt_s);
  if (!u) return u.error();
  return fromUtc(*u);
}

}  // namespace keepout::sky
