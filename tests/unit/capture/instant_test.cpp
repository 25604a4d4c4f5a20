// UtcInstant <-> Julian day against Meeus's published dates, leap seconds, round trips, ISO 8601
// output, and the field checks.
#include "probe/core/error.h"
#include "probe/capture/instant.h"

#include "utc_at.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using probe::UtcInstant;

using probe::testing::at;

// Julian days quoted in J. Meeus, Astronomical Algorithms (2nd ed.), ch. 7 (Gregorian dates), the
// J2000 epoch, the Unix epoch, and the Rata Die epoch (proleptic Gregorian 0001-01-01).
TEST(Instant, JulianDayOfPublishedDates) {
  // Why 1e-9 d (86 µs): a double Julian day near 2.4e6 resolves about 5e-10 d.
  EXPECT_NEAR(probe::julian_day(at(2000, 1, 1, 12)), 2451545.0, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1970, 1, 1)), 2440587.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1987, 1, 27)), 2446822.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1987, 6, 19, 12)), 2446966.0, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1988, 1, 27)), 2447187.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1988, 6, 19, 12)), 2447332.0, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1900, 1, 1)), 2415020.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1600, 1, 1)), 2305447.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1600, 12, 31)), 2305812.5, 1e-9);
  EXPECT_NEAR(probe::julian_day(at(1, 1, 1)), 1721425.5, 1e-9);
  // Meeus example 7.a: 1957 October 4.81 (Sputnik 1) = JD 2436116.31.
  EXPECT_NEAR(probe::julian_day(at(1957, 10, 4, 19, 26, 24.0)), 2436116.31, 1e-9);
  // The SPA report's worked example, 2003-10-17 12:30:30 at UTC−7 (published to 1e-6 d).
  EXPECT_NEAR(probe::julian_day(at(2003, 10, 17, 19, 30, 30.0)), 2452930.312847, 5e-7);
}

TEST(Instant, LeapSecondIsContinuous) {
  // 2016-12-31T23:59:60.5 is half a second after 23:59:60 and half a second before the next day's
  // 00:00:00 *in UT1 terms* once UT1 − UTC (which jumps by +1 s) is added: in the calendar count it
  // reads as second 86400.5 of Dec 31, i.e. 0.5 s after Jan 1 00:00:00.
  const double leap = probe::julian_day(at(2016, 12, 31, 23, 59, 60.5));
  const double before = probe::julian_day(at(2016, 12, 31, 23, 59, 59.5));
  const double next = probe::julian_day(at(2017, 1, 1));
  EXPECT_NEAR((leap - before) * 86400.0, 1.0, 1e-4);  // 1e-4 s: double JD resolution (40 µs)
  EXPECT_NEAR((leap - next) * 86400.0, 0.5, 1e-4);
}

TEST(Instant, RoundTripsThroughJulianDay) {
  std::mt19937 rng(20240320);
  std::uniform_int_distribution<int> year(-2000, 6000), month(1, 12), day(1, 28), hour(0, 23),
      minute(0, 59);
  std::uniform_real_distribution<double> second(0.0, 60.0);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const UtcInstant t = at(year(rng), month(rng), day(rng), hour(rng), minute(rng), second(rng));
    const UtcInstant u = probe::instant_from_julian_day(probe::julian_day(t));
    ASSERT_EQ(u.year, t.year);
    ASSERT_EQ(u.month, t.month);
    ASSERT_EQ(u.day, t.day);
    // A round trip may land just before a minute boundary: compare seconds of the day.
    const double st = (t.hour * 60 + t.minute) * 60 + t.second;
    const double su = (u.hour * 60 + u.minute) * 60 + u.second;
    worst = std::max(worst, std::abs(st - su));
    ASSERT_LT(u.second, 60.0);
  }
  // Why 1e-4 s: a double Julian day resolves 5e-10 d (43 µs) at JD ~ 4e6 (year 6000).
  EXPECT_LT(worst, 1e-4);
  const UtcInstant j2000 = probe::instant_from_julian_day(2451545.0);
  EXPECT_EQ(j2000.year, 2000);
  EXPECT_EQ(j2000.month, 1);
  EXPECT_EQ(j2000.day, 1);
  EXPECT_EQ(j2000.hour, 12);
  EXPECT_EQ(j2000.minute, 0);
  EXPECT_NEAR(j2000.second, 0.0, 1e-4);
  EXPECT_THROW(probe::instant_from_julian_day(std::numeric_limits<double>::quiet_NaN()),
               probe::UsageError);
}

