// Energy-conserving resampling between layouts (resample.h).
//
// Main path, area-weighted (conservative) remapping: every output pixel's footprint in the input
// image, the quadrilateral of its mapped corners, is cut along the input pixel grid, and the
// output value is the solid-angle-weighted mean of the input pixels under it (each with a
// limited linear slope). Footprints of neighbouring output pixels share corners and edges, so
// they tile the input exactly: each input pixel's solid angle is handed out once, which keeps the
// ∫L dΩ of every region (a sun smaller than an output pixel included) to within the output pixel
// size, and an identity is a copy. Edges are followed as curves next to a lat-long's poles and a
// disc's rim; footprints that straddle a seam (a cube edge, a disc's rim) are split recursively.
//
// The same path serves every size ratio: when upsampling, the slopes make the output a
// piecewise-linear interpolation of the input rather than blocks of its pixels.
//
// A per-channel global renormalisation ends it, so Σ L·Ω is conserved to rounding.
#include "probe/core/resample.h"

#include "probe/core/error.h"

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

namespace probe {
namespace {

using Vec2 = Imath::V2d;
using Rgb = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
// Footprint edges closer to a lat-long's pole (or a disc's rim) than this many times their
// length are followed as curves. Why: a footprint's edges are straight in the input image while
// the true pixel edges curve. Shared edges keep the footprints tiling whatever the bend, but a
// bent footprint measures its output pixel's solid angle, and so that pixel's energy, wrongly.
// Opposite edges bend alike and cancel, except around a layout's singularity, where footprints
// are fans and arcs: there the error is about (length / distance)² / 8, 1.4e-4 at 1/30 (at
// 1/10, a 0.53° sun 4° from a 1024-wide lat-long's zenith lost 0.9 %; now it keeps 2.5e-5).
constexpr double kSingularZoneRatio = 30.0;
// An edge is cut at its midpoint while that point's image lies farther than this (input pixels)
// from the chord: the solid angle of a footprint one pixel thick is then right to ~1e-3, and its
// neighbours err the other way on the shared edge.
constexpr double kMaxBendPx = 1e-3;
constexpr int kMaxEdgeDepth = 8;  // up to 256 segments an edge
// Depth of footprint splitting where a footprint straddles a seam (a cube edge, an unused cross
// cell, a disc's rim), after which a piece goes whole to the input pixel at its centre: 2⁻⁶ of an
// output pixel is far below any visible error, and the splitting only follows the parts that
// straddle.
constexpr int kMaxSplitDepth = 6;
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
        wraps_(layout.kind() == LayoutKind::kLatLong),
        disc_(layout.kind() == LayoutKind::kMirrorBall || layout.kind() == LayoutKind::kAngular) {
    // Why: a lat-long pixel's solid angle depends on its row only (DESIGN §3), so one value a
    // row keeps a 16384 × 8192 map's table small.
    if (wraps_) {
      row_.resize(height_);
      for (int j = 0; j < height_; ++j) row_[j] = layout.solid_angle(0, j);
      row_slope_.resize(height_);
      for (int j = 0; j < height_; ++j) row_slope_[j] = slope_from(0, j, 1);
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
  }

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

// ---- polygons in an image, cut along its pixel grid ----

// A simple polygon (vertices in order, either orientation).
using Polygon = std::vector<Vec2>;

// Splits p by the grid line x = at (axis 0) or y = at (axis 1) into its parts on each side
// (Sutherland–Hodgman; the parts' signed areas are right for any simple polygon).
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

// Buffers for cut(), reused so that cutting allocates nothing once warm.
struct CutBuffers {
  std::array<Polygon, 2> rest, strip;
  Polygon cell;
  std::vector<Piece> pieces;
};

// Cuts polygon p into its pieces, one a cell it covers, into b->pieces.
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

// Twice the signed area of a polygon.
double signed_area2(const Polygon& p) {
  double a2 = 0.0;
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) a2 += p[k].x * p[(k + 1) % n].y - p[(k + 1) % n].x * p[k].y;
  return a2;
}

// ---- area-weighted remapping ----

// A point of the output image and where it lands in the input image.
struct Node {
  Vec2 out;         // output image point (pixels)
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
    std::vector<Node> ring;         // a footprint's boundary, corners and edge points
    Polygon poly;
    CutBuffers cut;
  };

  // Fills output rows [j0, j1) where footprints reach input pixels; appends to *missed the
  // valid pixels whose footprint reached none, as (i, j).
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
    Vec3 d;
    if (!out_grid_.layout().direction(out.x, out.y, &d)) return n;
    in_grid_.layout().image_point(apply(rotation_, d), &n.in.x, &n.in.y);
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
  // omega (sr) to *sum, splitting q into four where its image straddles a seam.
  void footprint(const std::array<Node, 4>& q, double omega, int depth, Scratch* s,
                 Sum* sum) const {
    if (flatten(q, s) && add_pieces(s->poly, q[0].region, s, sum)) return;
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

  // q's image in the input as one polygon (in s->poly), when all its corners are in the domain
  // and in one input region. Edges are followed as curves where they bend (refine), lat-long
  // seams are unwrapped, and a point on a lat-long pole becomes the stretch of the pole line
  // between its neighbours' azimuths. Why: a pole is one direction but a whole image line, and
  // edges into it are meridians, which are vertical lines in the image.
  bool flatten(const std::array<Node, 4>& q, Scratch* s) const {
    for (const Node& n : q)
      if (!n.ok || n.region != q[0].region) return false;
    s->ring.clear();
    for (int k = 0; k < 4; ++k) {
      s->ring.push_back(q[k]);
      if (curved(q[k], q[(k + 1) % 4])) refine(q[k], q[(k + 1) % 4], 0, &s->ring);
    }
    const std::size_t n = s->ring.size();
    std::size_t ref = 0;  // unwrap around a point whose azimuth means something
    while (ref + 1 < n && in_grid_.on_pole(s->ring[ref].in)) ++ref;
    const Vec2 origin = s->ring[ref].in;
    auto at = [&](std::size_t k) {
      return origin + in_grid_.difference(origin, s->ring[k % n].in);
    };
    s->poly.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 p = at(k);
      if (!in_grid_.on_pole(p)) {
        s->poly.push_back(p);
        continue;
      }
      const Vec2 prev = at(k + n - 1), next = at(k + 1);
      s->poly.emplace_back(in_grid_.on_pole(prev) ? p.x : prev.x, p.y);
      s->poly.emplace_back(in_grid_.on_pole(next) ? p.x : next.x, p.y);
    }
    return true;
  }

