// Coordinates through GeographicLib, and the folding of names for gazetteer look-ups.
#include "probe/capture/place.h"

#include "probe/core/error.h"
#include "capture/place_internal.h"

#include <GeographicLib/DMS.hpp>
#include <GeographicLib/GeoCoords.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>

namespace probe {
namespace {

struct FoldEntry {
  char32_t code_point;
  const char* folded;
};
// Generated with the gazetteer by scripts/make-gazetteer.py, sorted by code point.
const FoldEntry kFold[] = {
#include "capture/place_fold.inc"
};

// kFold indexed by code point (0: unchanged), built on first use: a binary search for each of
// the ~2 million non-ASCII code points of the gazetteer's names costs more than the rest of
// its load.
const std::uint16_t* fold_index() {
  static const std::vector<std::uint16_t> index = [] {
    std::vector<std::uint16_t> v(0x10000, 0);
    for (std::size_t i = 0; i < std::size(kFold); ++i) v[kFold[i].code_point] = static_cast<std::uint16_t>(i + 1);
    return v;
  }();
  return index.data();
}

// Decodes one UTF-8 sequence at s[i]; returns its length, or 0 for an invalid byte.
std::size_t decode_utf8(std::string_view s, std::size_t i, char32_t* cp) {
  const auto b = static_cast<unsigned char>(s[i]);
  std::size_t n = b < 0xC2 ? 0 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : b < 0xF5 ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  char32_t c = b & (0xFF >> (n + 1));
  for (std::size_t k = 1; k < n; ++k) {
    const auto t = static_cast<unsigned char>(s[i + k]);
    if ((t & 0xC0) != 0x80) return 0;
    c = (c << 6) | (t & 0x3F);
  }
  *cp = c;
  return n;
}

bool is_apostrophe(char32_t c) {
  return c == U'\u2019' || c == U'\u2018' || c == U'\u02BC' || c == U'\u02B9' || c == U'\u02BB' ||
         c == U'\u02BE' || c == U'\u02BF' || c == U'\u00B4' || c == U'\u2032';
}

bool is_separator(char32_t c) {
  return c == U'\u00A0' || (c >= U'\u2000' && c <= U'\u200B') || (c >= U'\u2010' && c <= U'\u2015') ||
         c == U'\u202F' || c == U'\u3000' || c == U'\u30FB' || c == U'\u00B7' || c == U'\u2212';
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1));
}

