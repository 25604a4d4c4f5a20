// ISO 8601 times, local times in IANA zones (date/tz over the system tz database) and the
// capture times image files record (instant.h, second half).
#include "probe/core/error.h"
#include "probe/core/image.h"
#include "probe/capture/instant.h"

#include <date/date.h>
#include <date/tz.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace probe {
namespace {

using Seconds = std::chrono::seconds;

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// "+03:00", "-05:30", "+00:00".
std::string format_offset(double offset_s) {
  const long total = std::lround(offset_s / 60.0);
  const int a = static_cast<int>(std::labs(total) % (100 * 60));  // offsets are below 26 h
  char buf[16];
  std::snprintf(buf, sizeof buf, "%c%02d:%02d", total < 0 ? '-' : '+', a / 60, a % 60);
  return buf;
}

// "02:30" of a local time.
std::string format_hhmm(date::local_seconds t) {
  const auto d = date::floor<date::days>(t);
  const date::hh_mm_ss<Seconds> hms(t - d);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d:%02d", static_cast<int>(hms.hours().count()),
                static_cast<int>(hms.minutes().count()));
  return buf;
}

date::year_month_day ymd_of(const UtcInstant& t) {
  return date::year(t.year) / date::month(static_cast<unsigned>(t.month)) / date::day(static_cast<unsigned>(t.day));
}

// Whole seconds since 1970 of the fields (second floored), as a count, and the fraction.
long long whole_seconds(const UtcInstant& t, double* fraction) {
  const double s = std::floor(t.second);
  *fraction = t.second - s;
  const auto days = date::sys_days(ymd_of(t)).time_since_epoch().count();
  return ((static_cast<long long>(days) * 24 + t.hour) * 60 + t.minute) * 60 + static_cast<long long>(s);
}

UtcInstant fields_of(long long seconds, double fraction) {
  const date::sys_seconds t{Seconds(seconds)};
  const auto day = date::floor<date::days>(t);
  const date::year_month_day ymd(day);
  const date::hh_mm_ss<Seconds> hms(t - day);
  UtcInstant u;
  u.year = static_cast<int>(ymd.year());
  u.month = static_cast<int>(static_cast<unsigned>(ymd.month()));
  u.day = static_cast<int>(static_cast<unsigned>(ymd.day()));
  u.hour = static_cast<int>(hms.hours().count());
  u.minute = static_cast<int>(hms.minutes().count());
  u.second = static_cast<double>(hms.seconds().count()) + fraction;
  return u;
}

// The fields' calendar and clock ranges, the seconds left to the caller (leap seconds).
void check_fields(const UtcInstant& t, const std::string& what) {
  UtcInstant c = t;
  c.second = 0.0;
  check_instant(c, what);
  if (!std::isfinite(t.second) || t.second < 0.0 || t.second >= 61.0)
    throw UsageError(what + ": second " + std::to_string(t.second) + " is outside [0, 60)");
}

// Wall-clock fields with a fixed offset (local − UTC, seconds) → UTC. A leap second must land
// on 23:59:60 UTC of a day that had one.
UtcInstant apply_offset(const UtcInstant& wall, double offset_s, const std::string& what) {
  check_fields(wall, what);
  const bool leap = wall.second >= 60.0;
  UtcInstant w = wall;
  if (leap) w.second -= 1.0;  // through 23:59:59.x, then back
  double frac = 0.0;
  const long long s = whole_seconds(w, &frac);
  const double shift = frac - offset_s;
  const double whole = std::floor(shift);
  UtcInstant u = fields_of(s + static_cast<long long>(whole), shift - whole);
  if (!leap) return u;
  if (!(u.hour == 23 && u.minute == 59 && u.second >= 59.0))
    throw UsageError(what + ": a leap second (second 60) is only 23:59:60 UTC, and this is " +
                     format_iso8601(u).substr(11, 8) + " UTC plus one second");
  const auto& leaps = date::get_tzdb().leap_seconds;
  // Why: tzdata lists each leap second by the instant after it (the next day's 00:00 UTC).
  const date::sys_seconds next_day{Seconds(whole_seconds(UtcInstant{u.year, u.month, u.day, 0, 0, 0.0}, &frac) + 86400)};
  if (!leaps.empty() && std::find(leaps.begin(), leaps.end(), next_day) == leaps.end()) {
    const date::year_month_day last(date::floor<date::days>(leaps.back().date() - Seconds(1)));
    std::ostringstream s_last;
    s_last << last;
    char day[16];
    std::snprintf(day, sizeof day, "%04d-%02d-%02d", u.year, u.month, u.day);
    throw UsageError(what + ": " + day + " had no leap second (tzdata lists " + std::to_string(leaps.size()) +
                     ", the last at the end of " + s_last.str() + ")");
  }
  u.second += 1.0;
  return u;
}

