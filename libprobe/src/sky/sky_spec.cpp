// Sky specifications: the CIE S 011 standard types, the names the tools accept, and their
// parser (CIE S 011/E:2003 Table 1; docs/formulas.md §1.2).
#include "probe/sky/sky_spec.h"

#include "probe/core/error.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

namespace probe {

namespace {

// Source: CIE S 011/E:2003 Table 1 as transcribed by Frudawski/LightingToolbox ciesky.m and
// GastonMauroDiaz/rcaiman 15_CIE_standard_skies.csv, which agree exactly.
constexpr std::array<SkyCoefficients, 15> kCieStandard = {{
    {4.0, -0.70, 0, -1.0, 0.00},    // 1  overcast, steep gradation, azimuthal uniformity
    {4.0, -0.70, 2, -1.5, 0.15},    // 2  overcast, steep gradation, slight brightening to sun
    {1.1, -0.80, 0, -1.0, 0.00},    // 3  overcast, gentle gradation, azimuthal uniformity
    {1.1, -0.80, 2, -1.5, 0.15},    // 4  overcast, gentle gradation, slight brightening
    {0.0, -1.00, 0, -1.0, 0.00},    // 5  uniform luminance
    {0.0, -1.00, 2, -1.5, 0.15},    // 6  partly cloudy, no gradation, slight brightening
    {0.0, -1.00, 5, -2.5, 0.30},    // 7  partly cloudy, no gradation, brighter circumsolar
    {0.0, -1.00, 10, -3.0, 0.45},   // 8  partly cloudy, no gradation, distinct corona
    {-1.0, -0.55, 2, -1.5, 0.15},   // 9  partly cloudy, obscured sun
    {-1.0, -0.55, 5, -2.5, 0.30},   // 10 partly cloudy, brighter circumsolar region
    {-1.0, -0.55, 10, -3.0, 0.45},  // 11 white-blue sky, distinct solar corona
    {-1.0, -0.32, 10, -3.0, 0.45},  // 12 CIE standard clear sky, low turbidity
    {-1.0, -0.32, 16, -3.0, 0.30},  // 13 CIE standard clear sky, polluted atmosphere
    {-1.0, -0.15, 16, -3.0, 0.30},  // 14 cloudless turbid sky, broad corona
    {-1.0, -0.15, 24, -2.8, 0.15},  // 15 white-blue turbid sky, wide corona
}};

constexpr const char* kNames =
    "cie:1 ... cie:15, cie-custom:a,b,c,d,e, cie-clear, ies-partly-cloudy, cie-overcast, "
    "radiance-intermediate, perez:epsilon,delta";

// Shortest text that reads back as the same double.
std::string format_number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, ec == std::errc() ? end : buf);
}

// Exactly `count` comma-separated numbers and nothing else (locale-independent).
bool parse_numbers(std::string_view text, double* out, int count) {
  const char* p = text.data();
  const char* const last = text.data() + text.size();
  for (int i = 0; i < count; ++i) {
    const auto [end, ec] = std::from_chars(p, last, out[i]);
    if (ec != std::errc() || !std::isfinite(out[i])) return false;
    p = end;
    if (i + 1 < count) {
      if (p == last || *p != ',') return false;
      ++p;
    }
  }
  return p == last;
}

[[noreturn]] void bad_name(std::string_view text, const std::string& why) {
  throw UsageError("sky model \"" + std::string(text) + "\": " + why + "; expected one of " +
                   kNames);
}

}  // namespace

SkyCoefficients cie_standard_coefficients(int type) {
  if (type < 1 || type > 15) {
    throw UsageError("CIE standard sky type " + std::to_string(type) + " is not 1-15");
  }
  return kCieStandard[static_cast<std::size_t>(type - 1)];
}

SkySpec SkySpec::cie_standard(int type) {
  SkySpec s;
  s.kind = SkyKind::kCieGeneral;
  s.cie = cie_standard_coefficients(type);
  s.cie_type = type;
  return s;
}

