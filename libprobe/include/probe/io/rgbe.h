// Radiance RGBE pictures (.hdr, .pic): our own bounds-checked streaming reader and a
// Radiance-compatible run-length writer. Pixels are decoded as Radiance's colr_color does,
// (m + ½)·2^(e−136) (OIIO reads m·2^(e−136), 0.2–0.4 % lower); EXPOSURE is reported in the
// metadata, never applied to the pixels.
#pragma once

#include "probe/io/codec.h"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace probe {

// Opens a Radiance picture and streams its rows top to bottom. Header handling:
//  - magic `#?RADIANCE` or `#?RGBE`; FORMAT=32-bit_rle_rgbe (32-bit_rle_xyze is a DataError:
//    convert it first with Radiance's `ra_xyze -r`);
//  - EXPOSURE= lines multiply into meta.radiance_exposure; PRIMARIES= fills meta.chromaticities
//    (a degenerate line such as Photoshop's `PRIMARIES=0 0 0 0 0 0 0 0` is ignored);
//  - PROBE_LAYOUT=, PROBE_ORIENTATION= (degrees), PROBE_NITS_PER_UNIT= (cd/m² per unit),
//    PROBE_COLORSPACE=, PROBE_LIGHTS= fill the matching meta fields;
//  - CAPDATE=, GMT=, LATLONG=, COLORCORR= and other PROBE_* / probe:* lines go to meta.extra,
//    keyed by the name before '=' (value trimmed).
// Resolution `-Y H +X W` streams; `+Y H +X W` (bottom-up) is decoded into memory at open and
// delivered top-down; other orientations are a DataError. Scanlines may be new-style RLE,
// old-style RLE or flat, mixed. meta.compression is "rle" when the first scanline is run-length
// encoded (either style), else "flat".
// Throws IoError(kExitNoInput) when the file cannot be opened, DataError on anything malformed.
std::unique_ptr<RowSource> open_rgbe(const std::string& path);

// Writes img to exactly `path` (callers do the temporary-file dance) as `#?RADIANCE`,
// FORMAT=32-bit_rle_rgbe, with PRIMARIES= when img.meta.chromaticities is set, EXPOSURE= when
// img.meta.radiance_exposure is set and not 1 (the pixels are written unscaled, so it still
// holds), the probe:* metadata as PROBE_* lines (see open_rgbe) and the meta.extra entries the
// reader keeps (CAPDATE, GMT, LATLONG, COLORCORR, PROBE_*, probe:*). Scanlines 8…32767
// pixels wide are new-style RLE (runs of ≥ 4, as Radiance's fwritecolrs), others flat.
// Negative and NaN values are written as 0; values beyond the RGBE range (≈1.7e38) are clamped
// to it; pixels whose largest channel is ≤ 1e-32 are written as 0 (as Radiance's setcolr).
// Throws IoError(kExitCantCreate) when the file cannot be created, IoError(kExitIo) when a
// write fails.
// Large images are encoded on set_rgbe_threads' threads.
void write_rgbe(const std::string& path, const Image& img);

// As write_rgbe, but the scanline of every row not in changed_rows is copied byte for byte from
// source, the RGBE file img was read from (so those rows keep exactly the source's pixels, in
// its own scanline style), and only the changed rows are encoded. Returns false, with the reason
// in *why_not and nothing left at path, when source cannot be patched: its scanlines are stored
// bottom-up (+Y), its size is not img's, or it no longer reads (changed since it was read).
bool write_rgbe_patched(const std::string& path, const std::string& source, const Image& img,
                        const std::vector<int>& changed_rows, std::string* why_not);

// Threads the RGBE reader and writer may use: 1 works on the calling thread only; 0 (the
// default) one per core. open_rgbe's readers use at most two (a large strip is converted to
// float on the second while the first decodes); write_rgbe encodes a large image's rows on all.
void set_rgbe_threads(int threads);

// True when head (the first n bytes of a file) starts with `#?RADIANCE` or `#?RGBE`.
bool looks_like_rgbe(const unsigned char* head, std::size_t n);

}  // namespace probe
