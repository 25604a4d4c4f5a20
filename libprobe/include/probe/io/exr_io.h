// OpenEXR through the OpenEXR library itself (not OIIO): the fast path for probes. Reads stream
// in strips of whole compression blocks; writes carry the probe:* attributes
// (docs/conventions.md, Image metadata).
#pragma once

#include "probe/io/codec.h"

#include <memory>
#include <string>
#include <vector>

namespace probe {

// Opens part `part` of an EXR file (part < 0: the first part with R, G, B or Y channels).
// Tiled and mip-mapped parts give their top level. Luminance/chroma parts (Y, RY, BY) are
// converted to RGB as OpenEXR does, with the file's chromaticities: with 2×2 subsampled chroma
// (RgbaOutputFile's WRITE_YC) by OpenEXR's RgbaInputFile, in half precision, which reads a first
// part only (such a part elsewhere in a multi-part file is a DataError); at full resolution
// directly. A luminance-only part (Y) gives R = G = B = Y. ZIP/ZIPS scanline parts are decoded through
// OpenEXR's core API with libdeflate (exr_core_reader.h) unless $PROBE_EXR_CORE is "0".
// Throws DataError / IoError naming the file.
std::unique_ptr<RowSource> open_exr(const std::string& path, int part = -1);

// Writes img to exactly `path` (callers do the temporary-file dance). Half output switches to
// float when a value exceeds the half range (65504), since a sun would otherwise become Inf,
// and dwaa / dwab switch to zip then (their DCT keeps R, G, B as half even in float channels);
// the returned notes say so.
std::vector<std::string> write_exr(const std::string& path, const Image& img,
                                   const WriteOptions& opt);

// True when an EXR sample of pixel_type ("half" or "float") written with this compression (the
// names of WriteOptions::compression) decodes bit for bit to what was written: none, rle, zips,
// zip and piz always; pxr24 for half (it rounds float to 24 bits); b44 and b44a for float (they
// compress only half channels, 4x4 blocks at a shared scale); never dwaa or dwab (a quantised
// DCT, for half and float alike).
bool exr_compression_exact(const std::string& compression, const std::string& pixel_type);

// The compression for a tool's modified copy of an image: the EXR input's own when it is exact
// for the input's pixel type (exr_compression_exact), else zip (lossless), so the file holds
// the values the tool computed and nothing it did not touch loses a second generation.
std::string exr_rewrite_compression(const ImageMeta& meta);

// Writes img to path as a copy of the EXR file `source` in which only the scanline chunks that
// hold one of changed_rows (sorted or not) are decoded, patched (R, G, B from img; other
// channels as they were) and re-encoded with the source's compression; every other chunk is
// copied compressed, byte for byte. The header keeps all of the source's attributes, with
// meta's probe:layout, probe:orientation, probe:nitsPerUnit and probe:lights set. For a tool
// that changes a few pixels of a 16k probe this costs a file copy instead of a compression.
// Returns false, having written nothing and with the reason in *why_not (when given), when the
// source does not fit: not a single scanline part of img's size with half or float R, G, B
// channels; a compression that is not exact for them (exr_compression_exact: pxr24 on float,
// dwaa, dwab) or is b44 / b44a (whose core-library codec is not trusted); a patched value that
// does not fit the channel's type; or a chunk OpenEXR's core library cannot read or decode.
// The caller then writes the whole image (with exr_rewrite_compression). Throws IoError
// (73/74) when writing fails. path must be a file of this process's own (an AtomicOutput's
// temporary): OpenEXR's core library removes it when a write fails (EXR_WRITE_FILE_DIRECTLY).
bool write_exr_patched(const std::string& path, const std::string& source, const Image& img,
                       const std::vector<int>& changed_rows, std::string* why_not = nullptr);

// True for the four-byte OpenEXR magic number.
bool looks_like_exr(const unsigned char* head, std::size_t n);

// Threads OpenEXR may use for (de)compression; 0 = one per core.
void set_exr_threads(int threads);

}  // namespace probe
