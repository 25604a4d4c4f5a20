// probe-sunpos's pipeline (probe/pipeline/sunpos.h).
#include "probe/pipeline/sunpos.h"

#include "probe/capture/instant.h"
#include "probe/capture/place.h"
#include "probe/capture/solar_position.h"
#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/core/number_format.h"
#include "probe/core/text_file.h"
#include "probe/sky/atmosphere.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <map>
#include <memory>
#include <ostream>
#include <regex>
#include <sstream>

namespace probe {
namespace {

using ReportJson = nlohmann::ordered_json;

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (true) {
    i = s.find_first_not_of(" \t", i);
    if (i == std::string::npos) break;
    const std::size_t e = s.find_first_of(" \t", i);
    out.push_back(s.substr(i, e == std::string::npos ? std::string::npos : e - i));
    if (e == std::string::npos) break;
    i = e;
  }
  return out;
}

double number(const std::string& what, const std::string& text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    throw UsageError(what + " \"" + text + "\" is not a number");
  return v;
}

bool lone_hemisphere(const std::string& t) {
  return t.size() == 1 && std::string("NSEWnsew").find(t[0]) != std::string::npos;
}

double round_to(double v, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(v * f) / f;
}

// Sunrise, transit and sunset to the second: the SPA's own accuracy for them is seconds, not
// the milliseconds the solver carries.
std::string whole_second(const UtcInstant& t) {
  return format_iso8601(instant_from_julian_day(std::round(julian_day(t) * 86400.0) / 86400.0));
}

AmbiguousLocalTime ambiguity(const std::string& s) {
  return s == "earliest" ? AmbiguousLocalTime::kEarliest
         : s == "latest" ? AmbiguousLocalTime::kLatest
                         : AmbiguousLocalTime::kError;
}

class Filter {
 public:
  Filter(const SunposJob& o, const Diagnostics& diag) : o_(o), diag_(diag) {
    scales_.dut1_s = o.dut1_s;
    if (o.delta_t_s) scales_.delta_t_s = *o.delta_t_s;
  }

