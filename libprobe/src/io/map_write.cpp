// Writing a tool's output map, patched or whole (probe/io/map_write.h).
#include "probe/io/map_write.h"

#include "probe/io/exr_io.h"
#include "probe/io/rgbe.h"

namespace probe {

MapWrite write_map(AtomicOutput& out, const std::string& target, const std::string& source, const Image& img,
                   const std::vector<int>& changed_rows, const MapWriteOptions& o, const std::string& what,
                   const Diagnostics& diag) {
  MapWrite w;
  // Why patch: an input written with its own compression and precision needs only the chunks
  // (EXR) or scanlines (RGBE) holding changed pixels re-encoded; the rest is copied as stored
  // (16k: a file copy instead of seconds of compression), and every untouched pixel and
  // attribute stays as it was.
  const std::string ext = target == "-" ? "exr" : extension_of(target);
  const bool exr_out = ext == "exr";
  const bool rgbe_out = ext == "hdr" || ext == "pic" || ext == "rgbe";
  // format: ImageMeta::format of the inputs patcher can copy from; name: the format's name;
  // option: the option that asks for a whole write, if any.
  auto patch = [&](const char* format, const char* name, const char* option, auto&& patcher) {
    if (source == "-") {
      w.reason = "the input is standard input";
      return false;
    }
    if (img.meta.format != format) {
      w.reason = std::string("the input is not ") + name;
      return false;
    }
    if (option) {
      w.reason = option;
      return false;
    }
    bool patched = false;
    out.write([&](const std::string& temp) { patched = patcher(temp, source, img, changed_rows, &w.reason); });
    if (!patched) return false;
    w.mode = "patched";
    if (exr_out) w.compression = img.meta.compression;
    diag.note("\"" + target + "\": the input's " + (exr_out ? "chunks" : "scanlines") + " copied, only those with " +
              what + " re-encoded");
    return true;
  };
  if (exr_out) {
    const char* option = o.float_out ? "--float" : o.compression ? "--compression" : nullptr;
    if (patch("openexr", "EXR", option, write_exr_patched)) return w;
  } else if (rgbe_out) {
    if (patch("rgbe", "RGBE", nullptr, write_rgbe_patched)) return w;  // RGBE has one precision, one coding
  } else {
    w.reason = "the output is neither EXR nor RGBE";
  }
  w.mode = "whole";
  WriteOptions wo;
  // Why the input's precision by default: the output is the input minus or plus a few pixels;
  // writing a float input as half would lose more than the change.
  wo.half = !o.float_out && img.meta.pixel_type != "float" && o.half_holds_values;
  // Why not a lossy input's compression: it would change every pixel left alone and round the
  // changed ones, so the map would no longer balance the lights' energy.
  wo.compression = o.compression.value_or(exr_rewrite_compression(img.meta));
  if (exr_out) w.compression = wo.compression;
  if (exr_out || rgbe_out) diag.note("\"" + target + "\": the whole image written (" + w.reason + ")");
  if (exr_out && !o.compression && img.meta.format == "openexr" && wo.compression != img.meta.compression)
    diag.note("\"" + target + "\": written with " + wo.compression + ", not the input's lossy " + img.meta.compression +
              " (--compression " + img.meta.compression + " keeps it)");
  for (const auto& n : write_image(out, img, wo)) diag.note("\"" + target + "\": " + n);
  return w;
}

}  // namespace probe
