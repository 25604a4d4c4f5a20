// Energy-conserving resampling between layouts (resample.h).
//
// Main path, area-weighted (conservative) remapping: every output pixel's footprint in the input
// image, the quadrilateral of its mapped corners, is cut along the input pixel grid, and the
// output value is the solid-angle-weighted mean of the input pixels under it. Footprints of
// neighbouring output pixels share corners, so they tile the input exactly: each input pixel's
// solid angle is handed out once, which keeps the ∫L dΩ of every region (a sun smaller than an
// output pixel included) to within the output pixel size, and an identity is a copy.
// Footprints that straddle a cube face, a lat-long pole or a disc's rim are split recursively.
//
// Strong upsampling (output pixels ≤ ¼ of the input's): mean of k×k bilinear lookups per output
// pixel, because the area-weighted mean of a coarse input would show its pixels as blocks.
//
// Both paths end with a per-channel global renormalisation, so Σ L·Ω is conserved to rounding.
#include "probe/resample.h"

#include "probe/error.h"

#include <Imath/ImathVec.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
#include <cstdio>
#include <cstdlib>

namespace probe {
namespace {

using Vec2 = Imath::V2d;
using Rgb = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
// Footprints wider than this many input pixels are checked for bending. Why: a footprint's
// edges are straight in the input image while the true pixel edges curve. Tiling, and so each
// input pixel's share, holds whatever the bend, but a bent footprint measures the output pixel's
// solid angle wrongly, and the output pixel's energy with it. Narrow footprints bend negligibly
// except next to poles and rims, where they are wide.
constexpr double kMaxFootprintPx = 4.0;
// A wide footprint is split while the solid angle its pieces add up to differs from that of its
// spherical quadrilateral by more than this (relative).
constexpr double kMaxWideError = 1e-3;
// Depth of footprint splitting (seams, rims, bends), after which a footprint is cut as it is, or
// goes whole to the input pixel at its centre if it straddles a seam: 2⁻⁶ of an output pixel is
// far below any visible error, and the splitting only follows the parts that need it.
constexpr int kMaxSplitDepth = 6;
// The bilinear path runs when the output has at least this many times the input's pixels.
constexpr double kUpsamplingRatio = 4.0;
// Bilinear lookups per input pixel width. Why: the sum of a tent sampled on a grid of spacing h
// deviates from its integral by about 2·(h/π)² (Poisson summation): below 1 % at h = ⅓.
constexpr double kLookupsPerInputPixel = 3.0;
constexpr int kMaxLookupsPerSide = 64;  // bounds the work per output pixel

int worker_count(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

// Runs body(begin, end) over [0, count) in chunks on `workers` threads; chunk c goes to worker
// c % workers. Rethrows the first exception of any worker.
template <class Body>
void parallel_chunks(int count, int chunk, int workers, Body body) {
  const int chunks = (count + chunk - 1) / chunk;
  workers = std::max(1, std::min(workers, chunks));
  auto run = [&](int w) {
    for (int c = w; c < chunks; c += workers) body(c * chunk, std::min(count, (c + 1) * chunk));
  };
  if (workers == 1) {
    run(0);
    return;
  }
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::mutex error_mutex;
  for (int w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      try {
        run(w);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// Rows per chunk: small enough to balance the workers, large enough to amortise a chunk's setup.
int row_chunk(int rows, int workers) { return std::max(1, std::min(32, rows / (4 * workers))); }

// m · d, with m[row][column] acting on column vectors.
Vec3 apply(const Mat3& m, const Vec3& d) {
  return Vec3(m[0][0] * d.x + m[0][1] * d.y + m[0][2] * d.z,
              m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z,
              m[2][0] * d.x + m[2][1] * d.y + m[2][2] * d.z);
}

// a · b for matrices acting on column vectors.
Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
  return m;
}

// A layout's pixels as a grid: exact solid angles and the region each pixel belongs to.
// Why regions: neighbouring image pixels are neighbouring directions only within one cube face or
// cross cell, so footprints and interpolation never cross a region's edge; a lat-long instead
// wraps around in x.
class PixelGrid {
 public:
  PixelGrid(const Layout& layout, int workers)
      : layout_(layout),
        width_(layout.width()),
        height_(layout.height()),
        face_(layout.face_size()),
        wraps_(layout.kind() == LayoutKind::kLatLong) {
    // Why: a lat-long pixel's solid angle depends on its row only (DESIGN §3), so one value a
    // row keeps a 16384 × 8192 map's table small.
    if (wraps_) {
      row_.resize(height_);
      for (int j = 0; j < height_; ++j) row_[j] = layout.solid_angle(0, j);
      row_slope_.resize(height_);
      for (int j = 0; j < height_; ++j) row_slope_[j] = slope_from(0, j, 1);
      valid_pixels_ = static_cast<std::size_t>(width_) * height_;
      return;
    }
    pixel_.resize(static_cast<std::size_t>(width_) * height_);
    parallel_chunks(height_, row_chunk(height_, workers), workers, [&](int j0, int j1) {
      std::vector<double> omega(width_);
      for (int j = j0; j < j1; ++j) {
        layout.row_weights(j, omega.data(), nullptr, nullptr);
        std::copy(omega.begin(), omega.end(), pixel_.begin() + index(0, j));
      }
    });
    valid_pixels_ = std::count_if(pixel_.begin(), pixel_.end(), [](float o) { return o > 0.0f; });
  }

  const Layout& layout() const { return layout_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t valid_pixels() const { return valid_pixels_; }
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
  std::vector<double> row_;        // lat-long: solid angle of each row's pixels
  std::vector<double> row_slope_;  // lat-long: dρ/dy of each row
  std::vector<float> pixel_;  // other layouts: solid angle of each pixel
  std::size_t valid_pixels_ = 0;
};

// ---- polygons in an image, cut along its pixel grid ----

// A small polygon: a quadrilateral cut by at most four grid lines. Why 24 vertices: a line meets
// a (possibly concave) quadrilateral's boundary at most 4 times, so each cut adds at most 4.
struct Polygon {
  int size = 0;
  std::array<Vec2, 24> v;
  void add(const Vec2& p) { v[size++] = p; }
};

// Splits p by the grid line x = at (axis 0) or y = at (axis 1) into its parts on each side
// (Sutherland–Hodgman; the parts' signed areas are right for any simple polygon).
void split(const Polygon& p, int axis, double at, Polygon* below, Polygon* above) {
  below->size = above->size = 0;
  for (int k = 0; k < p.size; ++k) {
    const Vec2& a = p.v[k];
    const Vec2& b = p.v[k + 1 < p.size ? k + 1 : 0];
    const double da = a[axis] - at, db = b[axis] - at;
    if (da <= 0.0) below->add(a);
    if (da >= 0.0) above->add(a);
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
      const Vec2 c = a + (b - a) * (da / (da - db));
      below->add(c);
      above->add(c);
    }
  }
}

// The part of a polygon in pixel cell (x, y) of the unbounded grid, with its moments about the
// cell's centre (X, Y = x − x_c, y − y_c; signed like the polygon's orientation): area ∫dA (px²),
// first ∫X, ∫Y and second ∫X², ∫XY, ∫Y².
struct Piece {
  int x, y;
  double area;
  Vec2 first;
  double xx, xy, yy;
};

// Why: Green's theorem on each edge (the shoelace formula and its first- and second-moment
// analogues), exact for polygons.
Piece moments(const Polygon& p, int x, int y) {
  Piece m{x, y, 0.0, Vec2(0.0, 0.0), 0.0, 0.0, 0.0};
  const Vec2 c(x + 0.5, y + 0.5);
  for (int k = 0; k < p.size; ++k) {
    const Vec2 s = p.v[k] - c, t = p.v[k + 1 < p.size ? k + 1 : 0] - c;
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

// Cuts polygon p (a quadrilateral) into its pieces, one a cell it covers.
void cut(const Polygon& p, std::vector<Piece>* pieces) {
  pieces->clear();
  double x_lo = p.v[0].x, x_hi = x_lo, y_lo = p.v[0].y, y_hi = y_lo;
  for (int k = 1; k < p.size; ++k) {
    x_lo = std::min(x_lo, p.v[k].x);
    x_hi = std::max(x_hi, p.v[k].x);
    y_lo = std::min(y_lo, p.v[k].y);
    y_hi = std::max(y_hi, p.v[k].y);
  }
  const int x0 = static_cast<int>(std::floor(x_lo)), x1 = static_cast<int>(std::floor(x_hi));
  const int y0 = static_cast<int>(std::floor(y_lo)), y1 = static_cast<int>(std::floor(y_hi));
  if (x0 == x1 && y0 == y1) {  // the common case when downsampling: inside one cell
    pieces->push_back(moments(p, x0, y0));
    return;
  }
  // Strips of one column are split off the rest, and cells of one row off each strip.
  std::array<Polygon, 2> rest_buf, strip_buf;
  Polygon cell;
  Polygon* rest = &rest_buf[0];
  *rest = p;
  for (int x = x0; x <= x1; ++x) {
    Polygon* strip = &strip_buf[0];
    if (x < x1) {
      split(*rest, 0, x + 1.0, strip, &rest_buf[rest == &rest_buf[0] ? 1 : 0]);
      rest = &rest_buf[rest == &rest_buf[0] ? 1 : 0];
    } else {
      strip = rest;
    }
    for (int y = y0; y <= y1 && strip->size >= 3; ++y) {
      if (y < y1) {
        Polygon* other = strip == &strip_buf[0] ? &strip_buf[1] : &strip_buf[0];
        split(*strip, 1, y + 1.0, &cell, other);
        strip = other;
        if (cell.size >= 3) pieces->push_back(moments(cell, x, y));
      } else {
        pieces->push_back(moments(*strip, x, y));
      }
    }
  }
}

// Twice the signed area of a polygon.
double signed_area2(const Polygon& p) {
  double a2 = 0.0;
  for (int k = 0; k < p.size; ++k) {
    const Vec2& s = p.v[k];
    const Vec2& t = p.v[k + 1 < p.size ? k + 1 : 0];
    a2 += s.x * t.y - t.x * s.y;
  }
  return a2;
}

// ---- area-weighted remapping ----

// A point of the output image and where it lands in the input image.
struct Node {
  Vec2 out;         // output image point (pixels)
  Vec3 dir;         // output direction (unit)
  Vec2 in;          // input image point (pixels)
  int region = -1;  // input region of the pixel holding `in`
  bool ok = false;  // false outside the output layout's domain
};

// Output pixels as area-weighted means of the input pixels under their footprints.
class AreaGather {
 public:
  AreaGather(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
             const Mat3& rotation)
      : in_(in), in_grid_(in_grid), out_grid_(out_grid), rotation_(rotation) {}

  struct Scratch {
    std::vector<Node> top, bottom;  // corners of the current output row
    std::vector<Piece> pieces;
  };

  // Output rows [j0, j1): L where the footprint reached input pixels, untouched elsewhere.
  // Returns the pixels it could not fill, as (i, j) pairs.
  void rows(int j0, int j1, Image* out, Scratch* s, std::vector<std::array<int, 2>>* missed) const {
    const int w = out_grid_.width();
    s->top.resize(w + 1);
    s->bottom.resize(w + 1);
    corner_row(j0, &s->top);
    for (int j = j0; j < j1; ++j) {
      corner_row(j + 1, &s->bottom);
      for (int i = 0; i < w; ++i) {
        if (!(out_grid_.solid_angle(i, j) > 0.0)) continue;
        Rgb l;
        if (pixel(i, j, s, &l)) {
          for (int c = 0; c < 3; ++c) out->at(c, i, j) = static_cast<float>(l[c]);
        } else {
          missed->push_back({i, j});
        }
      }
      std::swap(s->top, s->bottom);
    }
  }

 private:
  // Σ w·L and Σ w over the pieces of one output pixel (w in sr).
  struct Sum {
    Rgb wl{0.0, 0.0, 0.0};
    double w = 0.0;
  };

  Node node(const Vec2& out) const {
    Node n;
    n.out = out;
    if (!out_grid_.layout().direction(out.x, out.y, &n.dir)) return n;
    n.dir.normalize();
    in_grid_.layout().image_point(apply(rotation_, n.dir), &n.in.x, &n.in.y);
    int i, j;
    in_grid_.containing(n.in.x, n.in.y, &i, &j);
    n.region = in_grid_.region(i, j);
    n.ok = true;
    return n;
  }

  void corner_row(int y, std::vector<Node>* row) const {
    for (int x = 0; x <= out_grid_.width(); ++x) (*row)[x] = node(Vec2(x, y));
  }

  bool pixel(int i, int j, Scratch* s, Rgb* l) const {
    std::array<Node, 4> q{s->top[i], s->top[i + 1], s->bottom[i + 1], s->bottom[i]};
    if (out_grid_.on_region_edge(i, j)) {
      constexpr double kInside = 1e-6;  // pixels
      q = {node(Vec2(i + kInside, j + kInside)), node(Vec2(i + 1 - kInside, j + kInside)),
           node(Vec2(i + 1 - kInside, j + 1 - kInside)), node(Vec2(i + kInside, j + 1 - kInside))};
    }
    Sum sum;
    footprint(q, out_grid_.solid_angle(i, j), 0, s, &sum);
    if (!(sum.w > 0.0)) return false;
    for (int c = 0; c < 3; ++c) (*l)[c] = sum.wl[c] / sum.w;
    return true;
  }

  // Adds the input under the output quadrilateral q (corners in order around it) of solid angle
  // omega (sr) to *sum, splitting q into four when its image is not one polygon within one input
  // region, or is a wide one that bends.
  void footprint(const std::array<Node, 4>& q, double omega, int depth, Scratch* s,
                 Sum* sum) const {
    Polygon poly;
    bool wide = false;
    if (flatten(q, &poly, &wide)) {
      Sum part;
      if (add_pieces(poly, q[0].region, s, &part) &&
          (!wide || depth >= kMaxSplitDepth ||
           std::abs(part.w / spherical_area(q) - 1.0) <= kMaxWideError)) {
        for (int c = 0; c < 3; ++c) sum->wl[c] += part.wl[c];
        sum->w += part.w;
        return;
      }
    }
    const Node centre = node(0.25 * (q[0].out + q[1].out + q[2].out + q[3].out));
    // Wholly beyond a disc's rim: the partial pixel's domain is in its other quarters.
    if (!centre.ok && std::none_of(q.begin(), q.end(), [](const Node& n) { return n.ok; })) return;
    if (depth >= kMaxSplitDepth) {
      add_point(centre, omega, sum);
      return;
    }
    auto mid = [&](int a, int b) { return node(0.5 * (q[a].out + q[b].out)); };
    const Node m01 = mid(0, 1), m12 = mid(1, 2), m23 = mid(2, 3), m30 = mid(3, 0);
    const double quarter = 0.25 * omega;
    footprint({q[0], m01, centre, m30}, quarter, depth + 1, s, sum);
    footprint({m01, q[1], m12, centre}, quarter, depth + 1, s, sum);
    footprint({centre, m12, q[2], m23}, quarter, depth + 1, s, sum);
    footprint({m30, centre, m23, q[3]}, quarter, depth + 1, s, sum);
  }

  // Solid angle (sr) of the spherical quadrilateral with q's corner directions.
  // Why: Van Oosterom & Strackee's formula for each of its two triangles,
  // tan(Ω/2) = |a·(b×c)| / (1 + a·b + b·c + c·a).
  static double spherical_area(const std::array<Node, 4>& q) {
    auto triangle = [](const Vec3& a, const Vec3& b, const Vec3& c) {
      return 2.0 * std::atan2(std::abs(a.dot(b.cross(c))), 1.0 + a.dot(b) + b.dot(c) + c.dot(a));
    };
    return triangle(q[0].dir, q[1].dir, q[2].dir) + triangle(q[0].dir, q[2].dir, q[3].dir);
  }

  // q's image in the input as one polygon, when all its corners are in the domain and in one
  // input region; *wide when it is more than kMaxFootprintPx across. Lat-long seams are unwrapped,
  // and a corner on a lat-long pole becomes the stretch of the pole line between its neighbours'
  // azimuths. Why: a pole is one direction but a whole image line, and the edges into it are
  // meridians, which are vertical lines in the image.
  bool flatten(const std::array<Node, 4>& q, Polygon* poly, bool* wide) const {
    poly->size = 0;
    int ref = 0;  // unwrap around a corner whose azimuth means something
    for (int k = 0; k < 4; ++k) {
      if (!q[k].ok || q[k].region != q[0].region) return false;
      if (in_grid_.on_pole(q[ref].in) && !in_grid_.on_pole(q[k].in)) ref = k;
    }
    std::array<Vec2, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = q[ref].in + in_grid_.difference(q[ref].in, q[k].in);
    for (int k = 0; k < 4; ++k) {
      if (!in_grid_.on_pole(p[k])) {
        poly->add(p[k]);
        continue;
      }
      const Vec2& prev = p[(k + 3) % 4];
      const Vec2& next = p[(k + 1) % 4];
      poly->add(Vec2(in_grid_.on_pole(prev) ? p[k].x : prev.x, p[k].y));
      poly->add(Vec2(in_grid_.on_pole(next) ? p[k].x : next.x, p[k].y));
    }
    double x_lo = poly->v[0].x, x_hi = x_lo, y_lo = poly->v[0].y, y_hi = y_lo;
    for (int k = 1; k < poly->size; ++k) {
      x_lo = std::min(x_lo, poly->v[k].x);
      x_hi = std::max(x_hi, poly->v[k].x);
      y_lo = std::min(y_lo, poly->v[k].y);
      y_hi = std::max(y_hi, poly->v[k].y);
    }
    *wide = std::max(x_hi - x_lo, y_hi - y_lo) > kMaxFootprintPx;
    return true;
  }

  // Adds the input pixels under poly (in `region`); false when it covers none.
  bool add_pieces(const Polygon& poly, int region, Scratch* s, Sum* sum) const {
    cut(poly, &s->pieces);
    const double sign = signed_area2(poly) < 0.0 ? -1.0 : 1.0;
    Sum part;
    std::size_t idx;
    for (const Piece& p : s->pieces) {
      // Pieces on a grid line (aligned footprints) have no area.
      if (!(sign * p.area > 1e-12) || !in_grid_.usable(p.x, p.y, region, &idx)) continue;
      add_piece(p, sign, idx, region, &part);
    }
    if (!(part.w > 0.0)) return false;
    for (int c = 0; c < 3; ++c) sum->wl[c] += part.wl[c];
    sum->w += part.w;
    return true;
  }

  // Adds ∫ρ dA and ∫ρ L dA over piece p of input pixel idx.
  // Why the density ρ (the input's solid angle per image area): modelled as linear within each
  // input pixel, ρ = ρ₀ + s·X with slopes s from its neighbours, it integrates to the pixel's
  // exact Ω, so tiling footprints hand out every input pixel's Ω exactly once, and its variation
  // inside a pixel (large in a lat-long's pole rows) does not skew the split between the output
  // pixels that share it.
  // Why the radiance slopes: a constant per pixel makes the mean over a footprint only
  // first-order accurate (up to half a pixel times the gradient off on smooth skies). L + g·(X −
  // X_ρ), with the minmod slope g (the smaller one-sided difference, 0 at an extremum or a
  // region's edge) and X_ρ the pixel's ρ-weighted centroid, is second-order, creates no new
  // extrema (a one-pixel sun stays one pixel, nothing turns negative), and integrates to Ω·L
  // over the pixel: it moves no energy.
  void add_piece(const Piece& p, double sign, std::size_t idx, int region, Sum* part) const {
    const int i = in_grid_.column(p.x), j = p.y;
    const double rho = in_grid_.solid_angle(i, j);
    const Vec2 s = in_grid_.density_slope(i, j);
    const double w = sign * (rho * p.area + s.x * p.first.x + s.y * p.first.y);
    if (!(w > 0.0)) return;
    // ∫ρX dA and ∫ρY dA over the piece, and the pixel's ρ-weighted centroid (∫X² = 1/12).
    const Vec2 rho_first(sign * (rho * p.first.x + s.x * p.xx + s.y * p.xy),
                         sign * (rho * p.first.y + s.x * p.xy + s.y * p.yy));
    const Vec2 centroid = s / (12.0 * rho);
    const Vec2 moment = rho_first - centroid * w;
    const std::array<Vec2, 3> g = radiance_slopes(idx, i, j, region);
    for (int c = 0; c < 3; ++c)
      part->wl[c] += w * in_.plane(c)[idx] + g[c].x * moment.x + g[c].y * moment.y;
    part->w += w;
  }

  // Minmod slopes (per pixel) of each channel at input pixel (i, j), index idx.
  std::array<Vec2, 3> radiance_slopes(std::size_t idx, int i, int j, int region) const {
    std::array<Vec2, 3> g{Vec2(0.0, 0.0), Vec2(0.0, 0.0), Vec2(0.0, 0.0)};
    const bool interior = in_grid_.interior(i, j);
    for (int axis = 0; axis < 2; ++axis) {
      const int di = axis == 0 ? 1 : 0, dj = axis == 1 ? 1 : 0;
      const std::size_t step = axis == 0 ? 1 : in_grid_.width();
      std::size_t lo = idx - step, hi = idx + step;
      if (!interior && (!in_grid_.usable(i - di, j - dj, region, &lo) ||
                        !in_grid_.usable(i + di, j + dj, region, &hi)))
        continue;
      for (int c = 0; c < 3; ++c) {
        const float* plane = in_.plane(c);
        const double down = plane[idx] - plane[lo], up = plane[hi] - plane[idx];
        if (down * up > 0.0) g[c][axis] = std::abs(down) < std::abs(up) ? down : up;
      }
    }
    return g;
  }

  // The last resort for a tiny piece of footprint: all of it to the input pixel at its centre.
  void add_point(const Node& n, double omega, Sum* sum) const {
    if (!n.ok) return;
    int i, j;
    in_grid_.containing(n.in.x, n.in.y, &i, &j);
    if (!(in_grid_.solid_angle(i, j) > 0.0)) return;
    const std::size_t idx = in_grid_.index(i, j);
    for (int c = 0; c < 3; ++c) sum->wl[c] += omega * in_.plane(c)[idx];
    sum->w += omega;
  }

  const Image& in_;
  const PixelGrid& in_grid_;
  const PixelGrid& out_grid_;
  Mat3 rotation_;
};

// ---- bilinear gathering ----

// The step between grid neighbours along one axis at `cur`, from whichever neighbours are usable:
// central difference when both are, one-sided when one is; false when neither is.
bool grid_step(const Vec3* prev, const Vec3& cur, const Vec3* next, Vec3* step) {
  if (prev && next) {
    *step = (*next - *prev) * 0.5;
  } else if (next) {
    *step = *next - cur;
  } else if (prev) {
    *step = cur - *prev;
  } else {
    return false;
  }
  return true;
}

// The k×k sub-cells of one pixel: centre directions and their shares of its solid angle.
struct Subcells {
  std::vector<Vec3> dir;      // b·k + a for sub-cell (a, b), a along x
  std::vector<char> ok;       // centre inside the layout's domain
  std::vector<double> share;  // sums to 1 over the valid sub-cells
};

// Fills *s for pixel (i, j) of `layout`; false when no sub-cell centre lies in the domain.
// Why the shares: the solid angle per image area varies across a pixel (by large factors in a
// lat-long's pole rows), so each sub-cell gets the local Jacobian |∂d/∂x × ∂d/∂y|, estimated
// from differences between neighbouring sub-cell centres.
bool subdivide(const Layout& layout, int i, int j, int k, Subcells* s) {
  const int cells = k * k;
  s->dir.resize(cells);
  s->ok.assign(cells, 0);
  s->share.assign(cells, 0.0);
  int valid = 0;
  for (int b = 0; b < k; ++b)
    for (int a = 0; a < k; ++a) {
      const int c = b * k + a;
      s->ok[c] = layout.direction(i + (a + 0.5) / k, j + (b + 0.5) / k, &s->dir[c]);
      valid += s->ok[c];
    }
  if (valid == 0) return false;
  auto at = [&](int a, int b) -> const Vec3* {
    if (a < 0 || a >= k || b < 0 || b >= k || !s->ok[b * k + a]) return nullptr;
    return &s->dir[b * k + a];
  };
  double known_sum = 0.0;
  int known = 0;
  for (int b = 0; b < k; ++b)
    for (int a = 0; a < k; ++a) {
      const int c = b * k + a;
      Vec3 dx, dy;
      if (!s->ok[c] || !grid_step(at(a - 1, b), s->dir[c], at(a + 1, b), &dx) ||
          !grid_step(at(a, b - 1), s->dir[c], at(a, b + 1), &dy))
        continue;
      s->share[c] = dx.cross(dy).length();
      known_sum += s->share[c];
      ++known;
    }
  // A lone sub-cell (k = 1, or isolated at a rim) gets the mean of the others.
  const double fill = known > 0 && known_sum > 0.0 ? known_sum / known : 1.0;
  double total = 0.0;
  for (int c = 0; c < cells; ++c) {
    if (!s->ok[c]) continue;
    if (!(s->share[c] > 0.0)) s->share[c] = fill;
    total += s->share[c];
  }
  for (double& w : s->share) w /= total;
  return true;
}

// Bilinear lookups of an image in its layout, never mixing regions or using masked pixels.
class Interpolator {
 public:
  Interpolator(const Image& image, const PixelGrid& grid) : image_(image), grid_(grid) {}

  // Radiance at image point (x, y); false when no usable pixel is near.
  bool at(double x, double y, Rgb* rgb) const {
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

 private:
  const Image& image_;
  const PixelGrid& grid_;
};

// Output pixels as the mean of k×k bilinear lookups of the input, one at the direction each
// sub-cell's centre sees, weighted by the sub-cells' solid angles.
class BilinearGather {
 public:
  BilinearGather(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
                 const Mat3& rotation)
      : in_grid_(in_grid), out_grid_(out_grid), rotation_(rotation), lookup_(in, in_grid) {}

  // Mean radiance over output pixel (i, j); false when no sub-cell finds input.
  bool pixel(int i, int j, Subcells* scratch, Rgb* rgb) const {
    // A partial pixel (a disc's rim) may need finer sub-cells to find its domain.
    for (int k = lookups_per_side(i, j);; k = std::min(kMaxLookupsPerSide, 4 * k)) {
      if (average(i, j, k, scratch, rgb)) return true;
      if (k >= kMaxLookupsPerSide) return false;
    }
  }

 private:
  // k follows the local size ratio so that lookups are 1/kLookupsPerInputPixel input pixels apart.
  int lookups_per_side(int i, int j) const {
    Vec3 d;
    if (!out_grid_.layout().direction(i + 0.5, j + 0.5, &d)) return 16;
    double x, y;
    in_grid_.layout().image_point(apply(rotation_, d), &x, &y);
    int ii, jj;
    in_grid_.containing(x, y, &ii, &jj);
    const double in_omega = in_grid_.solid_angle(ii, jj);
    const double ratio = in_omega > 0.0 ? out_grid_.solid_angle(i, j) / in_omega : 1.0;
    const int k = static_cast<int>(std::ceil(kLookupsPerInputPixel * std::sqrt(ratio)));
    return std::clamp(k, 1, kMaxLookupsPerSide);
  }

  bool average(int i, int j, int k, Subcells* s, Rgb* rgb) const {
    if (!subdivide(out_grid_.layout(), i, j, k, s)) return false;
    Rgb sum{0.0, 0.0, 0.0};
    double weight = 0.0;
    for (int c = 0; c < k * k; ++c) {
      if (!s->ok[c]) continue;
      double x, y;
      in_grid_.layout().image_point(apply(rotation_, s->dir[c]), &x, &y);
      Rgb l;
      if (!lookup_.at(x, y, &l)) continue;
      for (int ch = 0; ch < 3; ++ch) sum[ch] += s->share[c] * l[ch];
      weight += s->share[c];
    }
    if (!(weight > 0.0)) return false;
    for (int ch = 0; ch < 3; ++ch) (*rgb)[ch] = sum[ch] / weight;
    return true;
  }

  const PixelGrid& in_grid_;
  const PixelGrid& out_grid_;
  Mat3 rotation_;
  Interpolator lookup_;
};

// ---- drivers ----

void area_gather(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
                 const Mat3& rotation, int workers, Image* out) {
  const AreaGather gather(in, in_grid, out_grid, rotation);
  const BilinearGather fill(in, in_grid, out_grid, rotation);
  const int h = out_grid.height();
  parallel_chunks(h, row_chunk(h, workers), workers, [&](int j0, int j1) {
    AreaGather::Scratch scratch;
    std::vector<std::array<int, 2>> missed;
    gather.rows(j0, j1, out, &scratch, &missed);
    // Pixels whose footprint found no input pixel (slivers at a disc's rim): a lookup.
    Subcells cells;
    for (const auto& [i, j] : missed) {
      Rgb l;
      if (!fill.pixel(i, j, &cells, &l)) continue;
      for (int c = 0; c < 3; ++c) out->at(c, i, j) = static_cast<float>(l[c]);
    }
  });
}

void bilinear_gather(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
                     const Mat3& rotation, int workers, Image* out) {
  const BilinearGather gather(in, in_grid, out_grid, rotation);
  const int h = out_grid.height();
  parallel_chunks(h, row_chunk(h, workers), workers, [&](int j0, int j1) {
    Subcells cells;
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < out_grid.width(); ++i) {
        Rgb l;
        if (!(out_grid.solid_angle(i, j) > 0.0) || !gather.pixel(i, j, &cells, &l)) continue;
        for (int c = 0; c < 3; ++c) out->at(c, i, j) = static_cast<float>(l[c]);
      }
  });
}

// Σ L·Ω of each channel (L·sr). Why fixed chunks summed in order: the renormalisation factor,
// and so the output, is then bit-identical for every thread count.
Rgb energy(const Image& image, const PixelGrid& grid, int workers) {
  const int h = grid.height(), chunk = 16;
  std::vector<Rgb> part((h + chunk - 1) / chunk, Rgb{0.0, 0.0, 0.0});
  parallel_chunks(h, chunk, workers, [&](int j0, int j1) {
    Rgb& sum = part[j0 / chunk];
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < grid.width(); ++i) {
        const double o = grid.solid_angle(i, j);
        for (int c = 0; c < 3; ++c) sum[c] += o * image.plane(c)[grid.index(i, j)];
      }
  });
  Rgb total{0.0, 0.0, 0.0};
  for (const Rgb& p : part)
    for (int c = 0; c < 3; ++c) total[c] += p[c];
  return total;
}

// Scales each channel of out so that its energy matches `target`.
// Why: footprints with straight edges conserve the total only to about 1e-6 (2e-4 from a mirror
// ball's rim, where the mapping is singular); one factor per channel makes Σ L·Ω exact without
// moving energy between regions.
void renormalise(Image* out, const PixelGrid& grid, const Rgb& target, int workers) {
  const Rgb have = energy(*out, grid, workers);
  for (int c = 0; c < 3; ++c) {
    if (!(have[c] > 0.0) || !(target[c] > 0.0)) continue;
    const float scale = static_cast<float>(target[c] / have[c]);
    float* p = out->plane(c);
    for (std::size_t k = 0; k < out->pixel_count(); ++k) p[k] *= scale;
  }
}

Mat3 rotation_about(const Vec3& axis, double deg) {
  // Why: Rodrigues' formula, right-handed about the unit axis, as a matrix on column vectors.
  const double a = deg * kPi / 180.0, c = std::cos(a), s = std::sin(a), t = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  return Mat3(t * x * x + c, t * x * y - s * z, t * x * z + s * y,
              t * x * y + s * z, t * y * y + c, t * y * z - s * x,
              t * x * z - s * y, t * y * z + s * x, t * z * z + c);
}

}  // namespace

Image resample(const Image& in, const Layout& in_layout, const Layout& out_layout,
               const ResampleOptions& opt) {
  if (in.width() != in_layout.width() || in.height() != in_layout.height())
    throw UsageError("resample: the image is " + std::to_string(in.width()) + "x" +
                     std::to_string(in.height()) + " but its layout is " +
                     std::to_string(in_layout.width()) + "x" +
                     std::to_string(in_layout.height()));
  const int workers = worker_count(opt.threads);
  Image out(out_layout.width(), out_layout.height());
  out.meta = in.meta;
  out.meta.layout = std::string(layout_name(out_layout.kind()));

  const PixelGrid in_grid(in_layout, workers);
  const PixelGrid out_grid(out_layout, workers);
  if (out_grid.valid_pixels() >= kUpsamplingRatio * in_grid.valid_pixels())
    bilinear_gather(in, in_grid, out_grid, opt.rotation, workers, &out);
  else
    area_gather(in, in_grid, out_grid, opt.rotation, workers, &out);
  if (!getenv("RS_NORENORM")) renormalise(&out, out_grid, energy(in, in_grid, workers), workers);
  return out;
}

Mat3 rotation_about_up(double deg) {
  // Why: with d = (sin φ cos e, sin e, −cos φ cos e), d(φ + deg) = R·d(φ) for R the right-handed
  // turn about −Y by deg (map azimuth grows clockwise seen from above).
  return rotation_about(Vec3(0.0, -1.0, 0.0), deg);
}

Mat3 rotation_from_euler(double yaw_deg, double pitch_deg, double roll_deg) {
  // Why: d_in = R_yaw · R_pitch · R_roll · d_out applies roll first, in the output (camera)
  // frame: the intrinsic yaw–pitch–roll of a camera that turned, then tilted, then rolled.
  const Mat3 yaw = rotation_about_up(yaw_deg);
  const Mat3 pitch = rotation_about(Vec3(1.0, 0.0, 0.0), pitch_deg);
  const Mat3 roll = rotation_about(Vec3(0.0, 0.0, -1.0), roll_deg);
  return multiply(multiply(yaw, pitch), roll);
}

}  // namespace probe