  // One input line's output line; throws probe::Error for a bad line.
  std::string answer(const std::string& line, int line_no, const std::string& comment) {
    std::vector<std::string> tok = split_ws(line);
    // "2024-06-01 12:30:00Z": a date and a time in two tokens are one TIME.
    static const std::regex date_only("^[0-9]{4}-[0-9]{2}-[0-9]{2}$"), clock("^[0-9]{2}:[0-9]{2}.*");
    if (tok.size() >= 2 && std::regex_match(tok[0], date_only) && std::regex_match(tok[1], clock)) {
      tok[0] += " " + tok[1];
      tok.erase(tok.begin() + 1);
    }
    if (tok.size() < 2)
      throw UsageError(o_.place_names ? "expected TIME PLACE..." : "expected TIME LAT LON [ELEVATION_M [PRESSURE_HPA [TEMPERATURE_C]]]");
    // A malformed TIME is reported before the place is looked up (read as UTC just to check it).
    parse_time(tok[0], "UTC");
    Place place;
    Site site;
    site.elevation_m = o_.elevation_m;
    site.temperature_c = o_.temperature_c;
    std::optional<double> pressure = o_.pressure_hpa;
    if (o_.place_names) {
      std::string query = tok[1];
      for (std::size_t i = 2; i < tok.size(); ++i) query += " " + tok[i];
      place = resolve(query);
      diag_.note("line " + std::to_string(line_no) + ": \"" + query + "\" is " + describe(place));
    } else {
      // Commas separate fields like spaces ("53.27, 34.32"); decimal commas are not numbers here.
      std::string rest;
      for (std::size_t i = 1; i < tok.size(); ++i) rest += " " + tok[i];
      for (char& c : rest)
        if (c == ',') c = ' ';
      const std::string time = tok[0];
      tok = split_ws(rest);
      tok.insert(tok.begin(), time);
      // LAT and LON are two angles, each possibly with its hemisphere letter as a token of its
      // own ("53d16m N 34d19m E"); numbers after them are elevation, pressure, temperature.
      std::size_t i = 1, angles = 0;
      std::string coords;
      for (; i < tok.size(); ++i) {
        if (!lone_hemisphere(tok[i])) {
          if (angles == 2) break;
          ++angles;
        }
        coords += (coords.empty() ? "" : " ") + tok[i];
      }
      if (angles < 2) throw UsageError("expected TIME LAT LON, got no longitude");
      auto p = parse_coordinates(coords);
      if (!p) throw UsageError("\"" + coords + "\" is not a latitude and a longitude (names need --place-names)");
      place = *p;
      const char* names[] = {"ELEVATION_M", "PRESSURE_HPA", "TEMPERATURE_C"};
      if (tok.size() - i > 3) throw UsageError("too many fields: " + std::to_string(tok.size()) + " tokens");
      for (std::size_t k = 0; i < tok.size(); ++i, ++k) {
        const double v = number(names[k], tok[i]);
        if (k == 0) site.elevation_m = v;
        if (k == 1) pressure = v;
        if (k == 2) site.temperature_c = v;
      }
    }
    site.latitude_deg = place.latitude_deg;
    site.longitude_deg = place.longitude_deg;
    site.pressure_hpa = pressure ? *pressure : standard_pressure_hpa(site.elevation_m);

    const std::string zone = !o_.tz.empty() ? o_.tz : place.time_zone;
    const ParsedTime t = parse_time(tok[0], zone, ambiguity(o_.ambiguous));
    const SolarPosition sp = solar_position(t.utc, site, scales_);
    const double zenith = o_.true_position ? sp.true_zenith_deg : sp.zenith_deg;
    const double azimuth = o_.true_position ? sp.true_azimuth_deg : sp.azimuth_deg;
    std::optional<DayEvents> day;
    if (o_.rise_set || o_.json) day = day_events(t, site);

    if (!o_.json) {
      std::string out = format_fixed(zenith, o_.precision) + " " + format_fixed(azimuth, o_.precision);
      if (o_.rise_set)
        out += " " + (day->sunrise ? whole_second(*day->sunrise) : "-") + " " +
               (day->transit ? whole_second(*day->transit) : "-") + " " +
               (day->sunset ? whole_second(*day->sunset) : "-");
      return comment.empty() ? out : out + " " + comment;
    }
    const int p = o_.precision;
    ReportJson j;
    j["utc"] = format_iso8601(t.utc);
    j["input_time"] = tok[0];
    j["utc_offset_s"] = t.utc_offset_s;
    if (!t.zone.empty()) {
      j["time_zone"] = t.zone;
      j["zone_abbreviation"] = t.abbreviation;
    }
    j["latitude_deg"] = place.latitude_deg;
    j["longitude_deg"] = place.longitude_deg;
    j["elevation_m"] = site.elevation_m;
    j["pressure_hpa"] = round_to(site.pressure_hpa, 2);
    j["temperature_c"] = site.temperature_c;
    if (place.geonames_id != 0) {
      j["place"] = {{"name", place.name},           {"country_code", place.country_code},
                    {"country", place.country},     {"admin1", place.admin1},
                    {"time_zone", place.time_zone}, {"population", place.population},
                    {"geonames_id", place.geonames_id}, {"label", place_label(place)}};
    }
    j["zenith_deg"] = round_to(sp.zenith_deg, p);
    j["azimuth_deg"] = round_to(sp.azimuth_deg, p);
    j["elevation_deg"] = round_to(90.0 - sp.zenith_deg, p);
    j["true_zenith_deg"] = round_to(sp.true_zenith_deg, p);
    j["true_azimuth_deg"] = round_to(sp.true_azimuth_deg, p);
    j["true_elevation_deg"] = round_to(90.0 - sp.true_zenith_deg, p);
    j["refraction_deg"] = round_to(sp.refraction_deg, p + 1);
    j["declination_deg"] = round_to(sp.declination_deg, p);
    j["hour_angle_deg"] = round_to(sp.hour_angle_deg, p);
    j["equation_of_time_min"] = round_to(sp.equation_of_time_min, 4);
    j["earth_sun_distance_au"] = round_to(sp.earth_sun_distance_au, 8);
    j["angular_radius_deg"] = round_to(sp.angular_radius_deg, 6);
    j["julian_day_ut1"] = round_to(sp.julian_day_ut1, 8);
    j["delta_t_s"] = round_to(sp.delta_t_s, 3);
    j["dut1_s"] = scales_.dut1_s;
    auto instant = [](const std::optional<UtcInstant>& e) { return e ? ReportJson(whole_second(*e)) : ReportJson(nullptr); };
    j["sunrise_utc"] = instant(day->sunrise);
    j["transit_utc"] = instant(day->transit);
    j["sunset_utc"] = instant(day->sunset);
    j["transit_elevation_deg"] = day->transit ? ReportJson(round_to(day->transit_elevation_deg, p)) : ReportJson(nullptr);
    if (!comment.empty()) j["comment"] = comment;
    return json_text(j);
  }