// Reads exactly n digits at s[i].
bool digits(const std::string& s, std::size_t& i, int n, int* v) {
  if (i + static_cast<std::size_t>(n) > s.size()) return false;
  int x = 0;
  for (int k = 0; k < n; ++k) {
    const char c = s[i + static_cast<std::size_t>(k)];
    if (c < '0' || c > '9') return false;
    x = x * 10 + (c - '0');
  }
  *v = x;
  i += static_cast<std::size_t>(n);
  return true;
}

enum class Designator { kLocal, kUtc, kOffset };

struct Fields {
  UtcInstant wall;
  Designator designator = Designator::kLocal;
  double offset_s = 0.0;  // local − UTC
};

// YYYY<ds>MM<ds>DD<sep>HH:MM[:SS[.fff]][Z|±hh[:mm]] with the date separator ds ('-' for ISO
// 8601, ':' for EXR and Radiance); `zone_allowed` says whether a designator may follow.
bool parse_fields(const std::string& s, char ds, bool zone_allowed, Fields* f) {
  std::size_t i = 0;
  UtcInstant& w = f->wall;
  if (!digits(s, i, 4, &w.year) || i >= s.size() || s[i++] != ds || !digits(s, i, 2, &w.month) ||
      i >= s.size() || s[i++] != ds || !digits(s, i, 2, &w.day))
    return false;
  if (i >= s.size() || !(s[i] == 'T' || s[i] == 't' || s[i] == ' ')) return false;
  ++i;
  if (!digits(s, i, 2, &w.hour) || i >= s.size() || s[i++] != ':' || !digits(s, i, 2, &w.minute)) return false;
  w.second = 0.0;
  if (i < s.size() && s[i] == ':') {
    ++i;
    int sec = 0;
    if (!digits(s, i, 2, &sec)) return false;
    w.second = sec;
    if (i < s.size() && (s[i] == '.' || s[i] == ',')) {
      ++i;
      double scale = 0.1, frac = 0.0;
      const std::size_t start = i;
      for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, scale *= 0.1) frac += (s[i] - '0') * scale;
      if (i == start) return false;
      w.second += frac;
    }
  }
  if (i == s.size()) return true;
  if (!zone_allowed) return false;
  if ((s[i] == 'Z' || s[i] == 'z') && i + 1 == s.size()) {
    f->designator = Designator::kUtc;
    return true;
  }
  int sign = 0;
  if (s[i] == '+') sign = 1, ++i;
  else if (s[i] == '-') sign = -1, ++i;
  else if (s.compare(i, 3, "\xe2\x88\x92") == 0) sign = -1, i += 3;  // U+2212 minus sign
  else return false;
  int hh = 0, mm = 0;
  if (!digits(s, i, 2, &hh)) return false;
  if (i < s.size() && s[i] == ':') ++i;
  if (i < s.size() && !digits(s, i, 2, &mm)) return false;
  if (i != s.size() || hh > 23 || mm > 59) return false;
  f->designator = Designator::kOffset;
  f->offset_s = sign * (hh * 3600.0 + mm * 60.0);
  return true;
}

const date::time_zone* find_zone(const std::string& zone) {
  try {
    return date::locate_zone(zone);
  } catch (const std::exception&) {
    throw UsageError("unknown time zone " + quoted(zone) +
                     " (an IANA name such as Europe/Moscow or America/New_York, from the system tz database)");
  }
}

// "YYYY:MM:DD HH:MM:SS" as EXR capDate and Radiance CAPDATE/GMT write it.
UtcInstant parse_attribute_date(const std::string& name, const std::string& raw) {
  Fields f;
  const std::string value = trim(raw);
  if (!parse_fields(value, ':', false, &f) || value.size() != 19)
    throw DataError("", name + " " + quoted(raw) + " is not YYYY:MM:DD HH:MM:SS");
  try {
    check_fields(f.wall, name + " " + quoted(raw));
  } catch (const UsageError& e) {
    throw DataError("", e.what());
  }
  return f.wall;
}

double parse_attribute_number(const std::string& name, const std::string& raw) {
  const std::string v = trim(raw);
  double x = 0.0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc() || end != v.data() + v.size() || !std::isfinite(x))
    throw DataError("", name + " " + quoted(raw) + " is not a number");
  return x;
}

}  // namespace

