// The plugin's writers: scene-linear float images (planar → interleaved strips) and 8-bit
// display-referred previews, to exactly the path given (the caller does temp file + rename).
#include "oiio_formats.h"

#include "probe/core/error.h"

#include <algorithm>
#include <vector>

namespace probe {
namespace {

constexpr int kStripRows = 64;

std::unique_ptr<OIIO::ImageOutput> create_output(const std::string& path) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    (void)OIIO::geterror();  // "could not find a format writer for ..."
    throw UsageError("no image format for this file name's extension", path);
  }
  return out;
}

void open_output(OIIO::ImageOutput& out, const std::string& path, const OIIO::ImageSpec& spec) {
  if (!out.open(path, spec)) throw IoError(kExitCantCreate, path, out.geterror());
}

void close_output(OIIO::ImageOutput& out, const std::string& path) {
  if (!out.close()) throw IoError(kExitIo, path, out.geterror());
}

bool is_float(OIIO::TypeDesc t) {
  return t.basetype == OIIO::TypeDesc::FLOAT || t.basetype == OIIO::TypeDesc::HALF ||
         t.basetype == OIIO::TypeDesc::DOUBLE;
}

// Why: WriteOptions.compression names EXR compressions; TIFF gets lossless deflate ("zip")
// unless "none" was asked, other formats keep their writer's default.
void set_compression(const std::string& format, const WriteOptions& opt, OIIO::ImageSpec& spec) {
  if (format == "openexr") spec.attribute("compression", opt.compression);
  if (format == "tiff") spec.attribute("compression", opt.compression == "none" ? "none" : "zip");
}

void write_strips(OIIO::ImageOutput& out, const std::string& path, const Image& img) {
  const int w = img.width();
  std::vector<float> strip(static_cast<std::size_t>(kStripRows) * w * 3);
  for (int y0 = 0; y0 < img.height(); y0 += kStripRows) {
    const int rows = std::min(kStripRows, img.height() - y0);
    const std::size_t first = static_cast<std::size_t>(y0) * w;
    const std::size_t count = static_cast<std::size_t>(rows) * w;
    for (int c = 0; c < 3; ++c) {
      const float* plane = img.plane(c) + first;
      for (std::size_t i = 0; i < count; ++i) strip[i * 3 + c] = plane[i];
    }
    if (!out.write_scanlines(y0, y0 + rows, 0, OIIO::TypeFloat, strip.data()))
      throw IoError(kExitIo, path, out.geterror());
  }
}

}  // namespace

void write_oiio_float(const std::string& path, const Image& img, const WriteOptions& opt) {
  if (img.empty()) throw Error(kExitInternal, path, "nothing to write: the image is empty");
  auto out = create_output(path);
  const std::string format = out->format_name();
  // Why half only for EXR: half TIFF is valid but few readers decode it, so TIFF stays float.
  const bool half = opt.half && format == "openexr";
  OIIO::ImageSpec spec(img.width(), img.height(), 3, half ? OIIO::TypeHalf : OIIO::TypeFloat);
  set_compression(format, opt, spec);
  write_meta_to_spec(img.meta, format, spec);
  open_output(*out, path, spec);
  // Writers that cannot hold floats (PNG, BMP, ...) quietly quantise; refuse instead.
  if (!is_float(out->spec().format))
    throw UsageError("the " + format + " format cannot store floating-point pixels; "
                     "use .exr, .tif, .hdr or .pfm", path);
  write_strips(*out, path, img);
  close_output(*out, path);
}

void write_oiio_8bit(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  if (width <= 0 || height <= 0) throw Error(kExitInternal, path, "nothing to write: no pixels");
  auto out = create_output(path);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeUInt8);
  if (std::string(out->format_name()) == "jpeg") spec.attribute("compression", "jpeg:90");
  open_output(*out, path, spec);
  if (!out->write_image(OIIO::TypeUInt8, rgb)) throw IoError(kExitIo, path, out->geterror());
  close_output(*out, path);
}

}  // namespace probe
