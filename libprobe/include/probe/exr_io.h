// OpenEXR through the OpenEXR library itself (not OIIO): the fast path for probes. Reads stream
// in strips of whole compression blocks; writes carry DESIGN §5's probe:* attributes.
#pragma once

#include "probe/codec.h"

#include <memory>
#include <string>
#include <vector>

namespace probe {

// Opens part `part` of an EXR file (part < 0: the first part with R, G, B or Y channels).
// Tiled and mip-mapped parts give their top level. ZIP/ZIPS scanline parts are decoded through
// OpenEXR's core API with libdeflate (exr_core_reader.h) unless $PROBE_EXR_CORE is "0".
// Throws DataError / IoError naming the file.
std::unique_ptr<RowSource> open_exr(const std::string& path, int part = -1);

// Writes img to exactly `path` (callers do the temporary-file dance). Half output switches to
// float when a value exceeds the half range (65504), since a sun would otherwise become Inf;
// the returned notes say so.
std::vector<std::string> write_exr(const std::string& path, const Image& img,
                                   const WriteOptions& opt);

// True for the four-byte OpenEXR magic number.
bool looks_like_exr(const unsigned char* head, std::size_t n);

// Threads OpenEXR may use for (de)compression; 0 = one per core.
void set_exr_threads(int threads);

}  // namespace probe
