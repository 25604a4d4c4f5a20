// Number formatting (format.h).
#include "probe/format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace probe {

std::string format_sig(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string format_fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v == 0.0 ? 0.0 : v);
  std::string s = buf;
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
