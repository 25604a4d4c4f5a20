// Where a probe was taken: coordinates in any common notation (GeographicLib: decimal,
// DMS such as 53°16'N 34°19'E, UTM/UPS, MGRS), or a place name looked up in the gazetteer that
// ships with the tools (data/gazetteer, built from GeoNames cities15000, CC BY 4.0, by
// scripts/make-gazetteer.py).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probe {

struct Place {
  std::string name;          // the gazetteer's name ("Bryansk"), or the coordinates as given
  std::string country_code;  // ISO 3166-1 alpha-2, empty for bare coordinates
  std::string country;       // "Russia"
  std::string admin1;        // GeoNames first-level division code ("10"; US: the state, "IL")
  double latitude_deg = 0.0;   // WGS84, north positive, [-90, 90]
  double longitude_deg = 0.0;  // WGS84, east positive, [-180, 180]
  std::optional<double> elevation_m;  // where known (GeoNames cities15000 has none: never set)
  std::string time_zone;              // IANA name, empty for bare coordinates
  long population = 0;
  long geonames_id = 0;  // 0 for bare coordinates
};

// "Bryansk, RU, 10": name, country code and first-level division, as a query would name it.
std::string place_label(const Place& p);

// Parses coordinates: "53.27 34.32", "53.27,34.32", "53°16'N 34°19'E", "53d16m N, 34d19m E",
// "36N 500000 4000000" (UTM zone+hemisphere easting northing, metres), "N 2000000 2000000"
// (UPS), MGRS "36UVE1234567890" (the centre of the square it names). Latitude comes first
// unless N/S/E/W say otherwise; longitudes in (180, 360] are taken as east and wrapped to
// (-180, 180]. Returns nullopt when the text is not coordinates at all (a
// place name); throws probe::UsageError naming the text when it looks like coordinates but is
// invalid (latitude 95°, longitude 500000, minutes ≥ 60, a bad MGRS square).
std::optional<Place> parse_coordinates(const std::string& text);

// The look-up form of a name: lower case (ASCII, Latin, Greek, Cyrillic, ... by Unicode's case
// folding), Latin and Greek accents removed ("Hà Nội" → "ha noi", "Ё" → "е"), apostrophes
// dropped ("Tver'" → "tver"), and runs of spaces, hyphens, dots and underscores made one space.
std::string fold_place_name(std::string_view text);

// One candidate of a gazetteer look-up.
struct PlaceMatch {
  Place place;
  std::string matched_name;      // the name or alternate name that matched ("Брянск")
  bool primary_name = false;     // it was the place's own name, not an alternate
};

// The gazetteer: GeoNames cities of 15,000+ people with their alternate names in every
// language, countries (names, ISO codes, common aliases) and US state names. Loaded on first
// use (70 ms of CPU on a slow shared VM: inflating 6.8 MB, folding 357,000 names); the file
// is found by default_gazetteer_path().
class Gazetteer {
 public:
  // The shared instance. Throws probe::IoError (66) when the file is missing, probe::DataError
  // (65) when it is corrupt; the next call tries again.
  static const Gazetteer& instance();
  explicit Gazetteer(const std::string& path);  // a gzipped or plain gazetteer TSV

  // "Bryansk", "Bryansk, Russia", "Брянск", "Moscow, RU", "Springfield, US, IL". The part before
  // the first comma is matched (fold_place_name) against every place's name and alternate
  // names; each further part must match the place's country (ISO code, ISO3, name or alias) or
  // its first-level division (code, or US state name), in any order. Returns every candidate,
  // largest population first (ties: primary-name matches first). Throws probe::UsageError when
  // a qualifier names no country or division at all.
  std::vector<Place> find(const std::string& query) const;
  // The same candidates, in the same order, with how each matched.
  std::vector<PlaceMatch> match(const std::string& query) const;
  // The one place a name means, by the rules of resolve_place(); probe::UsageError otherwise.
  Place resolve(const std::string& query) const;
  std::size_t size() const;  // places
  const std::string& path() const;

 private:
  struct Data;
  std::shared_ptr<const Data> data_;
};

// PROBE_GAZETTEER if set; else, for an executable inside the build tree (builds and tests), the
// source tree's data/gazetteer/gazetteer.tsv.gz; else the installed copy under PROBE_DATADIR (or
// that of a relocated installation). The policy is src/core/data_paths.h's.
std::string default_gazetteer_path();

// Coordinates or a name: coordinates first, else Gazetteer::instance().resolve(query). The
// single best candidate is returned when the query is unambiguous:
//   1. one place matches;
//   2. a country or division was given and exactly one match has the query as its primary name;
//   3. the most populous match has at least 10× the population of the next one ("Moscow" is
//      Moscow, RU, 10.4 M, not Moscow, US, ID, 25 k).
// Otherwise probe::UsageError lists up to ten candidates, each as a query that names it
// ("Springfield": 8 places match; say which: "Springfield, US, MO" (166,810), ...). An unknown
// name is a probe::UsageError too.
Place resolve_place(const std::string& query);

}  // namespace probe