// Splits coordinates at ASCII white space and commas.
std::vector<std::string> split_tokens(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\n') {
      if (!cur.empty()) out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

bool is_hemisphere(char c) {
  c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return c == 'N' || c == 'S' || c == 'E' || c == 'W';
}
bool has_hemisphere(const std::string& t) { return std::any_of(t.begin(), t.end(), is_hemisphere); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// A token that starts like an angle or a grid coordinate: an optional hemisphere letter, an
// optional sign, then a digit (or a dot and a digit).
bool looks_numeric(const std::string& t) {
  std::size_t i = 0;
  if (i < t.size() && is_hemisphere(t[i])) ++i;
  if (t.compare(i, 3, "\xe2\x88\x92") == 0) i += 3;  // U+2212 minus sign
  else if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  if (i < t.size() && t[i] == '.') ++i;
  return i < t.size() && is_digit(t[i]);
}

// "53d16m20s" → "53d16'20\"": GeographicLib marks minutes and seconds with ' and ", not m and s.
std::string dms_letters(const std::string& t) {
  std::string out;
  bool degrees = false, minutes = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    const bool after_digit = i > 0 && (is_digit(t[i - 1]) || t[i - 1] == '.');
    if (c == 'd' || c == 'D' || t.compare(i, 2, "\xc2\xb0") == 0) degrees = true;
    if (c == 'm' && after_digit && degrees && !minutes) {
      out += '\'';
      minutes = true;
    } else if (c == 's' && after_digit && minutes) {
      out += '"';
    } else {
      if (c == '\'') minutes = true;
      out += c;
    }
  }
  return out;
}

// "53d16m N, 34d19m E": a lone hemisphere letter joins the angle before it (or after it, when
// the one before already has one).
std::vector<std::string> join_hemispheres(const std::vector<std::string>& tokens) {
  std::vector<std::string> out;
  bool pending = false;
  std::string prefix;
  for (const std::string& t : tokens) {
    if (t.size() == 1 && is_hemisphere(t[0])) {
      if (!out.empty() && !has_hemisphere(out.back()) && !pending) out.back() += t;
      else {
        prefix += t;
        pending = true;
      }
    } else {
      out.push_back(prefix + t);
      prefix.clear();
      pending = false;
    }
  }
  if (!prefix.empty()) out.push_back(prefix);
  return out;
}

// Why hand-written, not std::regex: libstdc++'s regex matcher recurses once per character, so
// a long token (a 100 000-digit --place) overflowed the stack.
bool is_ascii_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// Reads up to two digits at t[i] (at least `at_least`); false when there are fewer.
bool zone_digits(const std::string& t, std::size_t& i, int at_least) {
  const std::size_t start = i;
  while (i < t.size() && i - start < 2 && is_digit(t[i])) ++i;
  return i - start >= static_cast<std::size_t>(at_least);
}

// A UTM zone and hemisphere, "36N", "36north", or a UPS hemisphere alone, "N", "south".
bool is_utm_zone(const std::string& t) {
  std::size_t i = 0;
  zone_digits(t, i, 0);
  const std::string h = t.substr(i);
  return h == "N" || h == "S" || h == "n" || h == "s" || h == "north" || h == "south" || h == "North" ||
         h == "South";
}

// Two letters, then an even number of digits (at least min_digits); from t[i] to the end.
bool is_square_and_digits(const std::string& t, std::size_t i, std::size_t min_digits) {
  if (t.size() < i + 2 || !is_ascii_letter(t[i]) || !is_ascii_letter(t[i + 1])) return false;
  const std::size_t digits = t.size() - i - 2;
  return digits % 2 == 0 && digits >= min_digits && std::all_of(t.begin() + i + 2, t.end(), is_digit);
}

// MGRS: zone, latitude band (C…X without I and O), 100 km square, an even number of digits;
// UPS squares (bands A, B, Y, Z) need their digits, or three-letter names such as "Ada" would
// read as grid squares.
bool is_mgrs(const std::string& t) {
  std::size_t i = 0;
  if (zone_digits(t, i, 1)) {
    if (i >= t.size()) return false;
    const char band = static_cast<char>(std::toupper(static_cast<unsigned char>(t[i])));
    return band >= 'C' && band <= 'X' && band != 'I' && band != 'O' && is_square_and_digits(t, i + 1, 0);
  }
  const char band = static_cast<char>(std::toupper(static_cast<unsigned char>(t[0])));
  return (band == 'A' || band == 'B' || band == 'Y' || band == 'Z') && is_square_and_digits(t, 1, 2);
}

Place coordinates_place(const std::string& text, double lat, double lon) {
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::fabs(lat) > 90.0)
    throw UsageError("coordinates \"" + text + "\": latitude must be in [-90, 90] and both finite");
  // Why: GeographicLib decodes any longitude; 0..360 east is a common convention, anything
  // beyond is a typo (or a UTM easting given as an angle).
  if (lon < -180.0 || lon > 360.0)
    throw UsageError("coordinates \"" + text + "\": longitude " + std::to_string(lon) + " is outside [-180, 360]");
  if (lon > 180.0) lon -= 360.0;
  Place p;
  p.name = text;
  p.latitude_deg = lat;
  p.longitude_deg = lon;
  return p;
}

Place geocoords(const std::string& text, const std::string& normalised) {
  try {
    const GeographicLib::GeoCoords g(normalised);
    return coordinates_place(text, g.Latitude(), g.Longitude());
  } catch (const GeographicLib::GeographicErr& e) {
    throw UsageError("coordinates \"" + text + "\": " + e.what());
  }
}

}  // namespace

void fold_place_name_into(std::string_view s, std::string* out_ptr) {
  std::string& out = *out_ptr;
  // Why: no folded form is more than twice as long as its code point (the generator's table:
  // at most 2.0), plus one separator per input byte at most; writing through a pointer into a
  // buffer sized for that is what keeps the gazetteer's load fast.
  out.resize(3 * s.size());
  char* const begin = out.data();
  char* o = begin;
  const std::uint16_t* fold = fold_index();
  bool space = false;  // a separator is pending
  auto put = [&](const char* p, std::size_t n) {
    if (space && o != begin) *o++ = ' ';
    space = false;
    std::memcpy(o, p, n);
    o += n;
  };
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    if (b < 0x80) {
      const char c = static_cast<char>(b);
      ++i;
      if (c == '\'' || c == '`') continue;
      if (c == ' ' || c == '\t' || c == '-' || c == '.' || c == '_' || c == '/' || c == '(' ||
          c == ')' || c == ',' || c == '\r' || c == '\n') {
        space = true;
        continue;
      }
      if (space && o != begin) *o++ = ' ';
      space = false;
      *o++ = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
      continue;
    }
    char32_t cp = 0;
    const std::size_t n = decode_utf8(s, i, &cp);
    if (n == 0) {  // not UTF-8: keep the byte, so that such names still match themselves
      put(s.data() + i, 1);
      ++i;
      continue;
    }
    const char* raw = s.data() + i;
    i += n;
    if (is_apostrophe(cp)) continue;
    if (is_separator(cp)) {
      space = true;
      continue;
    }
    const std::uint16_t f = cp < 0x10000 ? fold[cp] : 0;
    if (f == 0) {
      put(raw, n);
      continue;
    }
    const char* folded = kFold[f - 1].folded;
    // Why: a folded character that is itself a separator (full-width space) separates.
    if (folded[0] == ' ' && folded[1] == 0) space = true;
    else if (folded[0] != 0) put(folded, std::strlen(folded));
  }
  out.resize(static_cast<std::size_t>(o - begin));
}

