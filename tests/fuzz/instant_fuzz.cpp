// Fuzzes the time notations (parse_time: ISO 8601, offsets, local times in an IANA zone) and
// checks that every accepted time is a valid UTC instant. Input lines: the time, the zone.
#include "fuzz_input.h"
#include "probe/capture/instant.h"

#include <optional>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto in = probe::fuzz::lines(data, size, 2);
  const auto ambiguous = static_cast<probe::AmbiguousLocalTime>(size % 3);
  std::optional<probe::ParsedTime> t;
  probe::fuzz::expect_only_probe_errors([&] { t = probe::parse_time(in[0], in[1], ambiguous); });
  if (!t) return 0;
  // Outside the catch: an accepted time that is no valid instant escapes as a finding.
  probe::check_instant(t->utc, "the parsed time");
  (void)probe::julian_day(t->utc);
  (void)probe::format_iso8601(t->utc);
  (void)probe::day_of_year(t->utc);
  return 0;
}
