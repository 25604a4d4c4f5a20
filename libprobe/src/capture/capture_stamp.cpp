// Capture time and place into image metadata (capture_metadata.h).
#include "probe/capture/capture_stamp.h"
#include "probe/core/number_format.h"

#include "probe/core/error.h"
#include "probe/core/image.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace probe {
namespace {

// "YYYY:MM:DD HH:MM:SS", the form of EXR capDate and Radiance CAPDATE / GMT.
std::string attribute_date(const UtcInstant& t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%04d:%02d:%02d %02d:%02d:%02d", t.year, t.month, t.day, t.hour, t.minute,
                static_cast<int>(t.second));
  return buf;
}

// The calendar fields of an instant shifted by offset_s, rounded to the whole second. Why through
// the Julian day: rounding 12:59:59.7 carries into the hour and the date, and a leap second
// (23:59:60) becomes the next day's 00:00:00, which local clocks show.
UtcInstant whole_second_fields(const UtcInstant& utc, double offset_s) {
  const double jd = julian_day(utc) + offset_s / 86400.0;
  // Why the quarter second: a Julian day holds a whole second only to ~20 µs, so converting the
  // rounded value back can give 29:59.99998 (written as :59); a quarter second into the second
  // and then its floor is that second, whichever way the conversion errs.
  UtcInstant t = instant_from_julian_day(std::round(jd * 86400.0) / 86400.0 + 0.25 / 86400.0);
  t.second = std::floor(t.second);
  return t;
}

}  // namespace

bool set_capture_metadata(const ParsedTime& time, double latitude_deg, double longitude_deg,
                          std::optional<double> altitude_m, ImageMeta* meta) {
  check_instant(time.utc, "capture time");
  if (!std::isfinite(latitude_deg) || !std::isfinite(longitude_deg) ||
      !std::isfinite(altitude_m.value_or(0.0)) || !std::isfinite(time.utc_offset_s))
    throw UsageError("capture place and UTC offset must be finite numbers");
  // Why 6 decimals: 0.1 m on the ground; EXR then stores them as 32-bit floats (about 4e-6°).
  const std::string lat = format_fixed(latitude_deg, 6), lon = format_fixed(longitude_deg, 6);
  meta->extra["latitude"] = lat;
  meta->extra["longitude"] = lon;
  meta->extra["LATLONG"] = lat + " " + lon;
  if (altitude_m) meta->extra["altitude"] = format_fixed(*altitude_m, 2);
  const UtcInstant local = whole_second_fields(time.utc, time.utc_offset_s);
  const UtcInstant utc = whole_second_fields(time.utc, 0.0);
  if (local.year < 0 || local.year > 9999 || utc.year < 0 || utc.year > 9999) return false;
  meta->extra["capDate"] = attribute_date(local);
  meta->extra["utcOffset"] = format_fixed(-std::round(time.utc_offset_s), 0);
  meta->extra["CAPDATE"] = attribute_date(local);
  meta->extra["GMT"] = attribute_date(utc);
  return true;
}

}  // namespace probe
