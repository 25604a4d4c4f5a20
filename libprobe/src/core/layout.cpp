// Layout names, detection, size checks, and the dispatch from probe::Layout to the per-family
// code (layout_internal.h).
#include "probe/core/layout.h"

#include "core/layout_internal.h"
#include "probe/core/error.h"

#include <algorithm>
#include <array>
#include <string>

namespace probe {

namespace {

using layout_detail::PixelWeights;

struct NamedKind {
  LayoutKind kind;
  std::string_view name;
};

constexpr std::array<NamedKind, 7> kLayoutNames{{
    {LayoutKind::kLatLong, "latlong"},
    {LayoutKind::kMirrorBall, "mirrorball"},
    {LayoutKind::kAngular, "angular"},
    {LayoutKind::kCubeVCross, "cube-vcross"},
    {LayoutKind::kCubeHCross, "cube-hcross"},
    {LayoutKind::kCubeStrip, "cube-strip"},
    {LayoutKind::kEqualArea, "equal-area"},
}};

std::string accepted_names() {
  std::string list;
  for (const NamedKind& n : kLayoutNames) {
    if (!list.empty()) list += ", ";
    list += n.name;
  }
  return list;
}

std::optional<LayoutKind> find_name(std::string_view name) {
  for (const NamedKind& n : kLayoutNames) {
    if (n.name == name) return n.kind;
  }
  return std::nullopt;
}

bool is_disc(LayoutKind kind) {
  return kind == LayoutKind::kMirrorBall || kind == LayoutKind::kAngular;
}

// Cube face edge for a cube layout of this size, or 0 when the size does not fit exactly.
int cube_face_for(LayoutKind kind, int width, int height) {
  switch (kind) {
    case LayoutKind::kCubeVCross:
      return (width % 3 == 0 && height == 4 * (width / 3)) ? width / 3 : 0;
    case LayoutKind::kCubeHCross:
      return (width % 4 == 0 && height == 3 * (width / 4)) ? width / 4 : 0;
    case LayoutKind::kCubeStrip:
      return height == 6 * width ? width : 0;
    default:
      return 0;
  }
}

bool size_fits(LayoutKind kind, int width, int height) {
  switch (kind) {
    case LayoutKind::kLatLong:
      return width == 2 * height;
    case LayoutKind::kMirrorBall:
    case LayoutKind::kAngular:
    case LayoutKind::kEqualArea:
      return width == height;
    default:
      return cube_face_for(kind, width, height) > 0;
  }
}

std::string_view size_rule(LayoutKind kind) {
  switch (kind) {
    case LayoutKind::kLatLong:
      return "width = 2 × height";
    case LayoutKind::kMirrorBall:
    case LayoutKind::kAngular:
    case LayoutKind::kEqualArea:
      return "width = height";
    case LayoutKind::kCubeVCross:
      return "width : height = 3 : 4 (faces of width/3 pixels)";
    case LayoutKind::kCubeHCross:
      return "width : height = 4 : 3 (faces of width/4 pixels)";
    case LayoutKind::kCubeStrip:
      return "height = 6 × width (six faces stacked)";
  }
  return "";
}

bool is_angular(LayoutKind kind) { return kind == LayoutKind::kAngular; }

}  // namespace

std::string_view layout_name(LayoutKind kind) {
  for (const NamedKind& n : kLayoutNames) {
    if (n.kind == kind) return n.name;
  }
  return "unknown";
}

LayoutKind parse_layout(std::string_view name) {
  if (std::optional<LayoutKind> kind = find_name(name)) return *kind;
  throw UsageError("unknown layout \"" + std::string(name) + "\"; expected one of: " +
                   accepted_names());
}

std::optional<LayoutKind> detect_layout(int width, int height,
                                        const std::optional<std::string>& attribute) {
  if (attribute) {
    // Why: OpenEXR's envmap attribute has only two values, and envmap=cube is always the
    // six-face strip (ImfEnvmap.h); our own probe:layout uses the command-line names.
    if (*attribute == "latlong") return LayoutKind::kLatLong;
    if (*attribute == "cube") return LayoutKind::kCubeStrip;
    if (std::optional<LayoutKind> kind = find_name(*attribute)) return kind;
  }
  if (width <= 0 || height <= 0) return std::nullopt;
  if (width == 2 * height) return LayoutKind::kLatLong;
  // W = H is a mirror ball or an angular map; the pixels cannot tell which.
  if (width == height) return std::nullopt;
  for (LayoutKind kind :
       {LayoutKind::kCubeVCross, LayoutKind::kCubeHCross, LayoutKind::kCubeStrip}) {
    if (cube_face_for(kind, width, height) > 0) return kind;
  }
  return std::nullopt;
}

Layout::Layout(LayoutKind kind, int width, int height)
    : kind_(kind), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || !size_fits(kind, width, height)) {
    throw DataError("", "a " + std::string(layout_name(kind)) + " image needs " +
                            std::string(size_rule(kind)) + ", but this one is " +
                            std::to_string(width) + " × " + std::to_string(height));
  }
  face_ = cube_face_for(kind, width, height);
  if (kind == LayoutKind::kLatLong) {
    layout_detail::latlong_bands(width, height, &band_omega_, &band_up_, &band_down_);
  }
}

bool Layout::direction(double x, double y, Vec3* d) const {
  if (!(x >= 0.0 && x <= width_ && y >= 0.0 && y <= height_)) return false;
  switch (kind_) {
    case LayoutKind::kLatLong:
      return layout_detail::latlong_direction(width_, height_, x, y, d);
    case LayoutKind::kMirrorBall:
    case LayoutKind::kAngular:
      return layout_detail::disc_direction(is_angular(kind_), width_, x, y, d);
    case LayoutKind::kEqualArea:
      return layout_detail::equal_area_direction(width_, x, y, d);
    default:
      return layout_detail::cube_direction(kind_, face_, x, y, d);
  }
}

