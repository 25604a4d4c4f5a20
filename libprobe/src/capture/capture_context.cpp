// Where, when and which way a probe was taken (probe/capture/capture_context.h).
#include "probe/capture/capture_context.h"

#include "probe/sky/atmosphere.h"
#include "probe/core/error.h"
#include "probe/core/math.h"
#include "probe/core/number_format.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace probe {

namespace {

bool is_clock_time(const std::string& t) {
  return t.find('-') == std::string::npos && t.find('T') == std::string::npos && t.find(':') != std::string::npos;
}

UtcInstant parse_date(const std::string& text) {
  UtcInstant d;
  char dash1 = 0, dash2 = 0;
  std::istringstream in(text);
  if (!(in >> d.year >> dash1 >> d.month >> dash2 >> d.day) || dash1 != '-' || dash2 != '-' ||
      !(in >> std::ws).eof())
    throw UsageError("--date wants YYYY-MM-DD, not \"" + text + "\"");
  check_instant(d, "--date");
  return d;
}

UtcInstant parse_clock(const std::string& text, UtcInstant day) {
  int h = 0, m = 0;
  double s = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  const std::string bad = "--time wants HH:MM[:SS] or ISO 8601, not \"" + text + "\"";
  if (!(in >> h >> c1 >> m) || c1 != ':') throw UsageError(bad);
  if (in >> c2) {
    if (c2 != ':' || !(in >> s)) throw UsageError(bad);
  }
  if (!(in >> std::ws).eof()) throw UsageError(bad);
  day.hour = h;
  day.minute = m;
  day.second = s;
  check_instant(day, "--time");
  return day;
}

UtcInstant add_hours(const UtcInstant& t, double hours) { return instant_from_julian_day(julian_day(t) + hours / 24.0); }

// The instant from --time, or the file's capture time; nullopt when neither gives one (then
// --date is there: the time follows from the sun).
std::optional<ParsedTime> given_time(const CaptureOptions& o, const ImageMeta& meta, const Place& place,
                                     const std::string& zone, const std::optional<UtcInstant>& date,
                                     std::string* how) {
  if (o.time && !is_clock_time(*o.time)) {
    if (o.date) throw UsageError("--time " + *o.time + " already has a date: drop --date");
    *how = "--time";
    return parse_time(*o.time, zone);
  }
  if (o.time) {
    std::optional<CaptureTime> cap;
    if (!date) {
      cap = capture_time(meta, zone);
      if (!cap) throw UsageError("--time " + *o.time + " needs --date YYYY-MM-DD (the file has no capture date)");
    }
    if (zone.empty())
      throw UsageError("--time " + *o.time + " is a local time and " + place_label(place) +
                       " has no time zone: give --tz ZONE, or --time in ISO 8601 with Z or an offset");
    UtcInstant wall = date ? *date : UtcInstant{};
    if (!date) {  // the capture's local date
      const UtcInstant local = add_hours(cap->time.utc, cap->time.utc_offset_s / 3600.0);
      wall.year = local.year, wall.month = local.month, wall.day = local.day;
    }
    *how = "--time";
    return local_time_to_utc(parse_clock(*o.time, wall), zone, AmbiguousLocalTime::kError, "--time");
  }
  if (!date) {
    if (auto cap = capture_time(meta, zone)) {
      *how = "the file's " + cap->source;
      return cap->time;
    }
  }
  return std::nullopt;
}

// The instant on `date` at which the sun stands at the extracted elevation: the crossing chosen
// by the azimuth the known orientation implies, or by options.morning.
ParsedTime time_from_sun(const CaptureOptions& o, const CaptureContext& c, const UtcInstant& date,
                         std::optional<double> orientation, double map_az, double map_el, const std::string& input,
                         std::string* how) {
  std::string window;
  const auto crossings = crossings_on_day(date, c.zone, c.site, map_el, &window);
  if (crossings.empty())
    throw DataError(input, "the sun never reaches the extracted sun's elevation " + format_fixed(map_el, 2) + " degrees in " +
                               place_label(c.place) + " on " + *o.date + ": wrong place, date or a tilted probe");
  std::optional<double> expected;
  if (orientation) expected = compass_azimuth_deg(map_az, *orientation);
  const int pick = choose_crossing(crossings, expected, o.morning);
  if (pick < 0) {
    std::string list;
    for (const auto& x : crossings)
      list += "\n  " + format_iso8601(x.utc) + " (" + (x.rising ? "morning" : "afternoon") + ", compass azimuth " +
              format_fixed(x.azimuth_deg, 2) + ", so --orientation " + format_fixed(orientation_from_sun(map_az, x.azimuth_deg), 2) +
              ")";
    throw UsageError("the sun stands at " + format_fixed(map_el, 2) + " degrees twice on " + *o.date + " in " +
                     place_label(c.place) + ": give --morning, --afternoon or --orientation" + list);
  }
  ParsedTime t;
  t.utc = crossings[pick].utc;
  *how = std::string("derived from the extracted sun's elevation ") + format_fixed(map_el, 3) + "° (" +
         (crossings[pick].rising ? "morning" : "afternoon") +
         (crossings.size() > 1 ? (expected ? ", chosen by azimuth" : ", as asked") : ", the only crossing") +
         ", searching " + window + ")";
  return t;
}

}  // namespace