 private:
  struct DayEvents {
    std::optional<UtcInstant> sunrise, transit, sunset;
    double transit_elevation_deg = 0.0;
  };
  // Sunrise, transit and sunset within the local day of the instant (midnight to midnight at
  // the instant's UTC offset; the UTC day for Z). Why two UT days: SPA A.2 gives the events of
  // a UT day, so at 105°W the evening's sunset falls in the next UT day.
  DayEvents day_events(const ParsedTime& t, const Site& site) const {
    UtcInstant clamped = t.utc;
    clamped.second = std::min(clamped.second, 59.0);
    const double offset_days = t.utc_offset_s / 86400.0;
    const double local_midnight = std::floor(julian_day(clamped) + offset_days - 0.5) + 0.5;  // JD of 00:00
    const double start = local_midnight - offset_days, end = start + 1.0;
    DayEvents out;
    for (double d : {std::floor(start - 0.5) + 0.5, std::floor(start - 0.5) + 1.5}) {
      const SunDay e = sun_day(instant_from_julian_day(d), site, scales_);
      auto pick = [&](std::optional<UtcInstant>& slot, const UtcInstant& u, bool happens) {
        const double jd = julian_day(u);
        if (happens && !slot && jd >= start && jd < end) slot = u;
      };
      pick(out.sunrise, e.sunrise, e.rises);
      pick(out.sunset, e.sunset, e.sets);
      const bool had = out.transit.has_value();
      pick(out.transit, e.transit, true);
      if (!had && out.transit) out.transit_elevation_deg = e.transit_elevation_deg;
    }
    return out;
  }
  Place resolve(const std::string& query) {
    // Why: a batch often names the same place on every line; failures are remembered too.
    if (auto e = errors_.find(query); e != errors_.end()) throw UsageError(e->second);
    auto it = cache_.find(query);
    if (it == cache_.end()) {
      try {
        it = cache_.emplace(query, std::make_shared<const Place>(resolve_place(query))).first;
      } catch (const UsageError& e) {
        errors_[query] = e.what();
        throw;
      }
    }
    return *it->second;
  }
  static std::string describe(const Place& p) {
    return place_label(p) + " (" + format_fixed(p.latitude_deg, 5) + ", " + format_fixed(p.longitude_deg, 5) +
           (p.time_zone.empty() ? "" : ", " + p.time_zone) + ")";
  }

  const SunposJob& o_;
  const Diagnostics& diag_;
  TimeScales scales_;
  std::map<std::string, std::shared_ptr<const Place>> cache_;
  std::map<std::string, std::string> errors_;
};

}  // namespace

