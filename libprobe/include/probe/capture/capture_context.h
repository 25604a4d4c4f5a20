// Where, when and which way a probe was taken: the place (options or the file's capture
// attributes), the instant (options, the file's capture date, or derived from the extracted sun's
// elevation), the apparent solar position there and then, and the probe's orientation.
// Invariant: every value says where it came from (the *_how strings), in the words reports print.
#pragma once

#include "probe/core/image.h"
#include "probe/capture/instant.h"
#include "probe/capture/place.h"
#include "probe/capture/solar_position.h"

#include <optional>
#include <string>
#include <vector>

namespace probe {

// --place, or --lat with --lon (each text as the user gave it).
struct PlaceOptions {
  std::optional<std::string> place;     // a gazetteer name or coordinates in any notation
  std::optional<std::string> lat, lon;  // latitude (degrees north), longitude (degrees east)
};

// The place: --place (resolve_place), else --lat/--lon, else the file's latitude/longitude
// attributes (OpenEXR), else its LATLONG (Radiance); nullopt when none says. *how receives
// which, in words ("--place", "--lat/--lon", "the file's LATLONG"...). UsageError when the text is
// no latitude and longitude, or the name no single place.
std::optional<Place> resolve_capture_place(const PlaceOptions& options, const ImageMeta& meta, std::string* how);

// The IANA zone local times are read in: `tz` if given (UsageError when the database does not
// know it), else the place's own (empty for bare coordinates).
std::string resolve_time_zone(const std::optional<std::string>& tz, const Place& place);

// The observer at a place: its coordinates, the elevation given (else the place's, else the
// file's altitude attribute, else 0) and the ICAO standard atmosphere's pressure there (ISO 2533;
// refraction needs one, and probe-sunpos makes the same choice). Outside -1000…100000 m: a
// UsageError naming --elevation-m, or a DataError naming input when the file's attribute said so.
Site capture_site(const Place& place, std::optional<double> elevation_m, const ImageMeta& meta = ImageMeta{},
                  const std::string& input = "");

// The local day's instants at which the sun's apparent elevation is elevation_deg: the day of
// `date` (its calendar fields; the time is ignored) in the IANA `zone`, or without a zone the 24
// hours centred on mean solar noon at the site's longitude. window, if given, receives which, in
// words. Throws UsageError for an unknown zone or an invalid date.
std::vector<ElevationCrossing> crossings_on_day(const UtcInstant& date, const std::string& zone, const Site& site,
                                                double elevation_deg, std::string* window = nullptr);

// Which elevation crossing is the capture: the one whose compass azimuth is nearest
// expected_compass_azimuth_deg if given, else the morning one (rising) if *morning, the
// afternoon one if !*morning. Returns the index, or -1 when nothing decides (several crossings,
// neither given) or there is no crossing.
int choose_crossing(const std::vector<ElevationCrossing>& crossings,
                    std::optional<double> expected_compass_azimuth_deg, std::optional<bool> morning);

// probe-reconstruct's where/when/which-way options, as given.
struct CaptureOptions {
  PlaceOptions where;
  std::optional<double> elevation_m;      // observer above sea level (m); default: capture_site()'s
  std::optional<std::string> date;        // local date YYYY-MM-DD
  std::optional<std::string> time;        // HH:MM[:SS] local on date, or ISO 8601
  std::optional<std::string> tz;          // IANA zone (default: the place's)
  std::optional<bool> morning;            // derived time: true the morning, false the afternoon crossing
  std::optional<double> orientation_deg;  // --orientation (compass azimuth of the map's centre, degrees)
};

// The capture as resolved.
struct CaptureContext {
  Place place;
  std::string place_how;    // "--place", "--lat/--lon", "the file's latitude/longitude attributes"...
  Site site;                // latitude, longitude, elevation; standard air (Site's defaults)
  std::string zone;         // IANA zone used for local times, empty if none
  ParsedTime time;          // the capture instant
  std::string time_how;     // "--time", "the file's capDate+utcOffset", "derived from ..."
  SolarPosition sun;        // apparent topocentric position at time and site (NREL SPA)
  double sun_elevation_deg = 0.0;  // 90 − sun.zenith_deg
  double orientation_deg = 0.0;    // compass azimuth of the map's centre column (degrees)
  std::string orientation_how;     // "--orientation", "the file's probe:orientation", "derived from ..."
  std::vector<std::string> derived;   // "time ...: how", "orientation ...: how" for what was derived
  std::vector<std::string> warnings;  // for the tool to show (a file orientation overridden by the sun)
};

// Resolves the capture of a probe whose extracted sun stands at map azimuth/elevation
// (degrees, map frame, docs/conventions.md). The time: --time ISO 8601 (with --date a UsageError);
// a clock --time on --date or on the file's local capture date, in the zone; else the file's
// capture time; else, on --date, the instant the sun reaches the extracted elevation, the
// crossing picked by the azimuth the known orientation (--orientation, else a non-zero
// probe:orientation in the file) implies, or by `morning` (ambiguous: UsageError listing both).
// The orientation, unless given, from the sun's map and compass azimuths. UsageError for missing
// or inconsistent options; DataError naming `input` when the sun never reaches that elevation on
// the date or is below the horizon at the instant.
// Without an extracted sun (nullopt: none was found, or it is not the sun) nothing can be
// derived: the time must be given (or in the file), and the orientation given or a non-zero
// probe:orientation in the file; DataError naming `input` saying which to give otherwise.
struct SeenSun {
  double azimuth_deg = 0.0, elevation_deg = 0.0;  // map frame (degrees)
};
CaptureContext resolve_capture(const CaptureOptions& options, const ImageMeta& meta,
                               const std::optional<SeenSun>& extracted, const std::string& input);
inline CaptureContext resolve_capture(const CaptureOptions& options, const ImageMeta& meta, double map_azimuth_deg,
                                      double map_elevation_deg, const std::string& input) {
  return resolve_capture(options, meta, SeenSun{map_azimuth_deg, map_elevation_deg}, input);
}

}  // namespace probe
