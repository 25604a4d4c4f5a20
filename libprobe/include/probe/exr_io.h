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

// Rows per strip for a file of this width and compression block height: eight blocks so
// OpenEXR's threads have work, at least 64 rows, but at most ~24 MB of float RGB per strip
// (whole blocks) so a double-buffered pass over a 16k probe stays under 100 MB.
int exr_strip_rows(int lines_per_block, int width);

// True for the four-byte OpenEXR magic number.
bool looks_like_exr(const unsigned char* head, std::size_t n);

// Threads OpenEXR may use for (de)compression; 0 = one per core.
void set_exr_threads(int threads);

}  // namespace probe
