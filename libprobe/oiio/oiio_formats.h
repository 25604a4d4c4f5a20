// The OpenImageIO side of the plugin (private to libprobe-oiio.so): one streaming reader, the
// float and 8-bit writers, and the mapping of probe metadata onto OIIO attributes
// (docs/conventions.md, Image metadata).
#pragma once

#include "probe/io/codec.h"

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <memory>
#include <string>

namespace probe {

// Opens path with OIIO, subimage (< 0: the first) at its top MIP level. Throws IoError(66) when
// the file is missing or unreadable, DataError(65) when it exists but OIIO cannot decode it or
// its channels are not 1, 3 or 4 (or named R, G, B), UsageError when the subimage does not exist.
std::unique_ptr<RowSource> open_oiio_source(const std::string& path, int subimage);

// Writes img as float (half for OpenEXR with opt.half) to exactly path, the format chosen by the
// extension. Throws UsageError for an unknown extension or a format that cannot hold floats,
// IoError(73) when the file cannot be created, IoError(74) when writing fails.
void write_oiio_float(const std::string& path, const Image& img, const WriteOptions& opt);

// Writes width × height interleaved 8-bit RGB (JPEG at quality 90). Errors as write_oiio_float.
void write_oiio_8bit(const std::string& path, int width, int height, const std::uint8_t* rgb);

// Fills meta's probe fields from spec: probe:* attributes, EXR-style "chromaticities", and as a
// fallback the JSON object write_meta_to_spec stores in a TIFF's ImageDescription.
// oiio:ColorSpace (OIIO's own naming, not an OCIO name) goes to meta.extra["oiio:ColorSpace"].
void read_meta_from_spec(const OIIO::ImageSpec& spec, ImageMeta& meta);

// Stores meta in spec for the writer of format (OIIO's format name): probe:* attributes always
// (kept by formats with arbitrary metadata: OpenEXR; PNG keeps the strings), meta.extra only for
// OpenEXR, and for TIFF, which drops unknown attributes, everything as one JSON object in
// ImageDescription (when there is at least one probe:* key or chromaticities).
void write_meta_to_spec(const ImageMeta& meta, const std::string& format, OIIO::ImageSpec& spec);

}  // namespace probe
