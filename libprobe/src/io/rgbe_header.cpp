// The Radiance picture header: magic, variable lines and the resolution string (Radiance
// src/common/header.c and resolu.c), read into ImageMeta (rgbe.h lists the keys).
#include "io/rgbe_internal.h"

#include "probe/core/error.h"
#include "probe/io/rgbe.h"

#include <cctype>
#include <charconv>
#include <cstring>
#include <limits>
#include <optional>
#include <system_error>

namespace probe {
namespace rgbe_detail {
namespace {

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n\f\v";
  const auto first = s.find_first_not_of(ws);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(ws) - first + 1);
}

// Quotes a line from a file for an error message: short, printable.
std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 60)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (s.size() > 60) out += "...";
  return out + "'";
}

// Reads one '\n'-terminated line (without the terminator and a trailing '\r').
std::string next_header_line(ChunkReader& in, std::size_t& header_bytes,
                             const std::string& path) {
  std::size_t scanned = 0;
  for (;;) {
    const auto* begin = reinterpret_cast<const char*>(in.data());
    const void* nl =
        in.avail() > scanned ? std::memchr(begin + scanned, '\n', in.avail() - scanned) : nullptr;
    if (nl) {
      const std::size_t len = static_cast<const char*>(nl) - begin;
      header_bytes += len + 1;
      if (header_bytes > kMaxHeaderBytes) break;
      std::string line(begin, len);
      in.consume(len + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    scanned = in.avail();
    if (header_bytes + scanned > kMaxHeaderBytes) break;
    if (in.at_eof()) {
      throw DataError(path, header_bytes + scanned == 0 ? "empty file"
                                                         : "truncated Radiance header");
    }
    in.fill(in.avail() + 4096);
  }
  throw DataError(path, "Radiance header longer than 4 MiB (no end found)");
}

double parse_number(std::string_view key, std::string_view value, const std::string& path) {
  const std::string s(trim(value));
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw DataError(path, std::string(key) + "= is not a number: " + quoted(s));
  return v;
}

double parse_positive(std::string_view key, std::string_view value, const std::string& path) {
  const double v = parse_number(key, value, path);
  if (!(v > 0.0)) throw DataError(path, std::string(key) + "= must be positive: " + quoted(value));
  return v;
}

// PRIMARIES= rx ry gx gy bx by wx wy. Nothing when unusable (Photoshop writes all zeros).
std::optional<Chromaticities> parse_primaries(std::string_view value) {
  const std::string s(value);
  double v[8];
  const char* p = s.c_str();
  for (double& x : v) {
    char* end = nullptr;
    x = std::strtod(p, &end);
    if (end == p || !std::isfinite(x)) return std::nullopt;
    p = end;
  }
  for (int i = 1; i < 8; i += 2)
    if (!(v[i] > 0.0)) return std::nullopt;  // y = 0 cannot be turned into XYZ
  // Why: zero area (all-equal or collinear primaries) cannot span a colour space.
  const double area = (v[2] - v[0]) * (v[5] - v[1]) - (v[4] - v[0]) * (v[3] - v[1]);
  if (std::fabs(area) < 1e-6) return std::nullopt;
  Chromaticities c;
  c.red = {v[0], v[1]};
  c.green = {v[2], v[3]};
  c.blue = {v[4], v[5]};
  c.white = {v[6], v[7]};
  return c;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}


void apply_header_line(std::string_view line, ImageMeta& meta, double& exposure,
                       const std::string& path) {
  const auto eq = line.find('=');
  // Why: lines without '=' and tab-indented command lines are the picture's history.
  if (eq == std::string_view::npos || line.empty() || line[0] == '\t' || line[0] == ' ') return;
  const std::string_view key = line.substr(0, eq);
  const std::string_view value = trim(line.substr(eq + 1));
  if (key == "FORMAT") {
    if (value == "32-bit_rle_xyze")
      throw DataError(path, "XYZE pictures are not supported (convert with Radiance's ra_xyze -r)");
    if (value != "32-bit_rle_rgbe") throw DataError(path, "unsupported FORMAT= " + quoted(value));
  } else if (key == "EXPOSURE") {
    exposure *= parse_positive(key, value, path);
    meta.radiance_exposure = exposure;
  } else if (key == "PRIMARIES") {
    if (auto c = parse_primaries(value)) meta.chromaticities = c;
  } else if (key == "PROBE_LAYOUT") {
    meta.layout = std::string(value);
  } else if (key == "PROBE_ORIENTATION") {
    meta.orientation_deg = parse_number(key, value, path);
  } else if (key == "PROBE_NITS_PER_UNIT") {
    meta.nits_per_unit = parse_positive(key, value, path);
  } else if (key == "PROBE_COLORSPACE") {
    meta.colorspace = std::string(value);
  } else if (key == "PROBE_LIGHTS") {
    meta.lights_json = std::string(value);
  } else if (is_carried_key(key)) {
    meta.extra[std::string(key)] = std::string(value);
  }
}

int parse_dimension(std::string_view token, const char* what, const std::string& path) {
  int v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec == std::errc::result_out_of_range) v = std::numeric_limits<int>::max();
  else if (ec != std::errc() || end != token.data() + token.size())
    throw DataError(path, std::string("bad ") + what + " in the resolution line: " + quoted(token));
  if (v <= 0 || v > kMaxDimension)
    throw DataError(path, std::string(what) + " " + std::string(token) + " is out of range (1 to " +
                              std::to_string(kMaxDimension) + ")");
  return v;
}

// "-Y H +X W" (rows top to bottom) or "+Y H +X W" (bottom to top).
Resolution parse_resolution(const std::string& line, const std::string& path) {
  std::vector<std::string_view> tok;
  std::string_view rest = line;
  while (!(rest = trim(rest)).empty()) {
    const auto end = std::min(rest.find_first_of(" \t"), rest.size());
    tok.push_back(rest.substr(0, end));
    rest.remove_prefix(end);
  }
  const auto is_axis = [](std::string_view t) {
    return t.size() == 2 && (t[0] == '-' || t[0] == '+') && (t[1] == 'X' || t[1] == 'Y');
  };
  if (tok.size() != 4 || !is_axis(tok[0]) || !is_axis(tok[2]))
    throw DataError(path, "bad resolution line " + quoted(line));
  if (tok[2] != "+X" || tok[0][1] != 'Y')
    throw DataError(path, "picture orientation " + quoted(line) +
                              " is not supported (only -Y H +X W and +Y H +X W)");
  Resolution r;
  r.height = parse_dimension(tok[1], "height", path);
  r.width = parse_dimension(tok[3], "width", path);
  r.bottom_up = tok[0] == "+Y";
  if (std::int64_t{r.width} * r.height > kMaxPixels)
    throw DataError(path, "picture of " + std::to_string(r.width) + " x " +
                              std::to_string(r.height) + " pixels is too large (over 2^31)");
  return r;
}

}  // namespace

