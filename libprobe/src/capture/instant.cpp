// UTC calendar fields <-> Julian day, and ISO 8601 output. Calendar arithmetic is date.h's
// (proleptic Gregorian); what is ours is the leap-second convention of instant.h.
#include "probe/capture/instant.h"

#include "probe/core/error.h"

#include <date/date.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace probe {
namespace {

// Julian day of 1970-01-01T00:00 (the date.h sys_days epoch).
constexpr double kJdUnixEpoch = 2440587.5;

std::string field_error(const std::string& what, const std::string& field, double value,
                        const std::string& range) {
  std::ostringstream s;
  s << what << ": " << field << " " << value << " is outside " << range;
  return s.str();
}

date::sys_days civil_days(int year, int month, int day) {
  return date::sys_days(date::year(year) / date::month(static_cast<unsigned>(month)) /
                        date::day(static_cast<unsigned>(day)));
}

}  // namespace

void check_instant(const UtcInstant& t, const std::string& what) {
  // date::year's range; the solar code narrows it further to the SPA's -2000..6000.
  if (t.year < -32767 || t.year > 32767) {
    throw UsageError(field_error(what, "year", t.year, "[-32767, 32767]"));
  }
  if (t.month < 1 || t.month > 12) throw UsageError(field_error(what, "month", t.month, "[1, 12]"));
  const auto last =
      date::year_month_day_last(date::year(t.year), date::month_day_last(date::month(t.month)));
  const int days_in_month = static_cast<int>(static_cast<unsigned>(last.day()));
  if (t.day < 1 || t.day > days_in_month) {
    throw UsageError(field_error(what, "day", t.day, "[1, " + std::to_string(days_in_month) + "]"));
  }
  if (t.hour < 0 || t.hour > 23) throw UsageError(field_error(what, "hour", t.hour, "[0, 23]"));
  if (t.minute < 0 || t.minute > 59) {
    throw UsageError(field_error(what, "minute", t.minute, "[0, 59]"));
  }
  if (!std::isfinite(t.second) || t.second < 0.0 || t.second >= 61.0) {
    throw UsageError(field_error(what, "second", t.second, "[0, 61)"));
  }
  if (t.second >= 60.0 && !(t.hour == 23 && t.minute == 59)) {
    throw UsageError(what + ": second " + std::to_string(t.second) +
                     " is a leap second, which UTC only has as 23:59:60");
  }
}

double julian_day(const UtcInstant& t) {
  check_instant(t);
  const double days = civil_days(t.year, t.month, t.day).time_since_epoch().count();
  // A leap second is seconds 86400..86401 of its day: the day's fraction runs past 1 and the
  // next day starts one second "early", which is exactly what UT1 = UTC + (UT1 - UTC) needs, since
  // UT1 - UTC jumps by +1 s at that moment.
  const double seconds = (t.hour * 60.0 + t.minute) * 60.0 + t.second;
  return kJdUnixEpoch + days + seconds / 86400.0;
}

UtcInstant instant_from_julian_day(double jd) {
  if (!std::isfinite(jd)) throw UsageError("Julian day must be finite");
  const double shifted = jd - kJdUnixEpoch;  // days since 1970-01-01T00:00
  double day = std::floor(shifted);
  double seconds = (shifted - day) * 86400.0;
  if (seconds >= 86400.0) {  // rounding at the very end of a day
    day += 1.0;
    seconds = 0.0;
  }
  if (seconds < 0.0) seconds = 0.0;
  const date::year_month_day ymd{date::sys_days(date::days(static_cast<long>(day)))};
  UtcInstant t;
  t.year = static_cast<int>(ymd.year());
  t.month = static_cast<int>(static_cast<unsigned>(ymd.month()));
  t.day = static_cast<int>(static_cast<unsigned>(ymd.day()));
  t.hour = static_cast<int>(seconds / 3600.0);
  seconds -= t.hour * 3600.0;
  t.minute = static_cast<int>(seconds / 60.0);
  seconds -= t.minute * 60.0;
  t.second = seconds < 60.0 ? seconds : std::nextafter(60.0, 0.0);
  return t;
}

int day_of_year(const UtcInstant& t) {
  UtcInstant jan1;
  jan1.year = t.year;
  UtcInstant day = t;
  day.hour = day.minute = 0;
  day.second = 0.0;
  return static_cast<int>(std::lround(julian_day(day) - julian_day(jan1))) + 1;
}

std::string format_iso8601(const UtcInstant& t) {
  check_instant(t);
  // Work in whole milliseconds of the day so that rounding carries into minutes, hours and days.
  long long ms = std::llround(((t.hour * 60.0 + t.minute) * 60.0 + t.second) * 1000.0);
  date::sys_days day = civil_days(t.year, t.month, t.day);
  if (t.second >= 60.0) {
    ms = std::min(ms, 86400999LL);  // stay inside the leap second: 23:59:60.999 at most
  } else if (ms >= 86400000LL) {
    ms -= 86400000LL;
    day += date::days(1);
  }
  const date::year_month_day ymd{day};
  const int year = static_cast<int>(ymd.year());
  const long long leap = ms >= 86400000LL ? 1000 : 0;  // the 61st second of 23:59
  const long long of_day = ms - leap;
  const int hour = static_cast<int>(of_day / 3600000);
  const int minute = static_cast<int>(of_day / 60000 % 60);
  const int second = static_cast<int>(of_day / 1000 % 60 + leap / 1000);
  const int milli = static_cast<int>(ms % 1000);

  char buf[64];
  const char* year_format = (year >= 0 && year <= 9999) ? "%04d" : "%+05d";
  int n = std::snprintf(buf, sizeof buf, year_format, year);
  n += std::snprintf(buf + n, sizeof buf - n, "-%02u-%02uT%02d:%02d:%02d",
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()), hour,
                     minute, second);
  if (milli != 0) n += std::snprintf(buf + n, sizeof buf - n, ".%03d", milli);
  std::snprintf(buf + n, sizeof buf - n, "Z");
  return buf;
}

}  // namespace probe
