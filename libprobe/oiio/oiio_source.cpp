// The plugin's RowSource: OIIO ImageInput, one subimage at its top MIP level, converted to float
// and de-interleaved into planar RGB a strip at a time (tiled files: one band of tiles at a time).
#include "oiio_formats.h"

#include "probe/core/error.h"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace probe {
namespace {

// Which file channels feed R, G, B: channel indices relative to [begin, end), the contiguous
// range read from the file.
struct ChannelPick {
  int begin = 0;
  int end = 0;
  std::array<int, 3> rgb{};
};

// Missing or unreadable is 66; only a file we can open but OIIO cannot decode is 65.
void check_readable(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(kExitNoInput, path, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw IoError(kExitNoInput, path, "not a regular file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw IoError(kExitNoInput, path, std::strerror(errno));
  std::fclose(f);
}

int find_channel(const OIIO::ImageSpec& spec, const char* name) {
  for (int c = 0; c < spec.nchannels; ++c)
    if (spec.channel_name(c) == name) return c;
  return -1;
}

std::string channel_list(const OIIO::ImageSpec& spec) {
  std::string names;
  for (int c = 0; c < spec.nchannels; ++c)
    names += (c ? ", " : "") + std::string(spec.channel_name(c));
  return names;
}

// Channels named R, G, B win (EXR layers: only the unprefixed ones); otherwise 1 channel (or
// luminance + alpha) is grey and 3 or 4 are RGB in file order.
ChannelPick pick_channels(const OIIO::ImageSpec& spec, const std::string& path, ImageMeta& meta) {
  const int n = spec.nchannels;
  const std::array<int, 3> named{find_channel(spec, "R"), find_channel(spec, "G"),
                                 find_channel(spec, "B")};
  std::array<int, 3> rgb{};
  if (named[0] >= 0 && named[1] >= 0 && named[2] >= 0) {
    rgb = named;
  } else if (n == 1 || (n == 2 && spec.alpha_channel == 1)) {
    rgb = {0, 0, 0};
  } else if (n == 3 || n == 4) {
    rgb = {0, 1, 2};
  } else {
    throw DataError(path, std::to_string(n) + " channels (" + channel_list(spec) +
                              "), expected 1, 3 or 4, or channels named R, G, B");
  }
  meta.source_channels = n;
  meta.alpha_ignored = n == 4 || spec.alpha_channel >= 0;
  ChannelPick pick;
  pick.begin = *std::min_element(rgb.begin(), rgb.end());
  pick.end = *std::max_element(rgb.begin(), rgb.end()) + 1;
  for (int i = 0; i < 3; ++i) pick.rgb[i] = rgb[i] - pick.begin;
  return pick;
}

int count_subimages(OIIO::ImageInput& in) {
  int n = 1;
  while (in.seek_subimage(n, 0)) ++n;
  (void)in.geterror();  // the failed seek's message is expected; clear it
  return n;
}

void seek_subimage(OIIO::ImageInput& in, int subimage, const std::string& path) {
  if (subimage <= 0) return;
  if (in.seek_subimage(subimage, 0)) return;
  (void)in.geterror();
  const int n = count_subimages(in);
  throw UsageError("has no subimage " + std::to_string(subimage) + " (it has " +
                       std::to_string(n) + ", numbered from 0)",
                   path);
}

class OiioSource final : public RowSource {
 public:
  OiioSource(std::unique_ptr<OIIO::ImageInput> in, std::string path, int subimage)
      : in_(std::move(in)), path_(std::move(path)), subimage_(subimage) {
    const OIIO::ImageSpec& spec = in_->spec();
    if (spec.deep) throw DataError(path_, "is a deep image; flatten it first");
    if (spec.depth > 1) throw DataError(path_, "is a volume image (depth > 1)");
    if (spec.width <= 0 || spec.height <= 0) throw DataError(path_, "has no pixels");
    width_ = spec.width;
    height_ = spec.height;
    pick_ = pick_channels(spec, path_, meta_);
    meta_.format = in_->format_name();
    meta_.pixel_type = spec.format.c_str();
    read_meta_from_spec(spec, meta_);
  }

  void read_rows(int n, float* r, float* g, float* b) override {
    if (n < 1 || next_row_ + n > height_)
      throw Error(kExitInternal, path_, "read_rows past the last row");
    float* planes[3] = {r, g, b};
    if (in_->spec().tile_height > 0) {
      for (int i = 0; i < n; ++i) {
        const float* row = tiled_row(next_row_ + i);
        deinterleave(row, 1, planes, static_cast<std::size_t>(i) * width_);
      }
    } else {
      read_scanlines(next_row_, n);
      deinterleave(buffer_.data(), n, planes, 0);
    }
    next_row_ += n;
  }

  int preferred_strip() const override {
    const int tile = in_->spec().tile_height;
    return tile > 0 ? tile : 64;
  }

 private:
  int picked_channels() const { return pick_.end - pick_.begin; }

  void read_scanlines(int y0, int n) {
    const OIIO::ImageSpec& spec = in_->spec();
    buffer_.resize(static_cast<std::size_t>(n) * width_ * picked_channels());
    const bool ok = in_->read_scanlines(subimage_, 0, spec.y + y0, spec.y + y0 + n, spec.z,
                                        pick_.begin, pick_.end, OIIO::TypeFloat, buffer_.data());
    // Why has_error too: OIIO 2.4's TIFF reader returns true from a multi-strip read whose
    // strips failed (truncated file), leaving only the error message behind.
    if (!ok || in_->has_error()) throw_read_error(y0, n);
  }

  // The row y of a tiled file, reading the band of tiles holding it when it is not cached.
  const float* tiled_row(int y) {
    const OIIO::ImageSpec& spec = in_->spec();
    if (y < band_y0_ || y >= band_y0_ + band_rows_) {
      band_y0_ = y - y % spec.tile_height;
      band_rows_ = std::min(spec.tile_height, height_ - band_y0_);
      buffer_.resize(static_cast<std::size_t>(band_rows_) * width_ * picked_channels());
      const bool ok = in_->read_tiles(subimage_, 0, spec.x, spec.x + width_, spec.y + band_y0_,
                                      spec.y + band_y0_ + band_rows_, spec.z, spec.z + 1,
                                      pick_.begin, pick_.end, OIIO::TypeFloat, buffer_.data());
      if (!ok || in_->has_error()) {  // has_error: as in read_scanlines
        band_rows_ = 0;
        throw_read_error(band_y0_, std::min(spec.tile_height, height_ - band_y0_));
      }
    }
    return buffer_.data() + static_cast<std::size_t>(y - band_y0_) * width_ * picked_channels();
  }

  // rows × width pixels of picked_channels() interleaved floats → planes, from plane offset.
  void deinterleave(const float* src, int rows, float* const planes[3], std::size_t offset) const {
    const int step = picked_channels();
    const std::size_t count = static_cast<std::size_t>(rows) * width_;
    for (int c = 0; c < 3; ++c) {
      const float* in = src + pick_.rgb[c];
      float* out = planes[c] + offset;
      for (std::size_t i = 0; i < count; ++i) out[i] = in[i * step];
    }
  }

  [[noreturn]] void throw_read_error(int y0, int n) {
    std::string why = in_->geterror();
    why = why.substr(0, why.find('\n'));  // OIIO repeats the message per strip
    if (why.empty()) why = "decoding failed";
    throw DataError(path_, "rows " + std::to_string(y0) + "-" + std::to_string(y0 + n - 1) +
                               ": " + why + " (corrupt or truncated?)");
  }

  std::unique_ptr<OIIO::ImageInput> in_;
  std::string path_;
  int subimage_;
  ChannelPick pick_;
  std::vector<float> buffer_;
  int band_y0_ = 0;
  int band_rows_ = 0;  // rows of tiles cached in buffer_ (tiled files)
};

}  // namespace

std::unique_ptr<RowSource> open_oiio_source(const std::string& path, int subimage) {
  check_readable(path);
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "OpenImageIO cannot read it";
    throw DataError(path, "not a readable image: " + why);
  }
  seek_subimage(*in, subimage, path);
  return std::make_unique<OiioSource>(std::move(in), path, std::max(subimage, 0));
}

}  // namespace probe
