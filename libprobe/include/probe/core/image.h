// An in-memory probe: three planar float channels (scene-linear RGB) plus the metadata that
// travels between tools (docs/conventions.md, Image metadata). Planes are row-major, row 0 at the
// top of the image.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace probe {

// CIE xy chromaticities of the red, green, blue primaries and the white point.
struct Chromaticities {
  std::array<double, 2> red{0.64, 0.33};
  std::array<double, 2> green{0.30, 0.60};
  std::array<double, 2> blue{0.15, 0.06};
  std::array<double, 2> white{0.3127, 0.3290};
  bool operator==(const Chromaticities& o) const {
    return red == o.red && green == o.green && blue == o.blue && white == o.white;
  }
};

// What a file said about itself; every field is optional because files rarely say all of it.
struct ImageMeta {
  std::string format;                     // reader that decoded it: "openexr", "rgbe", "pfm", OIIO's name
  std::optional<std::string> layout;      // probe:layout, or EXR envmap ("latlong" / "cube")
  std::optional<double> orientation_deg;  // probe:orientation
  std::optional<double> nits_per_unit;    // probe:nitsPerUnit
  std::optional<double> white_luminance;  // EXR whiteLuminance (cd/m² of RGB 1,1,1)
  std::optional<double> radiance_exposure;  // product of Radiance EXPOSURE= lines
  std::optional<Chromaticities> chromaticities;  // EXR chromaticities / Radiance PRIMARIES
  std::optional<std::string> colorspace;  // OCIO name recorded in the file (probe:colorspace)
  std::string compression;                // EXR compression name, "rle"/"flat" for RGBE, "" if none
  int source_channels = 3;                // channels the file had (1 = luminance, 4 = RGBA)
  bool alpha_ignored = false;
  std::string pixel_type;                 // "half", "float", "uint8", ...
  std::string lights_json;                // probe:lights attribute, if any
  // Other string attributes worth keeping (capture metadata: capDate, utcOffset, latitude,
  // longitude, altitude; Radiance CAPDATE, GMT, LATLONG), by their name in the file.
  std::map<std::string, std::string> extra;
};

// An allocator whose value-less construct() leaves floats uninitialised, so that a reader can
// fill a fresh image without first zeroing it (a 16k image is 1.6 GB: zeroing costs ~0.6 s).
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

class Image {
 public:
  Image() = default;
  // All channels 0.
  Image(int width, int height) { resize(width, height); }
  // Channels left uninitialised: for code that writes every pixel (readers, resamplers).
  static Image uninitialized(int width, int height) {
    Image img;
    img.width_ = width;
    img.height_ = height;
    img.data_.resize(static_cast<std::size_t>(width) * height * 3);
    return img;
  }

  void resize(int width, int height) {
    width_ = width;
    height_ = height;
    data_.assign(static_cast<std::size_t>(width) * height * 3, 0.0f);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return data_.empty(); }
  std::size_t pixel_count() const { return static_cast<std::size_t>(width_) * height_; }

  // Channel c (0 = R, 1 = G, 2 = B) as one row-major plane of width()*height() floats.
  float* plane(int c) { return data_.data() + c * pixel_count(); }
  const float* plane(int c) const { return data_.data() + c * pixel_count(); }
  float& at(int c, int x, int y) {
    return plane(c)[static_cast<std::size_t>(y) * width_ + x];
  }
  float at(int c, int x, int y) const {
    return plane(c)[static_cast<std::size_t>(y) * width_ + x];
  }

  ImageMeta meta;

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<float, DefaultInitAllocator<float>> data_;
};

}  // namespace probe
