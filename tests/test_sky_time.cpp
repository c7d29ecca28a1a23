// The epoch and its time scales (include/keepout/sky/epoch.hpp; docs/sky.md,
// "Time"; docs/theory.md, SK1). Oracles: the Julian date of a calendar date
// by Fliegel & Van Flandern's integer algorithm, TT - TAI = 32.184 s by
// definition, the IERS leap-second history (TAI - UTC = 36 s through 2016,
// 37 s from 2017-01-01), and the Astronomical Almanac's TDB - TT.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <string_view>

#include "keepout/sky/epoch.hpp"
#include "sky_oracles.hpp"
#include "test_support.hpp"

namespace sky_time_test {

using keepout::sky::Epoch;
using keepout::sky::JulianDate;
using keepout::sky::UtcTime;

Epoch parse(std::string_view s) {
  auto e = Epoch::parse(s);
  EXPECT_TRUE(e.ok()) << s << ": " << (e.ok() ? "" : e.error().message);
  return e.ok() ? *e : Epoch::parse("2000-01-01T00:00:00Z").value();
}

// A date minus another, in seconds, without forming either sum.
double secondsBetween(const JulianDate& later, const JulianDate& earlier) {
  return ((later.jd1 - earlier.jd1) + (later.jd2 - earlier.jd2)) * 86400.0;
}

// TAI - UTC or TT - UTC at an epoch, against the oracle's UTC Julian date.
double scaleMinusUtc(const JulianDate& d, const UtcTime& u) {
  const double utc = sky_oracle::julianDate(u.year, u.month, u.day, 0.0);
  const double sod = 3600.0 * u.hour + 60.0 * u.minute + u.second;
  return ((d.jd1 - utc) + d.jd2) * 86400.0 - sod;
}

std::string formatted(const Epoch& e, double t, int decimals = 3) {
  auto s = e.formatUtc(t, decimals);
  EXPECT_TRUE(s.ok());
  return s.ok() ? std::string(s->view()) : std::string();
}

TEST(SkyTime, ParsesStrictIso8601) {
  const Epoch a = parse("2027-06-01T00:00:00Z");
  EXPECT_EQ(a.utc0().year, 2027);
  EXPECT_EQ(a.utc0().month, 6);
  EXPECT_EQ(a.utc0().day, 1);
  const Epoch b = parse("2031-12-24T13:45:07.25Z");
  EXPECT_EQ(b.utc0().hour, 13);
  EXPECT_EQ(b.utc0().minute, 45);
  EXPECT_EQ(b.utc0().second, 7.25);
  EXPECT_NEAR(parse("2031-12-24T13:45:07.123456789Z").utc0().second, 7.123456789, 1e-15);
  parse("2028-02-29T00:00:00Z");  // a leap year's day
  // Every way of not being the format, each refused with the format's rule.
  for (const char* bad : {"", "2027-06-01", "2027-06-01 00:00:00Z", "2027-06-01T00:00:00", "2027-06-01T00:00:00+00:00",
                          "2027-06-01t00:00:00Z", "2027-06-01T00:00:00z", "2027-6-01T00:00:00Z", "27-06-01T00:00:00Z",
                          "2027-06-01T00:00:0aZ", "2027-06-01T00:00:00.Z", "2027-06-01T00:00:00.1234567890Z",
                          "2027-06-01T00:00:00,5Z", " 2027-06-01T00:00:00Z", "2027-06-01T00:00:00Z ", "+2027-06-01T00:00:00Z"}) {
    const auto e = Epoch::parse(bad);
    ASSERT_FALSE(e.ok()) << "accepted: '" << bad << "'";
    EXPECT_NE(std::string(e.error().message).find("YYYY-MM-DDTHH:MM:SS"), std::string::npos) << bad;
  }
}

TEST(SkyTime, RefusesOutOfRangeFieldsNamingTheRule) {
  const struct {
    const char* text;
    const char* rule;
  } cases[] = {
      {"1899-12-31T23:59:59Z", "1900 to 2099"}, {"2100-01-01T00:00:00Z", "1900 to 2099"},
      {"0000-01-01T00:00:00Z", "1900 to 2099"}, {"2027-13-01T00:00:00Z", "month"},
      {"2027-00-01T00:00:00Z", "month"},        {"2027-02-29T00:00:00Z", "day"},
      {"2027-04-31T00:00:00Z", "day"},          {"2027-06-00T00:00:00Z", "day"},
      {"2027-06-01T24:00:00Z", "hour"},         {"2027-06-01T23:60:00Z", "minute"},
      {"2027-06-01T12:00:60Z", "leap second"},  {"2027-06-01T23:59:61Z", "leap second"},
  };
  for (const auto& c : cases) {
    const auto e = Epoch::parse(c.text);
    ASSERT_FALSE(e.ok()) << "accepted " << c.text;
    EXPECT_NE(std::string(e.error().message).find(c.rule), std::string::npos) << c.text << ": " << e.error().message;
  }
  UtcTime nan_second;
  nan_second.second = std::nan("");
  EXPECT_FALSE(Epoch::fromUtc(nan_second).ok());
  // The edges of the range are in it.
  parse("1900-01-01T00:00:00Z");
  parse("2099-12-31T23:59:59.999Z");
}

TEST(SkyTime, TtMinusUtcIs69p184sIn2027) {
  const Epoch e = parse("2027-06-01T00:00:00Z");
  // 37 leap seconds (TAI - UTC) and TT - TAI = 32.184 s.
  EXPECT_NEAR(scaleMinusUtc(e.tt(0.0), e.utc0()), 69.184, 1e-9);
  EXPECT_NEAR(scaleMinusUtc(e.tai(0.0), e.utc0()), 37.0, 1e-9);
  EXPECT_EQ(e.taiMinusUtc0(), 37.0);
  // Everywhere after the last leap second (2017-01-01) and through 2040.
  kt::Rng rng = kt::makeRng(3301);
  for (int k = 0; k < 200; ++k) {
    UtcTime u;
    u.year = 2017 + static_cast<int>(kt::uniform(rng, 0.0, 24.0));
    u.month = 1 + static_cast<int>(kt::uniform(rng, 0.0, 12.0));
    u.day = 1 + static_cast<int>(kt::uniform(rng, 0.0, 28.0));
    u.hour = static_cast<int>(kt::uniform(rng, 0.0, 24.0));
    u.minute = static_cast<int>(kt::uniform(rng, 0.0, 60.0));
    u.second = std::floor(kt::uniform(rng, 0.0, 60.0) * 1000.0) / 1000.0;
    const auto ep = Epoch::fromUtc(u);
    ASSERT_TRUE(ep.ok());
    EXPECT_NEAR(scaleMinusUtc(ep->tt(0.0), u), 69.184, 1e-6) << u.year << "-" << u.month << "-" << u.day;
  }
}

TEST(SkyTime, LeapSecondAtTheEndOf2016) {
  // 23:59:60 exists on 2016-12-31 (and 2015-06-30), nowhere else nearby.
  parse("2016-12-31T23:59:60Z");
  parse("2016-12-31T23:59:60.999999999Z");
  parse("2015-06-30T23:59:60Z");
  for (const char* bad : {"2015-12-31T23:59:60Z", "2016-06-30T23:59:60Z", "2016-12-31T23:58:60Z",
                          "2016-12-30T23:59:60Z", "2016-12-31T23:59:61Z", "2017-01-01T00:00:60Z"})
    EXPECT_FALSE(Epoch::parse(bad).ok()) << bad;
  // TAI - UTC steps from 36 to 37 s.
  EXPECT_EQ(parse("2016-12-31T12:00:00Z").taiMinusUtc0(), 36.0);
  EXPECT_EQ(parse("2016-12-31T23:59:60.5Z").taiMinusUtc0(), 36.0);
  EXPECT_EQ(parse("2017-01-01T00:00:00Z").taiMinusUtc0(), 37.0);
  EXPECT_NEAR(scaleMinusUtc(parse("2016-12-31T12:00:00Z").tai(0), {2016, 12, 31, 12, 0, 0.0}), 36.0, 1e-9);
  EXPECT_NEAR(scaleMinusUtc(parse("2017-01-01T12:00:00Z").tai(0), {2017, 1, 1, 12, 0, 0.0}), 37.0, 1e-9);
  // The calendar second across it lasts two SI seconds; the one a day before, one.
  const double across = secondsBetween(parse("2017-01-01T00:00:00Z").tai(0), parse("2016-12-31T23:59:59Z").tai(0));
  const double ordinary = secondsBetween(parse("2016-12-31T00:00:00Z").tai(0), parse("2016-12-30T23:59:59Z").tai(0));
  EXPECT_NEAR(across, 2.0, 1e-9);
  EXPECT_NEAR(ordinary, 1.0, 1e-9);
  // And the day that holds it, 86401 s.
  EXPECT_NEAR(secondsBetween(parse("2017-01-01T00:00:00Z").tt(0), parse("2016-12-31T00:00:00Z").tt(0)), 86401.0, 1e-9);
}

TEST(SkyTime, UtcOfARunCrossesTheLeapSecond) {
  const Epoch e = parse("2016-12-31T23:59:59Z");
  EXPECT_EQ(formatted(e, 0.0), "2016-12-31T23:59:59.000Z");
  EXPECT_EQ(formatted(e, 1.0), "2016-12-31T23:59:60.000Z");
  EXPECT_EQ(formatted(e, 1.5), "2016-12-31T23:59:60.500Z");
  EXPECT_EQ(formatted(e, 2.0), "2017-01-01T00:00:00.000Z");
  EXPECT_EQ(formatted(e, 2.0, 0), "2017-01-01T00:00:00Z");
  EXPECT_EQ(formatted(e, -86400.0), "2016-12-30T23:59:59.000Z");
  EXPECT_EQ(formatted(e, 86401.0), "2017-01-01T23:59:59.000Z");  // a day later is 86401 s
  const auto u = e.utc(1.25);
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->minute, 59);
  EXPECT_NEAR(u->second, 60.25, 1e-9);
  // Through the leap second, the strings increase with t and never repeat.
  std::string last;
  for (double t = -3.0; t <= 5.0; t += 0.125) {
    const std::string s = formatted(e, t);
    EXPECT_GT(s, last) << "t = " << t;
    last = s;
  }
  EXPECT_FALSE(e.formatUtc(0.0, 10).ok());
  EXPECT_FALSE(e.formatUtc(std::nan(""), 3).ok());
  EXPECT_FALSE(e.utc(1e10).ok());  // 2333
}

