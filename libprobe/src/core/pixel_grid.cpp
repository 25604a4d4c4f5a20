// The pixel grid of a layout and its lookup (pixel_grid.h).
#include "core/pixel_grid.h"

#include "core/parallel.h"

namespace probe::resample_detail {

PixelGrid::PixelGrid(const Layout& layout, int workers)
    : layout_(layout),
      width_(layout.width()),
      height_(layout.height()),
      face_(layout.face_size()),
      wraps_(layout.kind() == LayoutKind::kLatLong),
      disc_(layout.kind() == LayoutKind::kMirrorBall || layout.kind() == LayoutKind::kAngular) {
  // Why: a lat-long pixel's solid angle depends on its row only (the exact band
  // (2π/W)(cos θ_top − cos θ_bottom), docs/conventions.md), so one value a row keeps a
  // 16384 × 8192 map's table small.
  if (wraps_) {
    row_.resize(height_);
    for (int j = 0; j < height_; ++j) row_[j] = layout.solid_angle(0, j);
    row_slope_.resize(height_);
    for (int j = 0; j < height_; ++j) row_slope_[j] = slope_from(0, j, 1);
    return;
  }
  pixel_.resize(static_cast<std::size_t>(width_) * height_);
  parallel_for(height_, row_chunk(height_, workers), workers, [&](int j0, int j1) {
    std::vector<double> omega(width_);
    for (int j = j0; j < j1; ++j) {
      layout.row_weights(j, omega.data(), nullptr, nullptr);
      std::copy(omega.begin(), omega.end(), pixel_.begin() + index(0, j));
    }
  });
}

bool Interpolator::at(double x, double y, Rgb* rgb) const {
  int ci, cj;
  grid_.containing(x, y, &ci, &cj);
  const int region = grid_.region(ci, cj);
  const double u = x - 0.5, v = y - 0.5;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
  const double fx = u - i0, fy = v - j0;
  std::array<std::size_t, 4> idx{};
  std::array<double, 4> w{};
  int count = 0;
  double total = 0.0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      if (!grid_.usable(i0 + di, j0 + dj, region, &idx[count])) continue;
      w[count] = (di ? fx : 1.0 - fx) * (dj ? fy : 1.0 - fy);
      total += w[count++];
    }
  if (!(total > 0.0)) {
    if (!(grid_.solid_angle(ci, cj) > 0.0)) return false;
    count = 1;
    w[0] = total = 1.0;
    idx[0] = grid_.index(ci, cj);
  }
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    for (int k = 0; k < count; ++k) sum += w[k] * image_.plane(c)[idx[k]];
    (*rgb)[c] = sum / total;
  }
  return true;
}

}  // namespace probe::resample_detail
