// Private to libprobe: a layout's pixels as resample.cpp's grid (exact solid angles, regions,
// lat-long wrapping) and the bilinear lookup that never mixes regions.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/core/math.h"

#include <Imath/ImathVec.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace probe::resample_detail {

using Vec2 = Imath::V2d;
using Rgb = std::array<double, 3>;

// Rows per parallel chunk: small enough to balance the workers, large enough to amortise a
// chunk's setup.
inline int row_chunk(int rows, int workers) { return std::max(1, std::min(32, rows / (4 * workers))); }

// Footprint edges closer to a lat-long's pole (or a disc's rim) than this many times their
// length are followed as curves. Why: a footprint's edges are straight in the input image while
// the true pixel edges curve. Shared edges keep the footprints tiling whatever the bend, but a
// bent footprint measures its output pixel's solid angle, and so that pixel's energy, wrongly.
// Opposite edges bend alike and cancel, except around a layout's singularity, where footprints
// are fans and arcs: there the error is about (length / distance)² / 8, 1.4e-4 at 1/30 (at
// 1/10, a 0.53° sun 4° from a 1024-wide lat-long's zenith lost 0.9 %; now it keeps 2.5e-5).
constexpr double kSingularZoneRatio = 30.0;

// A layout's pixels as a grid: exact solid angles and the region each pixel belongs to.
// Why regions: neighbouring image pixels are neighbouring directions only within one cube face or
// cross cell, so footprints and interpolation never cross a region's edge; a lat-long instead
// wraps around in x.
class PixelGrid {
 public:
  PixelGrid(const Layout& layout, int workers);


  const Layout& layout() const { return layout_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // True when the segment a–b (image points) lies closer to a lat-long's pole or a disc's rim,
  // where the layout's mapping is singular, than kSingularZoneRatio times its length.
  bool near_singularity(const Vec2& a, const Vec2& b) const {
    if (wraps_) {
      // In rows (π/H of arc each): one column spans 2π/W · sin θ = sin θ rows at θ from a pole.
      auto rows = [&](const Vec2& p) { return std::min(p.y, height_ - p.y); };
      const double near = std::min(rows(a), rows(b)), far = std::max(rows(a), rows(b));
      const double across = std::abs(difference(a, b).x) * std::sin(kPi * far / height_);
      const double length = std::max({std::abs(b.y - a.y), across, 1e-9});
      return near < kSingularZoneRatio * length;
    }
    if (!disc_) return false;
    const Vec2 c(0.5 * width_, 0.5 * height_);
    const double rim = 0.5 * width_;
    const double near = rim - std::max((a - c).length(), (b - c).length());
    return near < kSingularZoneRatio * (b - a).length();
  }
  // True for a lat-long's pole lines y = 0 and y = H, each of which is a single direction.
  bool on_pole(const Vec2& p) const {
    constexpr double kEps = 1e-9;  // pixels
    return wraps_ && (p.y <= kEps || p.y >= height_ - kEps);
  }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * width_ + i; }

