// Portable float maps (.pfm): "PF" (RGB) and "Pf" (grey) 32-bit float images, either byte
// order. Files store rows bottom to top; the reader still delivers them top to bottom.
#pragma once

#include "probe/io/codec.h"

#include <cstddef>
#include <memory>
#include <string>

namespace probe {

// Opens a PFM file and streams its rows top to bottom, reading each strip with one positioned
// read (the file is never loaded whole). The scale line's sign gives the byte order (negative:
// little endian); its magnitude is not applied and is kept as meta.extra["pfm:scale"]. Grey
// files give r = g = b and meta.source_channels = 1. Values (NaN and Inf included) are passed
// through unchanged.
// Throws IoError(kExitNoInput) when the file cannot be opened, DataError for a malformed header
// or truncated data (naming the first missing row, counted from the top).
std::unique_ptr<RowSource> open_pfm(const std::string& path);

// Writes img to exactly `path` (callers do the temporary-file dance) as little-endian "PF" with
// scale -1.0, rows bottom to top. PFM has no metadata, so img.meta is not written.
// Throws IoError(kExitCantCreate) when the file cannot be created, IoError(kExitIo) when a
// write fails.
void write_pfm(const std::string& path, const Image& img);

// True when head (the first n bytes of a file) starts with "PF" or "Pf" and a whitespace byte.
bool looks_like_pfm(const unsigned char* head, std::size_t n);

}  // namespace probe