SkySpec SkySpec::cie_custom(const SkyCoefficients& k) {
  if (!(std::isfinite(k.a) && std::isfinite(k.b) && std::isfinite(k.c) && std::isfinite(k.d) &&
        std::isfinite(k.e))) {
    throw UsageError("CIE sky coefficients must be finite numbers");
  }
  // Why: φ(Z) = 1 + a e^{b/cos Z} has the finite horizon limit of CIE S 011 only for b ≤ 0.
  if (k.b > 0) throw UsageError("CIE sky coefficient b must be <= 0, got " + format_number(k.b));
  SkySpec s;
  s.kind = SkyKind::kCieGeneral;
  s.cie = k;
  s.cie_type = 0;
  return s;
}

SkySpec SkySpec::simple(SkyKind kind) {
  if (kind == SkyKind::kCieGeneral || kind == SkyKind::kPerez) {
    throw UsageError("SkySpec::simple: this sky kind needs parameters");
  }
  SkySpec s;
  s.kind = kind;
  s.cie_type = 0;
  s.cie = {};
  return s;
}

SkySpec SkySpec::perez(double epsilon, double delta) {
  if (!std::isfinite(epsilon) || !std::isfinite(delta)) {
    throw UsageError("Perez sky clearness and brightness must be finite numbers");
  }
  SkySpec s;
  s.kind = SkyKind::kPerez;
  s.cie_type = 0;
  s.cie = {};
  s.perez_epsilon = epsilon;
  s.perez_delta = delta;
  return s;
}

std::string SkySpec::name() const {
  switch (kind) {
    case SkyKind::kCieGeneral:
      if (cie_type > 0) return "cie:" + std::to_string(cie_type);
      return "cie-custom:" + format_number(cie.a) + "," + format_number(cie.b) + "," +
             format_number(cie.c) + "," + format_number(cie.d) + "," + format_number(cie.e);
    case SkyKind::kCie1973Clear: return "cie-clear";
    case SkyKind::kIesPartlyCloudy: return "ies-partly-cloudy";
    case SkyKind::kCieOvercast: return "cie-overcast";
    case SkyKind::kRadianceIntermediate: return "radiance-intermediate";
    case SkyKind::kPerez: return "perez:" + format_number(perez_epsilon) + "," + format_number(perez_delta);
  }
  return {};
}

std::string sky_spec_names() { return kNames; }

SkySpec parse_sky_spec(std::string_view text) {
  if (text == "cie-clear") return SkySpec::simple(SkyKind::kCie1973Clear);
  if (text == "ies-partly-cloudy") return SkySpec::simple(SkyKind::kIesPartlyCloudy);
  if (text == "cie-overcast") return SkySpec::simple(SkyKind::kCieOvercast);
  if (text == "radiance-intermediate") return SkySpec::simple(SkyKind::kRadianceIntermediate);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) bad_name(text, "unknown name");
  const std::string_view head = text.substr(0, colon);
  const std::string_view args = text.substr(colon + 1);
  double v[5];
  if (head == "cie") {
    if (args.empty() || args.size() > 2 ||
        !std::all_of(args.begin(), args.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      bad_name(text, "the CIE type must be an integer 1-15");
    }
    const int type = std::stoi(std::string(args));
    if (type < 1 || type > 15) bad_name(text, "the CIE type must be an integer 1-15");
    return SkySpec::cie_standard(type);
  }
  if (head == "cie-custom") {
    if (!parse_numbers(args, v, 5)) bad_name(text, "cie-custom needs five numbers a,b,c,d,e");
    return SkySpec::cie_custom({v[0], v[1], v[2], v[3], v[4]});
  }
  if (head == "perez") {
    if (!parse_numbers(args, v, 2)) bad_name(text, "perez needs two numbers epsilon,delta");
    return SkySpec::perez(v[0], v[1]);
  }
  bad_name(text, "unknown name");
}

}  // namespace probe