std::string fold_place_name(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  fold_place_name_into(s, &out);
  return out;
}

std::string place_label(const Place& p) {
  std::string s = p.name;
  if (!p.country_code.empty()) s += ", " + p.country_code;
  if (!p.country_code.empty() && !p.admin1.empty()) s += ", " + p.admin1;
  return s;
}

std::optional<Place> parse_coordinates(const std::string& input) {
  const std::string text = trim(input);
  std::vector<std::string> tokens = split_tokens(text);
  if (tokens.empty()) return std::nullopt;
  for (std::string& t : tokens) t = dms_letters(t);
  if (tokens.size() == 3) {
    // UTM/UPS: "36N 500000 4000000" or "500000 4000000 36N"; UPS zones are a bare n or s.
    const bool zone_first = is_utm_zone(tokens[0]) && looks_numeric(tokens[1]) && looks_numeric(tokens[2]);
    const bool zone_last = is_utm_zone(tokens[2]) && looks_numeric(tokens[0]) && looks_numeric(tokens[1]);
    if (zone_first || zone_last) return geocoords(text, tokens[0] + " " + tokens[1] + " " + tokens[2]);
  }
  if (tokens.size() > 2) {
    const auto joined = join_hemispheres(tokens);
    if (joined.size() == 2) tokens = joined;
  }
  const auto numeric = static_cast<std::size_t>(std::count_if(tokens.begin(), tokens.end(), looks_numeric));

  if (tokens.size() == 1) {
    if (is_mgrs(tokens[0])) return geocoords(text, tokens[0]);
    if (numeric == 1)
      throw UsageError("coordinates \"" + text + "\": give a latitude and a longitude (or UTM, MGRS)");
    return std::nullopt;
  }
  if (tokens.size() == 2) {
    if (numeric == 0) return std::nullopt;
    if (numeric == 1) {
      // "Route 66" is a name; "53.27 abc" is broken coordinates.
      if (!looks_numeric(tokens[0])) return std::nullopt;
      throw UsageError("coordinates \"" + text + "\": \"" + tokens[1] + "\" is not an angle");
    }
    double lat = 0.0, lon = 0.0;
    // Why: GeographicLib 2.1's DMS::Decode corrupts memory on colon forms it does not expect:
    // more than two colons ("1:1:1:1:1:1"), or colons mixed with other marks ("2'024:06:0112:30",
    // "2''024:6:1%", found by fuzzing). So a D:M:S angle is checked here: at most two colons,
    // and nothing but digits, points, a sign and a hemisphere letter beside them.
    for (const std::string& t : tokens) {
      if (t.find(':') == std::string::npos) continue;
      const bool plain = t.find_first_not_of("0123456789.:+-NSEWnsew") == std::string::npos;
      if (std::count(t.begin(), t.end(), ':') > 2 || !plain)
        throw UsageError("coordinates \"" + text + "\": \"" + t +
                         "\" is not an angle (D:M:S has at most two colons and no other marks)");
    }
    try {
      GeographicLib::DMS::DecodeLatLon(tokens[0], tokens[1], lat, lon);
    } catch (const GeographicLib::GeographicErr& e) {
      throw UsageError("coordinates \"" + text + "\": " + e.what());
    }
    return coordinates_place(text, lat, lon);
  }
  if (numeric == tokens.size())
    throw UsageError("coordinates \"" + text + "\": " + std::to_string(tokens.size()) +
                     " numbers; give LAT LON, UTM \"ZONE EASTING NORTHING\" or MGRS");
  return std::nullopt;
}

}  // namespace probe