TEST(SkyTime, UtcRoundTripsThroughAnEpoch) {
  // utc(t) read back as an epoch is the same TAI instant.
  const Epoch e = parse("2019-03-07T05:06:07.5Z");
  kt::Rng rng = kt::makeRng(3302);
  for (int k = 0; k < 300; ++k) {
    const double t = kt::uniform(rng, -3e8, 3e8);  // +-9.5 years, across the 2016 leap second
    const auto u = e.utc(t);
    ASSERT_TRUE(u.ok());
    const auto back = Epoch::fromUtc(*u);
    ASSERT_TRUE(back.ok()) << t;
    EXPECT_NEAR(secondsBetween(back->tai(0), e.tai(t)), 0.0, 3e-9) << t;  // d2dtf to the ns, and the epoch to the ns
  }
}

TEST(SkyTime, TwoPartDatesKeepNanoseconds) {
  const Epoch e = parse("2030-01-01T00:00:00.123Z");
  for (double t : {1e-9, 1e-3, 0.5, 1e3, 86400.0, 1e6, 1e8, -1e7}) {
    // The resolution is that of t itself (an ulp of 1e8 s is 15 ns) or of a
    // day's fraction (1e-16 d = 1e-11 s), whichever is coarser.
    const double resolution = 2e-11 + 2.3e-16 * std::fabs(t);
    EXPECT_NEAR(secondsBetween(e.tt(t), e.tt(0)), t, resolution) << t;
    EXPECT_NEAR(secondsBetween(e.tt(t), e.tai(t)), 32.184, resolution) << t;
    const JulianDate d = e.tt(t);
    EXPECT_EQ(d.jd1 - std::floor(d.jd1), 0.5) << "jd1 is a day at 0h";
    EXPECT_GE(d.jd2, 0.0);
    EXPECT_LT(d.jd2, 1.0);
  }
}

