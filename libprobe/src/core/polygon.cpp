// Simple polygons cut along a pixel grid (polygon.h).
#include "core/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace probe::polygon {

using Vec2 = Imath::V2d;

void split(const Polygon& p, int axis, double at, Polygon* below, Polygon* above) {
  below->clear();
  above->clear();
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = p[k];
    const Vec2& b = p[k + 1 < n ? k + 1 : 0];
    const double da = a[axis] - at, db = b[axis] - at;
    if (da <= 0.0) below->push_back(a);
    if (da >= 0.0) above->push_back(a);
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
      const Vec2 c = a + (b - a) * (da / (da - db));
      below->push_back(c);
      above->push_back(c);
    }
  }
}

Piece moments(const Polygon& p, int x, int y) {
  Piece m{x, y, 0.0, Vec2(0.0, 0.0), 0.0, 0.0, 0.0};
  const Vec2 c(x + 0.5, y + 0.5);
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 s = p[k] - c, t = p[k + 1 < n ? k + 1 : 0] - c;
    const double cross = s.x * t.y - t.x * s.y;
    m.area += cross;
    m.first += (s + t) * cross;
    m.xx += (s.x * s.x + s.x * t.x + t.x * t.x) * cross;
    m.yy += (s.y * s.y + s.y * t.y + t.y * t.y) * cross;
    m.xy += (s.x * t.y + 2.0 * s.x * s.y + 2.0 * t.x * t.y + t.x * s.y) * cross;
  }
  m.area /= 2.0;
  m.first /= 6.0;
  m.xx /= 12.0;
  m.yy /= 12.0;
  m.xy /= 24.0;
  return m;
}

void cut(const Polygon& p, CutBuffers* b) {
  b->pieces.clear();
  double x_lo = p[0].x, x_hi = x_lo, y_lo = p[0].y, y_hi = y_lo;
  for (const Vec2& v : p) {
    x_lo = std::min(x_lo, v.x);
    x_hi = std::max(x_hi, v.x);
    y_lo = std::min(y_lo, v.y);
    y_hi = std::max(y_hi, v.y);
  }
  const int x0 = static_cast<int>(std::floor(x_lo)), x1 = static_cast<int>(std::floor(x_hi));
  const int y0 = static_cast<int>(std::floor(y_lo)), y1 = static_cast<int>(std::floor(y_hi));
  if (x0 == x1 && y0 == y1) {  // the common case when downsampling: inside one cell
    b->pieces.push_back(moments(p, x0, y0));
    return;
  }
  // Strips of one column are split off the rest, and cells of one row off each strip.
  int r = 0;
  b->rest[r] = p;
  for (int x = x0; x <= x1; ++x) {
    int st = 0;
    if (x < x1) {
      split(b->rest[r], 0, x + 1.0, &b->strip[st], &b->rest[1 - r]);
      r = 1 - r;
    } else {
      b->strip[st] = b->rest[r];
    }
    for (int y = y0; y <= y1 && b->strip[st].size() >= 3; ++y) {
      if (y < y1) {
        split(b->strip[st], 1, y + 1.0, &b->cell, &b->strip[1 - st]);
        st = 1 - st;
        if (b->cell.size() >= 3) b->pieces.push_back(moments(b->cell, x, y));
      } else {
        b->pieces.push_back(moments(b->strip[st], x, y));
      }
    }
  }
}

double signed_area2(const Polygon& p) {
  double a2 = 0.0;
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) a2 += p[k].x * p[(k + 1) % n].y - p[(k + 1) % n].x * p[k].y;
  return a2;
}

}  // namespace probe::polygon
