// Where and when a probe was taken, written into an image's metadata: the inverse of
// capture_time() (instant.h), which reads the instant back from any of the formats written here.
#pragma once

#include "probe/capture/instant.h"

#include <optional>

namespace probe {

struct ImageMeta;  // probe/core/image.h

// Sets meta->extra so that each writer stores the capture in its format's own attributes:
// OpenEXR's standard attributes capDate (local "YYYY:MM:DD HH:MM:SS"), utcOffset (seconds,
// UTC − local: ImfStandardAttributes.h "UTC == local time + utcOffset", so +03:00 is −10800),
// latitude (degrees north), longitude (degrees east) and altitude (metres, only when known);
// Radiance's CAPDATE (local), GMT (UTC) and LATLONG ("lat lon", degrees north and east, the
// header's convention, unlike gensky's west-positive -o). The attributes hold whole seconds:
// the time is rounded to the nearest one. Returns false, leaving out the dates (the place is
// still set), when the local or UTC year lies outside 0000…9999, which the date form cannot hold.
// Throws probe::UsageError for an invalid instant (check_instant) or a non-finite coordinate.
bool set_capture_metadata(const ParsedTime& time, double latitude_deg, double longitude_deg,
                          std::optional<double> altitude_m, ImageMeta* meta);

}  // namespace probe