TEST(SkyTime, TdbMinusTtMatchesTheAlmanac) {
  // ERFA's full series against the Almanac's two terms (30 us) over 2020-2040.
  const Epoch e = parse("2020-01-01T00:00:00Z");
  kt::Rng rng = kt::makeRng(3303);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = kt::uniform(rng, 0.0, 21.0 * 365.25 * 86400.0);
    const JulianDate tt = e.tt(t);
    const double dtdb = secondsBetween(e.tdb(t), tt);
    EXPECT_LE(std::fabs(dtdb), 1.8e-3);
    worst = std::max(worst, std::fabs(dtdb - sky_oracle::tdbMinusTt(tt.jd1 + tt.jd2)));
  }
  kt::report("TDB - TT vs the Almanac's approximation, 2020-2040 [s]", worst);
  EXPECT_LT(worst, 5e-5);
}

TEST(SkyTime, Before1960TaiMinusUtcIsZero) {
  // UTC begins in 1960; ERFA reads an earlier instant as TAI (epoch.hpp).
  EXPECT_EQ(parse("1950-01-01T00:00:00Z").taiMinusUtc0(), 0.0);
  EXPECT_NEAR(parse("1965-01-01T00:00:00Z").taiMinusUtc0(), 3.54013, 1e-5);  // the 1960s' drifting offset
}

}  // namespace sky_time_test
