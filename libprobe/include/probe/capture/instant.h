// A UTC instant as calendar fields, and the parsing of the time notations users give:
// ISO 8601 with Z or an offset, local date-times in an IANA zone (date/tz with the system
// time-zone database, daylight saving handled), and capture times stored in image files.
#pragma once

#include <optional>
#include <string>

namespace probe {

// Calendar fields of a UTC instant. second is in [0, 61): 60.x is a leap second (23:59:60),
// accepted as UTC defines it; the solar code turns it into a continuous time scale.
struct UtcInstant {
  int year = 2000;
  int month = 1;
  int day = 1;
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

// Throws probe::UsageError unless t names a real UTC instant of the proleptic Gregorian
// calendar: month 1-12, day within its month, hour 0-23, minute 0-59, second finite in [0, 60),
// or in [60, 61) only at 23:59 (a leap second). `what` names the input in the message.
void check_instant(const UtcInstant& t, const std::string& what = "time");

// Julian day of the UTC calendar fields, proleptic Gregorian calendar (ISO 8601; the SPA's eq. 4
// switches to the Julian calendar before 1582-10-15, which no capture time needs). A leap second
// reads as seconds 86400..86401 of its day, so the value is continuous across it when the caller
// adds UT1 - UTC. Throws probe::UsageError for invalid fields (check_instant).
double julian_day(const UtcInstant& t);
// Inverse of julian_day for ordinary instants (never produces second >= 60); exact to the
// resolution of a double Julian day (about 40 microseconds today). Throws probe::UsageError for a
// non-finite jd.
UtcInstant instant_from_julian_day(double jd);
// "2024-03-20T03:06:00Z", or "2024-03-20T03:06:00.250Z" when the seconds, rounded to the
// millisecond, have a fraction; a leap second prints as 23:59:60.x. Years outside 0000..9999 get
// ISO 8601's expanded form with a sign ("-0500-03-01T12:00:00Z").
std::string format_iso8601(const UtcInstant& t);
// The day of the year (1…366) of the instant's calendar date.
int day_of_year(const UtcInstant& t);

}  // namespace probe

// ---------------------------------------------------------------------------------------------
// Parsing the time notations users give and files record (src/capture/instant_parse.cpp).

namespace probe {

struct ImageMeta;  // probe/core/image.h

// What to do with a local time that happens twice, in the hour after clocks go back.
enum class AmbiguousLocalTime {
  kError,     // probe::UsageError naming both offsets
  kEarliest,  // the first occurrence (still summer time)
  kLatest,    // the second occurrence
};

// A parsed time: the UTC instant and how the text related it to local time.
struct ParsedTime {
  UtcInstant utc;
  double utc_offset_s = 0.0;  // local time − UTC (+03:00 → 10800); 0 for Z
  std::string zone;           // the IANA zone a local time was read in; empty for Z or an offset
  std::string abbreviation;   // that zone's abbreviation at the instant ("CEST"); empty without a zone
};

// Parses ISO 8601 date and time: "2024-06-01T12:30:00Z", "2024-06-01T12:30:00.25+03:00",
// "2024-06-01 12:30-05", "2024-06-01T12:30:00+0530" (seconds optional, fraction with . or ,;
// T, t or one space between date and time; the date in extended form YYYY-MM-DD). Without Z or
// an offset the text is a local time in `zone` (an IANA name such as "Europe/Moscow", through
// date/tz and the system tz database). A leap second (23:59:60, with a fraction) only with Z or
// an offset, and only at the end of a UTC day that had one (tzdata's leap-second list).
// Throws probe::UsageError naming the text when it is malformed or out of range, a local time
// has no zone, the zone is unknown, the local time falls in a spring-forward gap ("does not
// exist"), or it is ambiguous and `ambiguous` is kError (the message gives both offsets).
ParsedTime parse_time(const std::string& text, const std::string& zone = {},
                      AmbiguousLocalTime ambiguous = AmbiguousLocalTime::kError);

// The UTC instant of wall-clock calendar fields in an IANA zone, by the rules of parse_time.
// `what` names the input in error messages.
ParsedTime local_time_to_utc(const UtcInstant& wall_clock, const std::string& zone,
                             AmbiguousLocalTime ambiguous = AmbiguousLocalTime::kError,
                             const std::string& what = "local time");

// The capture time an image's metadata records (ImageMeta::extra), and which attributes gave it.
struct CaptureTime {
  ParsedTime time;
  std::string source;  // "GMT", "CAPDATE", "capDate+utcOffset" or "capDate"
};
// In order: Radiance GMT= (UTC; with CAPDATE= the offset is their difference); EXR capDate
// (local "YYYY:MM:DD HH:MM:SS") with utcOffset (seconds, UTC − local: OpenEXR's
// ImfStandardAttributes.h, "UTC == local time + utcOffset"); a capDate or CAPDATE alone is local
// time and is read in `zone`. Returns nullopt when the metadata has no capture time. Throws
// probe::DataError for a malformed attribute, probe::UsageError for a local capture time
// without a zone (or in a gap, or ambiguous under kError).
std::optional<CaptureTime> capture_time(const ImageMeta& meta, const std::string& zone = {},
                                        AmbiguousLocalTime ambiguous = AmbiguousLocalTime::kError);

}  // namespace probe
