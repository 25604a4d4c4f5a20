// sphere_neighbours (layout.h): pixel adjacency on the sphere, across every layout's seams.
#include "probe/core/layout.h"

#include <algorithm>
#include <cmath>

namespace probe {

namespace {

constexpr int kOffsets[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};

void latlong_neighbours(int w, int h, int i, int j, std::vector<std::int64_t>* out) {
  for (const auto& o : kOffsets) {
    int ni = i + o[0], nj = j + o[1];
    // Across a pole the neighbour is the same row, half way round.
    if (nj < 0) {
      nj = -nj - 1;
      ni += w / 2;
    } else if (nj >= h) {
      nj = 2 * h - 1 - nj;
      ni += w / 2;
    }
    ni = ((ni % w) + w) % w;
    if (ni == i && nj == j) continue;
    out->push_back(static_cast<std::int64_t>(nj) * w + ni);
  }
}

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b));
}

}  // namespace

void sphere_neighbours(const Layout& layout, int i, int j, std::vector<std::int64_t>* out) {
  const int w = layout.width(), h = layout.height();
  if (layout.kind() == LayoutKind::kLatLong) {
    latlong_neighbours(w, h, i, j, out);
    return;
  }
  Vec3 dp;
  if (!layout.pixel_direction(i, j, &dp)) return;
  const double cx = i + 0.5, cy = j + 0.5;
  // Why the half-step probe: it stays inside pixel (i, j), so it measures the local angular step
  // in that direction even where the image neighbour is on another face or outside the layout;
  // doubling it extrapolates one pixel across the seam.
  for (const auto& o : kOffsets) {
    Vec3 back;
    const bool have_back = layout.direction(cx - 0.5 * o[0], cy - 0.5 * o[1], &back);
    const double step = have_back ? 2.0 * angle_between(dp, back)
                                  : std::sqrt(layout.solid_angle(i, j)) * std::hypot(o[0], o[1]);
    const double limit = 2.5 * step + 1e-12;
    const int ni = i + o[0], nj = j + o[1];
    Vec3 dq;
    if (ni >= 0 && nj >= 0 && ni < w && nj < h && layout.pixel_direction(ni, nj, &dq) &&
        angle_between(dp, dq) <= limit) {
      out->push_back(static_cast<std::int64_t>(nj) * w + ni);
      continue;
    }
    if (!have_back) continue;
    const Vec3 across = (dp + (dp - back) * 2.0).normalized();
    double x = 0.0, y = 0.0;
    layout.image_point(across, &x, &y);
    const int ai = std::clamp(static_cast<int>(x), 0, w - 1), aj = std::clamp(static_cast<int>(y), 0, h - 1);
    if ((ai == i && aj == j) || !layout.pixel_direction(ai, aj, &dq) || angle_between(dp, dq) > limit) continue;
    out->push_back(static_cast<std::int64_t>(aj) * w + ai);
  }
}


}  // namespace probe