ParsedTime local_time_to_utc(const UtcInstant& wall, const std::string& zone, AmbiguousLocalTime ambiguous,
                             const std::string& what) {
  if (zone.empty()) throw UsageError(what + " is a local time: give Z, an offset (+03:00) or a time zone");
  const date::time_zone* tz = find_zone(zone);
  check_fields(wall, what);
  if (wall.second >= 60.0)
    throw UsageError(what + ": a leap second (23:59:60) needs Z or an offset; local clocks in " + zone +
                     " do not show it");
  double frac = 0.0;
  const date::local_seconds local{Seconds(whole_seconds(wall, &frac))};
  const date::local_info info = tz->get_info(local);
  const date::sys_info* chosen = &info.first;
  if (info.result == date::local_info::nonexistent) {
    const date::sys_seconds change = info.first.end;
    const date::local_seconds before{change.time_since_epoch() + info.first.offset};
    const date::local_seconds after{change.time_since_epoch() + info.second.offset};
    throw UsageError(what + " does not exist in " + zone + ": clocks went forward from " + format_hhmm(before) +
                     " to " + format_hhmm(after) + " (" + format_offset(info.first.offset.count()) + " " +
                     info.first.abbrev + " to " + format_offset(info.second.offset.count()) + " " +
                     info.second.abbrev + ")");
  }
  if (info.result == date::local_info::ambiguous) {
    if (ambiguous == AmbiguousLocalTime::kError) {
      auto utc_at = [&](const date::sys_info& i) {
        return format_iso8601(apply_offset(wall, static_cast<double>(i.offset.count()), what));
      };
      const date::sys_seconds change = info.first.end;
      const date::local_seconds before{change.time_since_epoch() + info.first.offset};
      const date::local_seconds after{change.time_since_epoch() + info.second.offset};
      throw UsageError(what + " happens twice in " + zone + " (clocks went back from " + format_hhmm(before) +
                       " to " + format_hhmm(after) + "): at " + format_offset(info.first.offset.count()) + " " +
                       info.first.abbrev + " it is " + utc_at(info.first) + ", at " +
                       format_offset(info.second.offset.count()) + " " + info.second.abbrev + " " +
                       utc_at(info.second) + "; give the offset (or choose the earliest or latest)");
    }
    if (ambiguous == AmbiguousLocalTime::kLatest) chosen = &info.second;
  }
  ParsedTime p;
  p.utc_offset_s = static_cast<double>(chosen->offset.count());
  p.utc = apply_offset(wall, p.utc_offset_s, what);
  p.zone = zone;
  p.abbreviation = chosen->abbrev;
  return p;
}

ParsedTime parse_time(const std::string& input, const std::string& zone, AmbiguousLocalTime ambiguous) {
  const std::string text = trim(input);
  const std::string what = "time " + quoted(text);
  Fields f;
  if (!parse_fields(text, '-', true, &f))
    throw UsageError(what + " is not ISO 8601 YYYY-MM-DDTHH:MM[:SS[.fff]] with Z, an offset (+03:00) or "
                     "nothing (local time)");
  if (f.designator == Designator::kLocal) {
    if (zone.empty())
      throw UsageError(what + " is a local time: give Z, an offset (+03:00) or a time zone");
    return local_time_to_utc(f.wall, zone, ambiguous, what);
  }
  ParsedTime p;
  p.utc_offset_s = f.offset_s;
  p.utc = apply_offset(f.wall, f.offset_s, what);
  return p;
}

std::optional<CaptureTime> capture_time(const ImageMeta& meta, const std::string& zone,
                                        AmbiguousLocalTime ambiguous) {
  auto get = [&](const char* key) -> const std::string* {
    const auto it = meta.extra.find(key);
    return it == meta.extra.end() ? nullptr : &it->second;
  };
  auto as_data_error = [](auto&& f) {
    try {
      return f();
    } catch (const UsageError& e) {
      throw DataError("", e.what());
    }
  };
  if (const std::string* gmt = get("GMT")) {
    const UtcInstant u = parse_attribute_date("GMT", *gmt);
    CaptureTime c;
    c.source = "GMT";
    c.time.utc = as_data_error([&] { return apply_offset(u, 0.0, "GMT " + quoted(*gmt)); });
    if (const std::string* local = get("CAPDATE")) {
      const UtcInstant l = parse_attribute_date("CAPDATE", *local);
      double fl = 0.0, fu = 0.0;
      const long long diff = whole_seconds(l, &fl) - whole_seconds(u, &fu);
      if (std::llabs(diff) > 26 * 3600)
        throw DataError("", "CAPDATE " + quoted(*local) + " and GMT " + quoted(*gmt) + " are more than 26 h apart");
      c.time.utc_offset_s = static_cast<double>(diff) + (fl - fu);
    }
    return c;
  }
  const std::string* cap = get("capDate");
  const char* cap_name = "capDate";
  if (!cap) {
    cap = get("CAPDATE");
    cap_name = "CAPDATE";
  }
  if (!cap) return std::nullopt;
  const UtcInstant wall = parse_attribute_date(cap_name, *cap);
  const std::string what = std::string(cap_name) + " " + quoted(*cap);
  CaptureTime c;
  if (const std::string* off = std::string(cap_name) == "capDate" ? get("utcOffset") : nullptr) {
    const double utc_minus_local = parse_attribute_number("utcOffset", *off);
    if (std::fabs(utc_minus_local) > 26 * 3600.0)
      throw DataError("", "utcOffset " + quoted(*off) + " is more than 26 h");
    c.source = "capDate+utcOffset";
    c.time.utc_offset_s = -utc_minus_local;
    c.time.utc = as_data_error([&] { return apply_offset(wall, c.time.utc_offset_s, what); });
    return c;
  }
  if (zone.empty())
    throw UsageError(what + " is local time and the file records no UTC offset: give the time zone");
  c.source = cap_name;
  c.time = local_time_to_utc(wall, zone, ambiguous, what);
  return c;
}

}  // namespace probe
