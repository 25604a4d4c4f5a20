// Fuzzes place parsing: coordinates in every notation (decimal, DMS, UTM/UPS, MGRS through
// GeographicLib), name folding, and gazetteer look-ups (resolve_place). Checks that accepted
// coordinates are on the globe.
#include "fuzz_input.h"
#include "probe/capture/place.h"

#include <cmath>
#include <optional>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)probe::fold_place_name(text);
  std::optional<probe::Place> p;
  probe::fuzz::expect_only_probe_errors([&] { p = probe::resolve_place(text); });
  if (!p) return 0;
  if (!(std::fabs(p->latitude_deg) <= 90.0) || !(std::fabs(p->longitude_deg) <= 180.0)) std::abort();
  return 0;
}
