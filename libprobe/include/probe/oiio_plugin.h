// The optional OpenImageIO plugin (libprobe-oiio.so), opened with dlopen only when a tool needs a
// format other than EXR / RGBE / PFM or writes an 8-bit preview: linking OIIO costs ~0.37 s and
// ~125 MB at every process start, which would dominate a Makefile step on a 2k probe.
#pragma once

#include "probe/codec.h"

#include <cstdint>
#include <memory>
#include <string>

namespace probe {

class FormatPlugin {
 public:
  virtual ~FormatPlugin() = default;
  // Opens any format OIIO reads (TIFF, PNG, JPEG, ...). subimage < 0: the first. meta.pixel_type
  // says the stored type ("uint8", "uint16", "half", "float") so callers can refuse LDR input.
  virtual std::unique_ptr<RowSource> open(const std::string& path, int subimage) = 0;
  // Writes img as scene-linear float (or half where the format has it and opt.half) to path, the
  // format chosen by its extension; metadata per DESIGN §5 where the format can carry it.
  virtual void write(const std::string& path, const Image& img, const WriteOptions& opt) = 0;
  // Writes an 8-bit RGB image (display-referred, already transformed) as PNG/JPEG/... by extension.
  virtual void write_8bit(const std::string& path, int width, int height,
                          const std::uint8_t* rgb) = 0;
};

// The plugin, loaded on first use (build tree, then PROBE_PLUGINDIR, then $PROBE_PLUGIN_DIR).
// Throws IoError(kExitInternal) naming what failed to load.
FormatPlugin& format_plugin();

}  // namespace probe

// The one symbol the plugin exports.
extern "C" probe::FormatPlugin* probe_format_plugin_entry();