std::optional<Place> resolve_capture_place(const PlaceOptions& o, const ImageMeta& meta, std::string* how) {
  if (o.place) {
    *how = "--place";
    return resolve_place(*o.place);
  }
  std::string text;
  if (o.lat && o.lon) {
    text = *o.lat + " " + *o.lon;
    *how = "--lat/--lon";
  } else if (meta.extra.count("latitude") && meta.extra.count("longitude")) {
    text = meta.extra.at("latitude") + " " + meta.extra.at("longitude");
    *how = "the file's latitude/longitude attributes";
  } else if (meta.extra.count("LATLONG")) {
    text = meta.extra.at("LATLONG");
    *how = "the file's LATLONG";
  } else {
    return std::nullopt;
  }
  auto p = parse_coordinates(text);
  if (!p) throw UsageError("\"" + text + "\" (" + *how + ") is not a latitude and a longitude");
  return p;
}

std::string resolve_time_zone(const std::optional<std::string>& tz, const Place& place) {
  if (tz) parse_time("2000-01-01T12:00", *tz);  // an unknown --tz is reported as such
  return tz ? *tz : place.time_zone;
}

std::vector<ElevationCrossing> crossings_on_day(const UtcInstant& date, const std::string& zone, const Site& site,
                                                double elevation_deg, std::string* window) {
  UtcInstant day = date;
  day.hour = day.minute = 0;
  day.second = 0.0;
  check_instant(day, "date");
  UtcInstant from;
  std::string how;
  if (!zone.empty()) {
    from = local_time_to_utc(day, zone, AmbiguousLocalTime::kEarliest, "local midnight").utc;
    how = "the local day in " + zone;
  } else {
    // Why the mean solar day: bare coordinates carry no zone; the 24 hours centred on mean noon
    // hold the whole daylight arc.
    from = instant_from_julian_day(julian_day(day) - site.longitude_deg / 360.0);
    how = "the mean solar day at longitude " + format_fixed(site.longitude_deg, 3);
  }
  if (window) *window = how;
  return times_at_elevation(from, 24.0, site, elevation_deg, /*apparent=*/true);
}

int choose_crossing(const std::vector<ElevationCrossing>& crossings, std::optional<double> expected_az,
                    std::optional<bool> morning) {
  if (crossings.empty()) return -1;
  if (expected_az) {
    int best = 0;
    double best_d = 1e9;
    for (std::size_t n = 0; n < crossings.size(); ++n) {
      const double d = std::abs(std::remainder(crossings[n].azimuth_deg - *expected_az, 360.0));
      if (d < best_d) best_d = d, best = static_cast<int>(n);
    }
    return best;
  }
  if (crossings.size() == 1) return 0;
  if (morning) {
    int found = -1, count = 0;
    for (std::size_t n = 0; n < crossings.size(); ++n)
      if (crossings[n].rising == *morning) found = static_cast<int>(n), ++count;
    return count == 1 ? found : -1;
  }
  return -1;
}

