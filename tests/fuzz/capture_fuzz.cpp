// Fuzzes what a probe file's capture attributes say (latitude/longitude, Radiance LATLONG,
// altitude, GMT, CAPDATE, capDate with utcOffset) and the --place/--lat/--lon texts, through
// resolve_capture_place, capture_site and capture_time. One input line per field, in the order
// of kFields; an empty line leaves the field out.
#include "fuzz_input.h"
#include "probe/capture/capture_context.h"
#include "probe/core/image.h"
#include "probe/capture/instant.h"

#include <cmath>
#include <optional>

namespace {
const char* const kFields[] = {"--place", "--lat", "--lon", "latitude", "longitude", "LATLONG",
                               "altitude", "GMT", "CAPDATE", "capDate", "utcOffset", "--tz"};
constexpr std::size_t kFieldCount = sizeof kFields / sizeof kFields[0];
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto in = probe::fuzz::lines(data, size, kFieldCount);
  probe::PlaceOptions where;
  if (!in[0].empty()) where.place = in[0];
  if (!in[1].empty()) where.lat = in[1];
  if (!in[2].empty()) where.lon = in[2];
  probe::ImageMeta meta;
  for (std::size_t i = 3; i < kFieldCount - 1; ++i)
    if (!in[i].empty()) meta.extra[kFields[i]] = in[i];
  const std::string& zone = in[kFieldCount - 1];

  probe::fuzz::expect_only_probe_errors([&] {
    std::string how;
    const std::optional<probe::Place> place = probe::resolve_capture_place(where, meta, &how);
    if (!place) return;
    const probe::Site site = probe::capture_site(*place, std::nullopt, meta, "fuzz.exr");
    if (!std::isfinite(site.elevation_m) || !std::isfinite(site.pressure_hpa)) std::abort();
  });
  std::optional<probe::CaptureTime> t;
  probe::fuzz::expect_only_probe_errors(
      [&] { t = probe::capture_time(meta, zone, static_cast<probe::AmbiguousLocalTime>(size % 3)); });
  // Outside the catch: an accepted time that is no valid instant escapes as a finding.
  if (t) probe::check_instant(t->time.utc, "the capture time");
  return 0;
}
