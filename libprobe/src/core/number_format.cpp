// Number formatting (format.h).
#include "probe/core/number_format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace probe {

std::string format_sig(double v, int digits) {
  char buf[64];  // %g of at most 17 significant digits and an exponent fits
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(digits, 1, 17), v);
  return buf;
}

std::string format_fixed(double v, int decimals) {
  if (v == 0.0) v = 0.0;  // -0 → 0
  // Sized for any value: %f of 1e300 has 301 digits before the point.
  const int n = std::snprintf(nullptr, 0, "%.*f", decimals, v);
  if (n < 0) return "?";
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(s.data(), s.size(), "%.*f", decimals, v);
  s.resize(static_cast<std::size_t>(n));
  // A negative value that rounds to zero prints as "-0.00": drop the sign.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string format_shortest(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

double round_sig6(double v) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  return std::stod(format_sig(v, 6));
}

}  // namespace probe