void Layout::image_point(const Vec3& d, double* x, double* y) const {
  switch (kind_) {
    case LayoutKind::kLatLong:
      layout_detail::latlong_image_point(width_, height_, d, x, y);
      return;
    case LayoutKind::kMirrorBall:
    case LayoutKind::kAngular:
      layout_detail::disc_image_point(is_angular(kind_), width_, d, x, y);
      return;
    case LayoutKind::kEqualArea:
      layout_detail::equal_area_image_point(width_, d, x, y);
      return;
    default:
      layout_detail::cube_image_point(kind_, face_, d, x, y);
      return;
  }
}

namespace {

PixelWeights pixel_weights(const Layout& layout, int face, int i, int j) {
  if (is_disc(layout.kind())) {
    return layout_detail::disc_weights(is_angular(layout.kind()), layout.width(), i, j);
  }
  if (layout.kind() == LayoutKind::kEqualArea) {
    return layout_detail::equal_area_weights(layout.width(), i, j);
  }
  return layout_detail::cube_weights(layout.kind(), face, i, j);
}

bool in_image(const Layout& layout, int i, int j) {
  return i >= 0 && i < layout.width() && j >= 0 && j < layout.height();
}

}  // namespace

double Layout::solid_angle(int i, int j) const {
  if (!in_image(*this, i, j)) return 0.0;
  if (kind_ == LayoutKind::kLatLong) return band_omega_[j];
  return pixel_weights(*this, face_, i, j).omega;
}

double Layout::up_weight(int i, int j) const {
  if (!in_image(*this, i, j)) return 0.0;
  if (kind_ == LayoutKind::kLatLong) return band_up_[j];
  return pixel_weights(*this, face_, i, j).up;
}

double Layout::down_weight(int i, int j) const {
  if (!in_image(*this, i, j)) return 0.0;
  if (kind_ == LayoutKind::kLatLong) return band_down_[j];
  return pixel_weights(*this, face_, i, j).down;
}

void Layout::row_weights(int j, double* omega, double* up, double* down) const {
  if (j < 0 || j >= height_) {
    for (double* out : {omega, up, down}) {
      if (out) std::fill(out, out + width_, 0.0);
    }
    return;
  }
  if (kind_ == LayoutKind::kLatLong) {
    if (omega) std::fill(omega, omega + width_, band_omega_[j]);
    if (up) std::fill(up, up + width_, band_up_[j]);
    if (down) std::fill(down, down + width_, band_down_[j]);
  } else if (is_disc(kind_)) {
    layout_detail::disc_row_weights(is_angular(kind_), width_, j, omega, up, down);
  } else if (kind_ == LayoutKind::kEqualArea) {
    layout_detail::equal_area_row_weights(width_, j, omega, up, down);
  } else {
    layout_detail::cube_row_weights(kind_, face_, j, omega, up, down);
  }
}

bool Layout::valid(int i, int j) const {
  if (!in_image(*this, i, j)) return false;
  if (kind_ == LayoutKind::kLatLong || kind_ == LayoutKind::kEqualArea) return true;
  if (is_disc(kind_)) return layout_detail::disc_pixel_valid(width_, i, j);
  return layout_detail::cube_pixel_valid(kind_, face_, i, j);
}

bool Layout::pixel_direction(int i, int j, Vec3* d) const {
  if (!valid(i, j)) return false;
  if (direction(i + 0.5, j + 0.5, d)) return true;
  // Why 8 × 8: a valid rim pixel has at least one sub-sample inside the disc at this density
  // for every disc size we accept (the rim crosses the pixel).
  constexpr int kSub = 8;
  Vec3 sum(0.0, 0.0, 0.0);
  for (int b = 0; b < kSub; ++b)
    for (int a = 0; a < kSub; ++a) {
      Vec3 s;
      if (direction(i + (a + 0.5) / kSub, j + (b + 0.5) / kSub, &s)) sum += s;
    }
  if (sum.length() == 0.0) return false;
  *d = sum.normalized();
  return true;
}

double Layout::total_solid_angle() const {
  if (kind_ == LayoutKind::kLatLong) {
    double band_sum = 0.0;
    for (double w : band_omega_) band_sum += w;
    return band_sum * width_;
  }
  std::vector<double> omega(static_cast<std::size_t>(width_));
  double sum = 0.0;
  for (int j = 0; j < height_; ++j) {
    row_weights(j, omega.data(), nullptr, nullptr);
    for (double w : omega) sum += w;
  }
  return sum;
}

void default_size(LayoutKind kind, int latlong_width, int* width, int* height) {
  const int half = std::max(1, latlong_width / 2);
  const int face = std::max(1, latlong_width / 4);
  switch (kind) {
    case LayoutKind::kLatLong:
      *width = 2 * half;
      *height = half;
      return;
    case LayoutKind::kMirrorBall:
    case LayoutKind::kAngular:
    case LayoutKind::kEqualArea:
      *width = half;
      *height = half;
      return;
    case LayoutKind::kCubeVCross:
      *width = 3 * face;
      *height = 4 * face;
      return;
    case LayoutKind::kCubeHCross:
      *width = 4 * face;
      *height = 3 * face;
      return;
    case LayoutKind::kCubeStrip:
      *width = face;
      *height = 6 * face;
      return;
  }
}

}  // namespace probe