int run_sunpos(const SunposJob& o, std::istream& standard_input, std::ostream& out, const Diagnostics& diag) {
  if (o.precision < 0 || o.precision > 12) throw UsageError("--precision must be in [0, 12]");
  for (const auto& [name, v] : {std::pair{"--elevation", o.elevation_m}, std::pair{"--temperature", o.temperature_c},
                                std::pair{"--dut1", o.dut1_s}, std::pair{"--delta-t", o.delta_t_s.value_or(0.0)},
                                std::pair{"--pressure", o.pressure_hpa.value_or(1013.25)}})
    if (!std::isfinite(v)) throw UsageError(std::string(name) + " must be a finite number");
  if (o.pressure_hpa && !(*o.pressure_hpa > 0.0)) throw UsageError("--pressure must be positive");
  // Why now: SPA refuses these values on every line, so each line would be an ERROR (exit 1)
  // when it is the option that is wrong (64). J2000.0 noon is inside every range.
  const auto spa_accepts = [](const std::string& option, const Site& site, const TimeScales& scales) {
    try {
      solar_position(instant_from_julian_day(2451545.0), site, scales);
    } catch (const UsageError& e) {
      throw UsageError(option + ": " + e.what());
    }
  };
  {
    Site site;
    site.elevation_m = o.elevation_m;
    spa_accepts("--elevation", site, TimeScales{});
    site = Site{};
    site.temperature_c = o.temperature_c;
    spa_accepts("--temperature", site, TimeScales{});
    site = Site{};
    site.pressure_hpa = o.pressure_hpa.value_or(site.pressure_hpa);
    spa_accepts("--pressure", site, TimeScales{});
    TimeScales scales;
    scales.dut1_s = o.dut1_s;
    spa_accepts("--dut1", Site{}, scales);
    scales = TimeScales{};
    if (o.delta_t_s) scales.delta_t_s = *o.delta_t_s;
    spa_accepts("--delta-t", Site{}, scales);
  }
  if (!o.tz.empty()) parse_time("2000-01-01T12:00", o.tz);  // an unknown zone is a usage error now
  if (o.input_string && !o.inputs.empty()) throw UsageError("give input files or --input-string, not both");
  // Open every input first: a missing file stops the run before any output (exit 66).
  std::vector<std::unique_ptr<std::istream>> streams;
  std::vector<std::string> names;
  if (o.input_string) {
    std::string text = *o.input_string;
    for (char& c : text)
      if (c == o.line_separator) c = '\n';
    streams.push_back(std::make_unique<std::istringstream>(text));
    names.push_back("--input-string");
  } else if (o.inputs.empty()) {
    names.push_back("-");
    streams.emplace_back();
  }
  for (const std::string& path : o.inputs) {
    names.push_back(path);
    if (path == "-") {
      streams.emplace_back();
      continue;
    }
    check_text_input(path);
    auto f = std::make_unique<std::ifstream>(path);
    if (!*f) throw IoError(kExitNoInput, path, std::strerror(errno));
    streams.push_back(std::move(f));
  }
  Filter filter(o, diag);
  int bad = 0;
  for (std::size_t s = 0; s < streams.size(); ++s) {
    std::istream& in = streams[s] ? *streams[s] : standard_input;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const auto first = line.find_first_not_of(" \t");
      // Blank and comment lines: copied as they are (JSON: skipped), keeping lines in step.
      if (first == std::string::npos || line[first] == '#') {
        if (!o.json) out << line << "\n";
        continue;
      }
      const auto hash = line.find('#');
      const std::string comment = hash == std::string::npos ? "" : line.substr(hash);
      const std::string body = hash == std::string::npos ? line : line.substr(0, hash);
      try {
        out << filter.answer(body, line_no, comment) << "\n";
      } catch (const Error& e) {
        ++bad;
        const std::string where = names[s] == "-" || names[s] == "--input-string" ? "" : names[s] + ":";
        if (o.json)
          out << json_text(ReportJson{{"error", e.what()}, {"input", line}, {"line", line_no}}) << "\n";
        else
          out << "ERROR: " << e.what() << "\n";
        diag.note(where + "line " + std::to_string(line_no) + ": " + e.what());
      }
    }
    if (in.bad()) throw IoError(kExitIo, names[s], "read error");
  }
  out.flush();
  if (!out) throw IoError(kExitIo, "-", "cannot write standard output");
  return bad ? kExitCheckFailed : kExitOk;
}


}  // namespace probe
