// Energy-conserving resampling between layouts (resample.h). Two paths, chosen by pixel count:
//  * splat (output no finer than the input overall): each input pixel is cut into n×n sub-cells
//    that carry exact shares of its solid angle; each sub-cell's energy L·Ω and solid angle Ω are
//    spread over the output pixels that its footprint (a rectangle in the output image) overlaps,
//    and the output is L = E / A;
//  * gather (output finer): each output pixel averages k×k bilinear lookups of the input.
// n and k adapt per pixel to the local size ratio. Both paths end with a per-channel global
// renormalisation, so Σ L·Ω over the output equals that over the input to rounding.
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
#include <cstdlib>
#include <cstdio>

namespace probe {
namespace {

using Vec2 = Imath::V2d;
using Rgb = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
// Sub-cells per output pixel width when splatting. Why: with footprints that tile the output
// (aligned grids), any n conserves each region's energy exactly; n only has to resolve the
// curvature of the mapping and the slack of axis-aligned footprints on rotated grids.
static const double kSplatCellsPerOutputPixel = getenv("RS_SPLAT") ? atof(getenv("RS_SPLAT")) : 2.0;
// Bilinear lookups per input pixel width when gathering. Why: the sum of a tent sampled on a grid
// of spacing h deviates from its integral by about 2·(h/π)² (Poisson summation), 2 % at h = ⅓ on
// the worst grids and 0 on grids aligned with the input.
static const double kGatherLookupsPerInputPixel = getenv("RS_GATHER") ? atof(getenv("RS_GATHER")) : 3.0;
constexpr int kMaxSubdivision = 64;      // bounds the work per pixel (n², k² ≤ 4096)
constexpr int kPartialPixelSubdivision = 16;  // pixels whose centre lies outside the domain
constexpr double kMaxFootprintHalfPx = 4.0;   // near poles and rims the mapping blows up
// Per-worker splat accumulators (4 floats an output pixel) may use this much in total; beyond it
// the splat runs on fewer workers, and when even one buffer does not fit, the gather path runs.
constexpr std::size_t kSplatBufferBudgetBytes = std::size_t{1536} << 20;

int worker_count(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

// Runs body(begin, end, worker) over [0, count) in chunks; chunk c goes to worker c % workers, so
// what each worker accumulates, and in which order, does not depend on timing: results are
// reproducible for a given thread count. Rethrows the first exception of any worker.
template <class Body>
void parallel_chunks(int count, int chunk, int workers, Body body) {
  const int chunks = (count + chunk - 1) / chunk;
  workers = std::max(1, std::min(workers, chunks));
  auto run = [&](int w) {
    for (int c = w; c < chunks; c += workers)
      body(c * chunk, std::min(count, (c + 1) * chunk), w);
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

// Rows per chunk: small enough to balance the workers, large enough to amortise per-chunk work.
int row_chunk(int rows, int workers) { return std::max(1, std::min(32, rows / (4 * workers))); }

// rotation · d and rotationᵀ · d, with rotation[row][column] acting on column vectors.
Vec3 rotate(const Mat3& r, const Vec3& d) {
  return Vec3(r[0][0] * d.x + r[0][1] * d.y + r[0][2] * d.z,
              r[1][0] * d.x + r[1][1] * d.y + r[1][2] * d.z,
              r[2][0] * d.x + r[2][1] * d.y + r[2][2] * d.z);
}
Vec3 rotate_back(const Mat3& r, const Vec3& d) {
  return Vec3(r[0][0] * d.x + r[1][0] * d.y + r[2][0] * d.z,
              r[0][1] * d.x + r[1][1] * d.y + r[2][1] * d.z,
              r[0][2] * d.x + r[1][2] * d.y + r[2][2] * d.z);
}

// A layout's pixels as a grid: exact solid angles and the region each pixel belongs to.
// Why regions: neighbouring image pixels are neighbouring directions only within one cube face
// (or cross cell); a lat-long instead wraps around in x. Interpolation and footprints stay within
// one region.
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
      valid_pixels_ = static_cast<std::size_t>(width_) *
                      std::count_if(row_.begin(), row_.end(), [](double o) { return o > 0.0; });
      return;
    }
    pixel_.resize(static_cast<std::size_t>(width_) * height_);
    std::vector<std::size_t> valid(worker_count(workers), 0);
    parallel_chunks(height_, row_chunk(height_, valid.size()), valid.size(),
                    [&](int j0, int j1, int w) {
                      std::vector<double> omega(width_);
                      for (int j = j0; j < j1; ++j) {
                        layout.row_weights(j, omega.data(), nullptr, nullptr);
                        for (int i = 0; i < width_; ++i) {
                          pixel_[index(i, j)] = static_cast<float>(omega[i]);
                          valid[w] += omega[i] > 0.0;
                        }
                      }
                    });
    for (std::size_t v : valid) valid_pixels_ += v;
  }

  const Layout& layout() const { return layout_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool wraps() const { return wraps_; }
  std::size_t valid_pixels() const { return valid_pixels_; }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * width_ + i; }

  double solid_angle(int i, int j) const { return wraps_ ? row_[j] : pixel_[index(i, j)]; }
  int region(int i, int j) const { return face_ > 0 ? (j / face_) * 8 + i / face_ : 0; }
  // Column i wrapped around for a lat-long, or −1 outside the image.
  int column(int i) const {
    if (wraps_) return ((i % width_) + width_) % width_;
    return i >= 0 && i < width_ ? i : -1;
  }
  // The pixel holding image point (x, y); points on or beyond the border go to the nearest one.
  void containing(double x, double y, int* i, int* j) const {
    const int ix = static_cast<int>(std::floor(x));
    *i = wraps_ ? column(ix) : std::clamp(ix, 0, width_ - 1);
    *j = std::clamp(static_cast<int>(std::floor(y)), 0, height_ - 1);
  }
  // b − a in image units, taking the short way round a lat-long.
  Vec2 difference(const Vec2& a, const Vec2& b) const {
    Vec2 d = b - a;
    if (wraps_) {
      if (d.x > 0.5 * width_) d.x -= width_;
      if (d.x < -0.5 * width_) d.x += width_;
    }
    return d;
  }

 private:
  const Layout& layout_;
  int width_;
  int height_;
  int face_;
  bool wraps_;
  std::vector<double> row_;    // lat-long: solid angle of each row's pixels
  std::vector<float> pixel_;   // other layouts: solid angle of each pixel
  std::size_t valid_pixels_ = 0;
};

// The step between grid neighbours along one axis at `cur`, from whichever neighbours are usable:
// central difference when both are, one-sided when one is. False when neither is.
template <class T, class Diff>
bool grid_step(const T* prev, const T& cur, const T* next, Diff diff, T* step) {
  if (prev && next) {
    *step = diff(*prev, *next) * 0.5;
  } else if (next) {
    *step = diff(cur, *next);
  } else if (prev) {
    *step = diff(*prev, cur);
  } else {
    return false;
  }
  return true;
}

// The n×n sub-cells of one pixel: centre directions and their shares of the pixel's solid angle.
struct Subcells {
  int n = 0;
  std::vector<Vec3> dir;      // b·n + a for sub-cell (a, b), a along x
  std::vector<char> ok;       // centre inside the layout's domain
  std::vector<double> share;  // sums to 1 over the valid sub-cells
};

// Fills *s for pixel (i, j) of `layout`; false when no sub-cell centre lies in the domain.
// Why the shares: the solid angle per image area varies across a pixel by large factors in a
// lat-long's pole rows and at a mirror ball's rim, so each sub-cell gets the local Jacobian
// |∂d/∂x × ∂d/∂y|, estimated from differences between neighbouring sub-cell centres; the shares
// only split the pixel's exact solid angle, so their errors move energy by less than a pixel.
bool subdivide(const Layout& layout, int i, int j, int n, Subcells* s) {
  s->n = n;
  const int cells = n * n;
  s->dir.resize(cells);
  s->ok.assign(cells, 0);
  s->share.assign(cells, 0.0);
  int valid = 0;
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      const int c = b * n + a;
      s->ok[c] = layout.direction(i + (a + 0.5) / n, j + (b + 0.5) / n, &s->dir[c]);
      valid += s->ok[c];
    }
  if (valid == 0) return false;
  if (n == 1) {
    s->share[0] = 1.0;
    return true;
  }
  auto at = [&](int a, int b) -> const Vec3* {
    if (a < 0 || a >= n || b < 0 || b >= n || !s->ok[b * n + a]) return nullptr;
    return &s->dir[b * n + a];
  };
  auto diff = [](const Vec3& p, const Vec3& q) { return q - p; };
  double known_sum = 0.0;
  int known = 0;
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      const int c = b * n + a;
      Vec3 dx, dy;
      if (!s->ok[c] || !grid_step(at(a - 1, b), s->dir[c], at(a + 1, b), diff, &dx) ||
          !grid_step(at(a, b - 1), s->dir[c], at(a, b + 1), diff, &dy))
        continue;
      s->share[c] = dx.cross(dy).length();
      known_sum += s->share[c];
      ++known;
    }
  // Sub-cells without usable neighbours (isolated at a rim) get the mean of the others.
  const double fill = known > 0 && known_sum > 0.0 ? known_sum / known : 1.0;
  double total = 0.0;
  for (int c = 0; c < cells; ++c) {
    if (!s->ok[c]) continue;
    if (!(s->share[c] > 0.0) || known_sum <= 0.0) s->share[c] = fill;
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
    for (int dj = 0; dj < 2; ++dj) {
      const int jj = j0 + dj;
      if (jj < 0 || jj >= grid_.height()) continue;
      for (int di = 0; di < 2; ++di) {
        const int ii = grid_.column(i0 + di);
        if (ii < 0 || grid_.region(ii, jj) != region || !(grid_.solid_angle(ii, jj) > 0.0))
          continue;
        w[count] = (di ? fx : 1.0 - fx) * (dj ? fy : 1.0 - fy);
        idx[count++] = grid_.index(ii, jj);
        total += w[count - 1];
      }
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

// Output pixels from the input: k×k sub-cells of each output pixel, each a bilinear lookup of
// the input at the direction its centre sees, averaged with the sub-cells' solid-angle shares.
class Gatherer {
 public:
  Gatherer(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid, const Mat3& r)
      : in_grid_(in_grid), out_grid_(out_grid), rotation_(r), lookup_(in, in_grid) {}

  // Mean radiance over output pixel (i, j); false when no sub-cell finds input.
  bool pixel(int i, int j, Subcells* scratch, Rgb* rgb) const {
    // A partial pixel (a mirror ball's rim) may need finer sub-cells to find its domain.
    for (int k = lookups_per_side(i, j);; k = std::min(kMaxSubdivision, 4 * k)) {
      if (average(i, j, k, scratch, rgb)) return true;
      if (k >= kMaxSubdivision) return false;
    }
  }

 private:
  // Why: lookups spaced 1/kGatherLookupsPerInputPixel input pixels apart keep the tent sum's
  // ripple (and so a sub-pixel sun's energy error) small; k follows the local size ratio.
  int lookups_per_side(int i, int j) const {
    Vec3 d;
    const Layout& out = out_grid_.layout();
    if (!out.direction(i + 0.5, j + 0.5, &d)) return kPartialPixelSubdivision;
    double x, y;
    in_grid_.layout().image_point(rotate(rotation_, d), &x, &y);
    int ii, jj;
    in_grid_.containing(x, y, &ii, &jj);
    const double in_omega = in_grid_.solid_angle(ii, jj);
    const double ratio = in_omega > 0.0 ? out_grid_.solid_angle(i, j) / in_omega : 1.0;
    const int k = static_cast<int>(std::ceil(kGatherLookupsPerInputPixel * std::sqrt(ratio)));
    return std::clamp(k, 1, kMaxSubdivision);
  }

  bool average(int i, int j, int k, Subcells* s, Rgb* rgb) const {
    if (!subdivide(out_grid_.layout(), i, j, k, s)) return false;
    Rgb sum{0.0, 0.0, 0.0};
    double weight = 0.0;
    for (int c = 0; c < k * k; ++c) {
      if (!s->ok[c]) continue;
      double x, y;
      in_grid_.layout().image_point(rotate(rotation_, s->dir[c]), &x, &y);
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

// Where an input point lands in the output image.
struct Mapped {
  Vec2 p;
  int region = -1;  // output region of the pixel holding p
  bool ok = false;  // false outside the input domain
};

// Splat accumulator: E_r, E_g, E_b (energy, L·sr) and A (sr) for every output pixel.
using Accumulator = std::vector<float>;

// Input pixels spread over the output. A sub-cell's footprint is the axis-aligned box around its
// output point that spans its neighbours' steps; its energy and solid angle go to the output
// pixels in proportion to the overlap. Why: on grids aligned with the output (identity, turns
// about +Y of a lat-long, integer size ratios) the footprints tile the output exactly, so every
// pixel's A equals its Ω and every region keeps its energy, sharp features included.
class Splatter {
 public:
  Splatter(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid, const Mat3& r)
      : in_(in), in_grid_(in_grid), out_grid_(out_grid), rotation_(r) {}

  // Splats input rows [j0, j1) into acc.
  void rows(int j0, int j1, Accumulator* acc) const {
    const int w = in_grid_.width();
    std::vector<Mapped> up(w), row(w), down(w);
    map_row(j0 - 1, &up);
    map_row(j0, &row);
    Subcells scratch;
    std::vector<Mapped> sub;
    for (int j = j0; j < j1; ++j) {
      map_row(j + 1, &down);
      for (int i = 0; i < w; ++i) pixel(i, j, up, row, down, &scratch, &sub, acc);
      std::swap(up, row);
      std::swap(row, down);
    }
  }

 private:
  Mapped map_direction(const Vec3& d_in) const {
    Mapped m;
    out_grid_.layout().image_point(rotate_back(rotation_, d_in), &m.p.x, &m.p.y);
    int i, j;
    out_grid_.containing(m.p.x, m.p.y, &i, &j);
    m.region = out_grid_.region(i, j);
    m.ok = true;
    return m;
  }

  void map_row(int j, std::vector<Mapped>* row) const {
    for (int i = 0; i < in_grid_.width(); ++i) {
      Mapped& m = (*row)[i];
      m.ok = false;
      Vec3 d;
      if (j < 0 || j >= in_grid_.height() || !(in_grid_.solid_angle(i, j) > 0.0) ||
          !in_grid_.layout().direction(i + 0.5, j + 0.5, &d))
        continue;
      m = map_direction(d);
    }
  }

  // Steps of the output point per input step in x and y, from mapped neighbours in the same input
  // and output regions; false when either axis has no usable neighbour.
  template <class At>
  bool steps(const Mapped& c, At at, int a, int b, Vec2* sx, Vec2* sy) const {
    auto diff = [&](const Vec2& p, const Vec2& q) { return out_grid_.difference(p, q); };
    auto usable = [&](const Mapped* m) -> const Vec2* {
      return m && m->ok && m->region == c.region ? &m->p : nullptr;
    };
    return grid_step(usable(at(a - 1, b)), c.p, usable(at(a + 1, b)), diff, sx) &&
           grid_step(usable(at(a, b - 1)), c.p, usable(at(a, b + 1)), diff, sy);
  }

  void pixel(int i, int j, const std::vector<Mapped>& up, const std::vector<Mapped>& row,
             const std::vector<Mapped>& down, Subcells* s, std::vector<Mapped>* sub,
             Accumulator* acc) const {
    const double omega = in_grid_.solid_angle(i, j);
    if (!(omega > 0.0)) return;
    const std::size_t idx = in_grid_.index(i, j);
    const Rgb l{in_.plane(0)[idx], in_.plane(1)[idx], in_.plane(2)[idx]};
    const Mapped& c = row[i];
    const int region = in_grid_.region(i, j);
    auto at = [&](int a, int b) -> const Mapped* {
      const int ii = in_grid_.column(a);
      if (ii < 0 || b < j - 1 || b > j + 1 || in_grid_.region(ii, b) != region) return nullptr;
      return b < j ? &up[ii] : b > j ? &down[ii] : &row[ii];
    };
    Vec2 sx, sy;
    const bool have_steps = c.ok && steps(c, at, i, j, &sx, &sy);
    const int n = subdivision(c, have_steps, sx, sy, omega);
    if (n == 1 && c.ok) {
      splat(c, have_steps, sx, sy, omega, l, acc);
      return;
    }
    if (!subdivide(in_grid_.layout(), i, j, n, s)) return;  // lost; the renormalisation restores it
    sub->resize(n * n);
    for (int k = 0; k < n * n; ++k) {
      (*sub)[k].ok = s->ok[k] != 0;
      if (s->ok[k]) (*sub)[k] = map_direction(s->dir[k]);
    }
    auto sub_at = [&](int a, int b) -> const Mapped* {
      return a < 0 || a >= n || b < 0 || b >= n ? nullptr : &(*sub)[b * n + a];
    };
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        const Mapped& m = (*sub)[b * n + a];
        if (!m.ok) continue;
        Vec2 tx, ty;
        bool known = steps(m, sub_at, a, b, &tx, &ty);
        if (!known && have_steps) {
          tx = sx / n;
          ty = sy / n;
          known = true;
        }
        splat(m, known, tx, ty, omega * s->share[b * n + a], l, acc);
      }
  }

  // Sub-cells per side for an input pixel whose centre maps to c.
  int subdivision(const Mapped& c, bool have_steps, const Vec2& sx, const Vec2& sy,
                  double omega) const {
    if (!c.ok) return kPartialPixelSubdivision;
    double extent;  // the pixel's size in output pixels
    if (have_steps) {
      extent = std::max(std::abs(sx.x) + std::abs(sy.x), std::abs(sx.y) + std::abs(sy.y));
    } else {
      int i, j;
      out_grid_.containing(c.p.x, c.p.y, &i, &j);
      const double out_omega = out_grid_.solid_angle(i, j);
      extent = out_omega > 0.0 ? std::sqrt(omega / out_omega) : 1.0;
    }
    const double n = std::ceil(kSplatCellsPerOutputPixel * extent);
    return static_cast<int>(std::clamp(n, 1.0, static_cast<double>(kMaxSubdivision)));
  }

  // Spreads energy l·omega and solid angle omega from output point m over its footprint.
  void splat(const Mapped& m, bool have_steps, const Vec2& sx, const Vec2& sy, double omega,
             const Rgb& l, Accumulator* acc) const {
    double rx, ry;  // footprint half sizes (output pixels)
    if (have_steps) {
      rx = 0.5 * (std::abs(sx.x) + std::abs(sy.x));
      ry = 0.5 * (std::abs(sx.y) + std::abs(sy.y));
    } else {
      int i, j;
      out_grid_.containing(m.p.x, m.p.y, &i, &j);
      const double out_omega = out_grid_.solid_angle(i, j);
      rx = ry = out_omega > 0.0 ? 0.5 * std::sqrt(omega / out_omega) : 0.5;
    }
    rx = std::clamp(rx, 1e-6, kMaxFootprintHalfPx);
    ry = std::clamp(ry, 1e-6, kMaxFootprintHalfPx);
    const int x0 = static_cast<int>(std::floor(m.p.x - rx));
    const int x1 = static_cast<int>(std::floor(m.p.x + rx));
    const int y0 = static_cast<int>(std::floor(m.p.y - ry));
    const int y1 = static_cast<int>(std::floor(m.p.y + ry));
    auto overlap = [](double lo, double hi, int cell) {
      return std::max(0.0, std::min(hi, cell + 1.0) - std::max(lo, static_cast<double>(cell)));
    };
    auto accepted = [&](int x, int y, std::size_t* idx) {
      if (y < 0 || y >= out_grid_.height()) return false;
      const int col = out_grid_.column(x);
      if (col < 0 || out_grid_.region(col, y) != m.region ||
          !(out_grid_.solid_angle(col, y) > 0.0))
        return false;
      *idx = out_grid_.index(col, y);
      return true;
    };
    double total = 0.0;
    std::size_t idx;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (accepted(x, y, &idx))
          total += overlap(m.p.x - rx, m.p.x + rx, x) * overlap(m.p.y - ry, m.p.y + ry, y);
    if (!(total > 0.0)) {
      // The whole footprint fell on other regions or masked pixels: keep it in its own pixel.
      int i, j;
      out_grid_.containing(m.p.x, m.p.y, &i, &j);
      if (!(out_grid_.solid_angle(i, j) > 0.0)) return;
      add(out_grid_.index(i, j), omega, l, acc);
      return;
    }
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (accepted(x, y, &idx)) {
          const double w =
              overlap(m.p.x - rx, m.p.x + rx, x) * overlap(m.p.y - ry, m.p.y + ry, y);
          if (w > 0.0) add(idx, omega * w / total, l, acc);
        }
  }

  static void add(std::size_t idx, double omega, const Rgb& l, Accumulator* acc) {
    float* a = acc->data() + 4 * idx;
    a[0] += static_cast<float>(omega * l[0]);
    a[1] += static_cast<float>(omega * l[1]);
    a[2] += static_cast<float>(omega * l[2]);
    a[3] += static_cast<float>(omega);
  }

  const Image& in_;
  const PixelGrid& in_grid_;
  const PixelGrid& out_grid_;
  Mat3 rotation_;
};

// Σ L·Ω of each channel (L·sr).
Rgb energy(const Image& image, const PixelGrid& grid, int workers) {
  const int h = grid.height();
  std::vector<Rgb> part(worker_count(workers), Rgb{0.0, 0.0, 0.0});
  parallel_chunks(h, row_chunk(h, part.size()), part.size(), [&](int j0, int j1, int w) {
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < grid.width(); ++i) {
        const double o = grid.solid_angle(i, j);
        if (!(o > 0.0)) continue;
        for (int c = 0; c < 3; ++c) part[w][c] += o * image.plane(c)[grid.index(i, j)];
      }
  });
  Rgb total{0.0, 0.0, 0.0};
  for (const Rgb& p : part)
    for (int c = 0; c < 3; ++c) total[c] += p[c];
  return total;
}

// Scales each channel of out so that its energy matches `target`.
// Why: sub-cell shares, footprints and lookups conserve energy only to their quadrature error;
// one global factor per channel (within a fraction of a percent of 1) makes Σ L·Ω exact without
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

// Fills every valid output pixel by gathering.
void gather_all(const Gatherer& gatherer, const PixelGrid& out_grid, Image* out, int workers) {
  const int h = out_grid.height();
  parallel_chunks(h, row_chunk(h, workers), workers, [&](int j0, int j1, int) {
    Subcells scratch;
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < out_grid.width(); ++i) {
        Rgb l;
        if (!(out_grid.solid_angle(i, j) > 0.0) || !gatherer.pixel(i, j, &scratch, &l)) continue;
        for (int c = 0; c < 3; ++c) out->at(c, i, j) = static_cast<float>(l[c]);
      }
  });
}

// Splats the whole input with `workers` accumulators, then writes L = E / A; output pixels that
// received nothing (possible where the output is much finer than the input) are gathered.
void splat_all(const Image& in, const PixelGrid& in_grid, const PixelGrid& out_grid,
               const Mat3& rotation, int workers, Image* out) {
  const Splatter splatter(in, in_grid, out_grid, rotation);
  const std::size_t n_out = out_grid.index(0, out_grid.height());
  const int h_in = in_grid.height();
  std::vector<Accumulator> acc(std::max(1, std::min(workers, h_in)));
  for (Accumulator& a : acc) a.assign(4 * n_out, 0.0f);
  parallel_chunks(h_in, row_chunk(h_in, acc.size()), acc.size(),
                  [&](int j0, int j1, int w) { splatter.rows(j0, j1, &acc[w]); });
  const Gatherer gatherer(in, in_grid, out_grid, rotation);
  const int h = out_grid.height();
  parallel_chunks(h, row_chunk(h, workers), workers, [&](int j0, int j1, int) {
    Subcells scratch;
    for (int j = j0; j < j1; ++j)
      for (int i = 0; i < out_grid.width(); ++i) {
        if (!(out_grid.solid_angle(i, j) > 0.0)) continue;
        const std::size_t idx = out_grid.index(i, j);
        std::array<double, 4> e{0.0, 0.0, 0.0, 0.0};
        for (const Accumulator& a : acc)
          for (int k = 0; k < 4; ++k) e[k] += a[4 * idx + k];
        Rgb l{0.0, 0.0, 0.0};
        if (getenv("RS_DUMP")) { static std::mutex mm; std::lock_guard<std::mutex> g(mm); static FILE* f = fopen(getenv("RS_DUMP"), "w"); fprintf(f, "%d %d %.6f\n", i, j, e[3] / out_grid.solid_angle(i, j) - 1); }
        if (e[3] > 0.0) {
          for (int c = 0; c < 3; ++c) l[c] = e[c] / e[3];
        } else if (!gatherer.pixel(i, j, &scratch, &l)) {
          continue;
        }
        for (int c = 0; c < 3; ++c) out->plane(c)[idx] = static_cast<float>(l[c]);
      }
  });
}

// a · b for matrices acting on column vectors.
Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
  return m;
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
  const std::size_t buffer_bytes = 4 * sizeof(float) * out.pixel_count();
  const int splat_workers = static_cast<int>(
      std::min<std::size_t>(workers, kSplatBufferBudgetBytes / std::max<std::size_t>(1, buffer_bytes)));
  // Why: splatting costs about max(n_in, 4·n_out) sub-cells and keeps sharp features sharp;
  // gathering costs about 9·max(n_out, n_in) lookups and interpolates, which suits outputs finer
  // than the input. Same-size outputs splat, so an identity resample is a copy.
  if (out_grid.valid_pixels() <= in_grid.valid_pixels() && splat_workers >= 1) {
    splat_all(in, in_grid, out_grid, opt.rotation, splat_workers, &out);
  } else {
    gather_all(Gatherer(in, in_grid, out_grid, opt.rotation), out_grid, &out, workers);
  }
  renormalise(&out, out_grid, energy(in, in_grid, workers), workers);
  return out;
}

Mat3 rotation_about_up(double deg) {
  // Why: with d = (sin φ cos e, sin e, −cos φ cos e), d(φ + deg) = R·d(φ) for R the right-handed
  // turn about −Y by deg (map azimuth grows clockwise seen from above).
  return rotation_about(Vec3(0.0, -1.0, 0.0), deg);
}

Mat3 rotation_from_euler(double yaw_deg, double pitch_deg, double roll_deg) {
  // Why: d_in = R_yaw · R_pitch · R_roll · d_out applies roll first in the output (camera) frame:
  // the intrinsic yaw–pitch–roll of a camera that turned, then tilted, then rolled.
  const Mat3 yaw = rotation_about_up(yaw_deg);
  const Mat3 pitch = rotation_about(Vec3(1.0, 0.0, 0.0), pitch_deg);
  const Mat3 roll = rotation_about(Vec3(0.0, 0.0, -1.0), roll_deg);
  return multiply(multiply(yaw, pitch), roll);
}

}  // namespace probe
