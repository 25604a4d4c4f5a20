// The optional OpenImageIO plugin (libprobe-oiio.so), opened with dlopen only when a tool needs a
// format other than EXR / RGBE / PFM or writes an 8-bit preview: linking OIIO costs ~0.37 s and
// ~125 MB at every process start, which would dominate a Makefile step on a 2k probe.
#pragma once

#include "probe/io/codec.h"

#include <cstdint>
#include <memory>
#include <string>

namespace probe {

class FormatPlugin {
 public:
  virtual ~FormatPlugin() = default;
  // Opens any format OIIO reads (TIFF, PNG, JPEG, ...): subimage (< 0: the first) at its top
  // MIP level, values converted to float as OIIO normalises them (uint8 v → v/255, no sRGB
  // decoding). meta.pixel_type says the stored type ("uint8", "uint16", "half", "float") so
  // callers can refuse LDR input; meta.format is OIIO's format name ("tiff", "png").
  // Channels: named R, G, B if present; else 1 = grey (source_channels 1), 3 = RGB, 4 = RGB +
  // ignored alpha (alpha_ignored). Throws IoError(66) missing/unreadable, DataError(65) not
  // decodable / other channel counts / corrupt rows (from read_rows), UsageError no such subimage.
  virtual std::unique_ptr<RowSource> open(const std::string& path, int subimage) = 0;
  // Writes img as scene-linear float (half only for OpenEXR with opt.half) to exactly path, the
  // format chosen by its extension; metadata per docs/conventions.md where the format can carry it
  // (TIFF: as JSON in ImageDescription). Throws UsageError for an unknown extension or a format
  // without float pixels, IoError(73) cannot create, IoError(74) write failure.
  virtual void write(const std::string& path, const Image& img, const WriteOptions& opt) = 0;
  // Writes an 8-bit RGB image (display-referred, already transformed; width × height × 3 bytes,
  // row 0 at the top) as PNG/JPEG (quality 90)/... by extension, to exactly path. Errors as write.
  virtual void write_8bit(const std::string& path, int width, int height,
                          const std::uint8_t* rgb) = 0;
};

// The plugin, loaded once on first use (thread-safe) from the first of these directories that
// holds a loadable libprobe-oiio.so:
//   1. $PROBE_PLUGIN_DIR, if set;
//   2. for an executable inside the build tree: the build tree's libprobe/oiio, and nothing else;
//   3. for any other executable: the plugin directory relative to the executable
//      (<exe dir>/../lib/<multiarch>/probe-tools), so a relocated installation uses its own
//      plugin, then the configured install directory (PROBE_PLUGINDIR). Never the build tree.
// The policy is src/core/data_paths.h's.
// Throws IoError(kExitInternal) listing each directory tried and why it failed.
FormatPlugin& format_plugin();

// The plugin's file name, as the loader looks for it.
inline constexpr const char* kFormatPluginFile = "libprobe-oiio.so";

}  // namespace probe

// The one symbol the plugin exports.
extern "C" probe::FormatPlugin* probe_format_plugin_entry();