  // True when edge a–b of a footprint may bend visibly. Why every edge of an equal-area square's
  // (input or output): the square folds along its axes and its horizon diamond, where a straight
  // edge on one side is bent on the other (a sun on the fold gained 0.12 % without this).
  bool curved(const Node& a, const Node& b) const {
    return in_grid_.near_singularity(a.in, b.in) ||
           in_grid_.layout().kind() == LayoutKind::kEqualArea ||
           out_grid_.layout().kind() == LayoutKind::kEqualArea;
  }

  // Appends to *ring the points between a and b (exclusive) that follow the edge's image: its
  // midpoint, and recursively those of its halves, while the midpoint's image is off the chord.
  // Why only a function of a and b: both footprints sharing an edge follow it alike, so they
  // still tile.
  void refine(const Node& a, const Node& b, int depth, std::vector<Node>* ring) const {
    if (depth >= kMaxEdgeDepth) return;
    const Node m = node(0.5 * (a.out + b.out));
    if (!m.ok || m.region != a.region || m.region != b.region) return;
    // The chord's midpoint; an end on a pole is taken at the other end's azimuth (a meridian).
    Vec2 pa = a.in, pb = a.in + in_grid_.difference(a.in, b.in);
    if (in_grid_.on_pole(pa)) pa.x = pb.x;
    if (in_grid_.on_pole(pb)) pb.x = pa.x;
    if (in_grid_.difference(0.5 * (pa + pb), m.in).length() <= kMaxBendPx) return;
    refine(a, m, depth + 1, ring);
    ring->push_back(m);
    refine(m, b, depth + 1, ring);
  }

  // Adds the input pixels under poly (in `region`); false when it covers none.
  bool add_pieces(const Polygon& poly, int region, Scratch* s, Sum* sum) const {
    cut(poly, &s->cut);
    const double sign = signed_area2(poly) < 0.0 ? -1.0 : 1.0;
    Sum part;
    std::size_t idx;
    for (const Piece& p : s->cut.pieces) {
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
  // first-order accurate (up to half a pixel times the gradient off on smooth skies) and shows an
  // upsampled input as blocks. L + g·(X − X_ρ), with X_ρ the pixel's ρ-weighted centroid and g
  // the monotonized-central slope (van Leer 1977: the central difference, limited to twice the
  // smaller one-sided difference, 0 at an extremum or a region's edge), is second-order, creates
  // no new extrema (a one-pixel sun stays one pixel, nothing turns negative), and integrates to
  // Ω·L over the pixel: it moves no energy.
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

  // Limited slopes (per pixel) of each channel at input pixel (i, j), index idx.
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
        if (!(down * up > 0.0)) continue;
        const double size = std::min({2.0 * std::abs(down), 2.0 * std::abs(up),
                                      0.5 * std::abs(down + up)});
        g[c][axis] = down > 0.0 ? size : -size;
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

// ---- lookups for pixels without a footprint ----

// Bilinear lookup of an image in its layout, never mixing regions or using masked pixels.
// Why only for slivers: a footprint is cut by the output domain (a disc's rim) only in its
// quarters; a pixel whose part of the domain is thinner than those finds no input through them.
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

// The input radiance seen at the first point of output pixel (i, j) inside the output domain,
// on grids of 8 × 8 and then 64 × 64 points; false when there is none.
bool lookup_pixel(const Interpolator& in, const Layout& in_layout, const Layout& out_layout,
                  const Mat3& rotation, int i, int j, Rgb* rgb) {
  for (int n : {8, 64})
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        Vec3 d;
        if (!out_layout.direction(i + (a + 0.5) / n, j + (b + 0.5) / n, &d)) continue;
        double x, y;
        in_layout.image_point(apply(rotation, d), &x, &y);
        return in.at(x, y, rgb);
      }
  return false;
}

// ---- drivers ----

void area_gather(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
                 const Mat3& rotation, int workers, Image* out) {
  const AreaGather gather(in, in_grid, out_grid, rotation);
  const Interpolator lookup(in, in_grid);
  const int h = out_grid.height();
  parallel_chunks(h, row_chunk(h, workers), workers, [&](int j0, int j1) {
    AreaGather::Scratch scratch;
    std::vector<std::array<int, 2>> missed;
    gather.rows(j0, j1, out, &scratch, &missed);
    for (const auto& [i, j] : missed) {
      Rgb l;
      if (!lookup_pixel(lookup, in_grid.layout(), out_grid.layout(), rotation, i, j, &l)) continue;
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
  // fmod first (exact): deg · π overflows to Inf beyond 5.7e307°, and cos(Inf) is NaN.
  const double a = std::fmod(deg, 360.0) * kPi / 180.0, c = std::cos(a), s = std::sin(a), t = 1.0 - c;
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
  area_gather(in, in_grid, out_grid, opt.rotation, workers, &out);
  renormalise(&out, out_grid, energy(in, in_grid, workers), workers);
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
