// The fast path for writing ZIP / ZIPS scanline EXR: OpenEXR's core C API writes the header and
// the chunk table, our code packs, predicts and deflates the chunks with libdeflate on several
// threads. Files carry the same attributes as the C++ path (plus the core library's
// type = "scanlineimage", which the C++ writer leaves implicit) and decode to the same samples.
// Setting PROBE_EXR_CORE=0 in the environment turns it off (escape hatch: the C++ path is used).
#pragma once

#include "probe/io/codec.h"

#include <string>

namespace probe {

// Writes img's R, G, B to exactly `path` as a single-part scanline EXR with half (else float)
// channels and ZIP (16 lines a chunk) or ZIPS (1 line a chunk) compression, with the attributes
// write_exr's C++ path sets from img.meta. The caller has already decided `half` (write_exr
// switches to float when a value exceeds 65504). Chunks are compressed on T =
// min(8, max(1, Imf::globalThreadCount())) threads (set_exr_threads, the tools' --threads) and
// written in order through a window of 2T + 2 chunks, so memory beyond img is about 3T + 2
// chunks whatever the image's height: ~25 MB at 2 threads, ~80 MB at 8 (16k float: 3 MB a
// chunk).
// Returns false, having done nothing, when this path does not apply: PROBE_EXR_CORE is "0",
// compression is neither "zip" nor "zips", or the host is not little-endian.
// Throws IoError(kExitCantCreate) when the file cannot be created, IoError(kExitIo) when
// writing fails (disk full, I/O error); a partly written file is left for the caller to remove.
// deflate_level (1-12, libdeflate's scale) is for measurements; the default is the tuned one.
bool write_exr_core(const std::string& path, const Image& img, bool half,
                    const std::string& compression, int deflate_level = -1);

}  // namespace probe