// Header lines kept in meta.extra by the reader and written back by the writer: Radiance's
// capture metadata, its colour correction (like EXPOSURE, history of the pixels as stored)
// and our own keys.
bool is_carried_key(std::string_view key) {
  return key == "CAPDATE" || key == "GMT" || key == "LATLONG" || key == "COLORCORR" ||
         starts_with(key, "PROBE_") || starts_with(key, "probe:");
}

Resolution read_header(ChunkReader& in, ImageMeta& meta, const std::string& path) {
  std::size_t header_bytes = 0;
  const std::string magic(trim(next_header_line(in, header_bytes, path)));
  if (magic != "#?RADIANCE" && magic != "#?RGBE")
    throw DataError(path, "not a Radiance picture (first line " + quoted(magic) + ")");
  double exposure = 1.0;
  for (;;) {
    const std::string line = next_header_line(in, header_bytes, path);
    if (line.empty()) break;
    apply_header_line(line, meta, exposure, path);
  }
  return parse_resolution(next_header_line(in, header_bytes, path), path);
}

}  // namespace rgbe_detail

bool looks_like_rgbe(const unsigned char* head, std::size_t n) {
  const auto starts = [&](std::string_view magic) {
    return n >= magic.size() && std::memcmp(head, magic.data(), magic.size()) == 0 &&
           (n == magic.size() || std::isspace(head[magic.size()]));
  };
  return starts("#?RADIANCE") || starts("#?RGBE");
}

}  // namespace probe