TEST(Instant, FormatsIso8601) {
  EXPECT_EQ(probe::format_iso8601(at(2024, 3, 20, 3, 6, 0.0)), "2024-03-20T03:06:00Z");
  EXPECT_EQ(probe::format_iso8601(at(2024, 3, 20, 3, 6, 7.25)), "2024-03-20T03:06:07.250Z");
  EXPECT_EQ(probe::format_iso8601(at(2016, 12, 31, 23, 59, 60.5)), "2016-12-31T23:59:60.500Z");
  EXPECT_EQ(probe::format_iso8601(at(2016, 12, 31, 23, 59, 60.0)), "2016-12-31T23:59:60Z");
  // Rounding to the millisecond carries into the next day (and never out of a leap second).
  EXPECT_EQ(probe::format_iso8601(at(2023, 12, 31, 23, 59, 59.9996)), "2024-01-01T00:00:00Z");
  EXPECT_EQ(probe::format_iso8601(at(2016, 12, 31, 23, 59, 60.9999)), "2016-12-31T23:59:60.999Z");
  EXPECT_EQ(probe::format_iso8601(at(-500, 3, 1, 12)), "-0500-03-01T12:00:00Z");
  EXPECT_EQ(probe::format_iso8601(at(10000, 1, 1)), "+10000-01-01T00:00:00Z");
  EXPECT_EQ(probe::format_iso8601(at(0, 1, 1)), "0000-01-01T00:00:00Z");
}

TEST(Instant, RejectsInvalidFields) {
  EXPECT_NO_THROW(probe::check_instant(at(2024, 2, 29)));
  EXPECT_NO_THROW(probe::check_instant(at(2000, 2, 29)));
  EXPECT_NO_THROW(probe::check_instant(at(2016, 12, 31, 23, 59, 60.999)));
  EXPECT_THROW(probe::check_instant(at(2023, 2, 29)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2100, 2, 29)), probe::UsageError);  // not a leap year
  EXPECT_THROW(probe::check_instant(at(2024, 4, 31)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 0, 1)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 13, 1)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 0)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 24)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, -1)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 0, 60)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 0, 0, 61.0)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 0, 0, -0.5)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 12, 0, 60.5)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 23, 58, 60.0)), probe::UsageError);
  EXPECT_THROW(probe::check_instant(at(2024, 1, 1, 0, 0, std::nan(""))), probe::UsageError);
  EXPECT_THROW(probe::julian_day(at(2024, 2, 30)), probe::UsageError);
  EXPECT_THROW(probe::format_iso8601(at(2024, 2, 30)), probe::UsageError);
  try {
    probe::check_instant(at(2024, 13, 1), "--time");
    FAIL();
  } catch (const probe::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--time"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("month"), std::string::npos) << e.what();
  }
}

// Day of the year of the UTC date (1 = 1 January), leap years included.
TEST(Instant, DayOfYear) {
  EXPECT_EQ(probe::day_of_year(at(2005, 10, 5, 23)), 278);  // 31+28+31+30+31+30+31+31+30 + 5
  EXPECT_EQ(probe::day_of_year(at(2024, 12, 31, 23)), 366);
  EXPECT_EQ(probe::day_of_year(at(2024, 1, 1)), 1);
}

}  // namespace