  // Exact solid angle (sr) of pixel (i, j), inside the image.
  double solid_angle(int i, int j) const { return wraps_ ? row_[j] : pixel_[index(i, j)]; }
  int region(int i, int j) const { return face_ > 0 ? (j / face_) * 8 + i / face_ : 0; }
  // Column i wrapped around for a lat-long, or −1 outside the image.
  int column(int i) const {
    if (i >= 0 && i < width_) return i;
    if (wraps_) return ((i % width_) + width_) % width_;
    return -1;
  }
  // True when pixel (i, j) and its four neighbours are valid pixels of one region and
  // index ± 1, index ± width address those neighbours.
  bool interior(int i, int j) const {
    if (i < 1 || i >= width_ - 1 || j < 1 || j >= height_ - 1) return false;
    if (wraps_) return true;
    if (face_ > 0) return !on_region_edge(i, j) && pixel_[index(i, j)] > 0.0f;
    return pixel_[index(i - 1, j)] > 0.0f && pixel_[index(i + 1, j)] > 0.0f &&
           pixel_[index(i, j - 1)] > 0.0f && pixel_[index(i, j + 1)] > 0.0f;
  }
  // Slopes of the solid angle per image area, (dρ/dx, dρ/dy) in sr/px³, at pixel (i, j), from
  // its neighbours in its region; limited so that ρ stays ≥ 0 across the pixel.
  Vec2 density_slope(int i, int j) const {
    if (wraps_) return Vec2(0.0, row_slope_[j]);
    return Vec2(slope_from(i, j, 0), slope_from(i, j, 1));
  }
  // Pixel (column(i), j) when it is inside the image, in `region` and not masked.
  bool usable(int i, int j, int region, std::size_t* idx) const {
    const int col = column(i);
    if (col < 0 || j < 0 || j >= height_ || this->region(col, j) != region ||
        !(solid_angle(col, j) > 0.0))
      return false;
    *idx = index(col, j);
    return true;
  }
  // The pixel holding image point (x, y); points on or beyond the border go to the nearest one.
  void containing(double x, double y, int* i, int* j) const {
    const int ix = static_cast<int>(std::floor(x));
    *i = wraps_ ? column(ix) : std::clamp(ix, 0, width_ - 1);
    *j = std::clamp(static_cast<int>(std::floor(y)), 0, height_ - 1);
  }
  // b − a in image pixels, the short way round a lat-long.
  Vec2 difference(const Vec2& a, const Vec2& b) const {
    Vec2 d = b - a;
    if (wraps_) {
      if (d.x > 0.5 * width_) d.x -= width_;
      if (d.x < -0.5 * width_) d.x += width_;
    }
    return d;
  }
  // True when pixel (i, j) touches a region's edge (cube layouts only): its corners are then
  // computed just inside it, because a corner on the edge may belong to another face.
  bool on_region_edge(int i, int j) const {
    return face_ > 0 && (i % face_ == 0 || (i + 1) % face_ == 0 || j % face_ == 0 ||
                         (j + 1) % face_ == 0);
  }

 private:
  double slope_from(int i, int j, int axis) const {
    const int di = axis == 0 ? 1 : 0, dj = axis == 1 ? 1 : 0, region = this->region(i, j);
    std::size_t idx;
    const bool lo = usable(i - di, j - dj, region, &idx);
    const bool hi = usable(i + di, j + dj, region, &idx);
    const double rho = solid_angle(i, j);
    auto at = [&](int k) { return solid_angle(column(i + k * di), j + k * dj); };
    double g = 0.0;
    if (lo && hi) {
      g = 0.5 * (at(1) - at(-1));
    } else if (hi) {
      g = at(1) - rho;
    } else if (lo) {
      g = rho - at(-1);
    }
    return std::clamp(g, -2.0 * rho, 2.0 * rho);
  }

  const Layout& layout_;
  int width_;
  int height_;
  int face_;
  bool wraps_;
  bool disc_;  // mirror ball or angular map: the disc inscribed in the image
  std::vector<double> row_;        // lat-long: solid angle of each row's pixels
  std::vector<double> row_slope_;  // lat-long: dρ/dy of each row
  std::vector<float> pixel_;  // other layouts: solid angle of each pixel
};

// Bilinear lookup of an image in its layout, never mixing regions or using masked pixels.
// Why only for slivers: a footprint is cut by the output domain (a disc's rim) only in its
// quarters; a pixel whose part of the domain is thinner than those finds no input through them.
class Interpolator {
 public:
  Interpolator(const Image& image, const PixelGrid& grid) : image_(image), grid_(grid) {}

  // Radiance at image point (x, y); false when no usable pixel is near.
  bool at(double x, double y, Rgb* rgb) const;


 private:
  const Image& image_;
  const PixelGrid& grid_;
};

}  // namespace probe::resample_detail