Site capture_site(const Place& place, std::optional<double> elevation_m, const ImageMeta& meta,
                  const std::string& input) {
  Site site;
  site.latitude_deg = place.latitude_deg;
  site.longitude_deg = place.longitude_deg;
  bool from_file = false;
  if (elevation_m) {
    site.elevation_m = *elevation_m;
  } else if (place.elevation_m) {
    site.elevation_m = *place.elevation_m;
  } else if (const auto it = meta.extra.find("altitude"); it != meta.extra.end()) {
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (end != it->second.c_str() && std::isfinite(v)) {
      site.elevation_m = v;
      from_file = true;
    }
  }
  if (!(site.elevation_m >= -1000.0 && site.elevation_m <= 100000.0)) {
    const std::string range = " is not within -1000…100000 metres";
    if (from_file) throw DataError(input, "the altitude attribute " + format_sig(site.elevation_m, 6) + " m" + range);
    throw UsageError("--elevation-m " + format_sig(site.elevation_m, 6) + range);
  }
  site.pressure_hpa = standard_pressure_hpa(site.elevation_m);
  return site;
}

CaptureContext resolve_capture(const CaptureOptions& o, const ImageMeta& meta, const std::optional<SeenSun>& seen,
                               const std::string& input) {
  CaptureContext c;
  // Where.
  const auto place = resolve_capture_place(o.where, meta, &c.place_how);
  if (!place) throw UsageError("where was the probe taken? give --place NAME or --lat DEG --lon DEG");
  c.place = *place;
  c.site = capture_site(c.place, o.elevation_m, meta, input);
  c.zone = resolve_time_zone(o.tz, c.place);

  // Orientation: --orientation; else, when the time is known, derived from the sun (below); else a
  // file's non-zero probe:orientation (0 is what tools write when nobody knew it), which then only
  // picks the time of day.
  std::optional<double> orientation = o.orientation_deg;
  if (orientation) c.orientation_how = "--orientation";
  std::optional<double> file_orientation;
  if (meta.orientation_deg && *meta.orientation_deg != 0.0) file_orientation = *meta.orientation_deg;

  // When.
  std::optional<UtcInstant> date;
  if (o.date) date = parse_date(*o.date);
  std::optional<ParsedTime> when = given_time(o, meta, c.place, c.zone, date, &c.time_how);
  if (!when && !date)
    throw UsageError("when was the probe taken? give --date YYYY-MM-DD (the time of day follows from the sun), "
                     "or --time");
  if (!when) {
    if (!seen)
      throw DataError(input, "no extracted sun to derive the time of day from: give --time (on --date, or ISO 8601)");
    if (!orientation && file_orientation) {
      orientation = file_orientation;
      c.orientation_how = "the file's probe:orientation";
    }
    when = time_from_sun(o, c, *date, orientation, seen->azimuth_deg, seen->elevation_deg, input, &c.time_how);
    c.derived.push_back("time " + format_iso8601(when->utc) + ": " + c.time_how);
  }
  c.time = *when;
  c.sun = solar_position(c.time.utc, c.site);
  c.sun_elevation_deg = 90.0 - c.sun.zenith_deg;
  if (c.sun_elevation_deg <= 0.0)
    throw DataError(input, "the sun is below the horizon at " + format_iso8601(c.time.utc) + " in " +
                               place_label(c.place) + " (elevation " + format_fixed(c.sun_elevation_deg, 2) +
                               " degrees): wrong place, time or zone, or nothing to reconstruct");
  if (!orientation && !seen) {
    if (!file_orientation)
      throw DataError(input, "no extracted sun to derive the orientation from: give --orientation DEG (the compass "
                             "azimuth the map's centre faces)");
    orientation = file_orientation;
    c.orientation_how = "the file's probe:orientation";
  }
  if (!orientation) {
    const double map_az = seen->azimuth_deg;
    orientation = orientation_from_sun(map_az, c.sun.azimuth_deg);
    c.orientation_how = "derived from the extracted sun's map azimuth " + format_fixed(map_az, 3) +
                        "° and its compass azimuth " + format_fixed(c.sun.azimuth_deg, 3) + "°";
    c.derived.push_back("orientation " + format_fixed(*orientation, 3) + "°: " + c.orientation_how);
    if (file_orientation && std::abs(std::remainder(*file_orientation - *orientation, 360.0)) > 2.0)
      c.warnings.push_back("the file's probe:orientation " + format_fixed(*file_orientation, 2) + "° differs from the sun's " +
                           format_fixed(*orientation, 2) + "°: the sun's is used (give --orientation to impose one)");
  }
  c.orientation_deg = *orientation;
  return c;
}

}  // namespace probe
