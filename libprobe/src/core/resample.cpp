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
#include "probe/core/math.h"

#include "core/parallel.h"
#include "core/pixel_grid.h"
#include "core/polygon.h"

#include <Imath/ImathVec.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace probe {
namespace {

using namespace resample_detail;
using polygon::CutBuffers;
using polygon::Piece;
using polygon::Polygon;
using polygon::cut;
using polygon::signed_area2;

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
  parallel_for(h, row_chunk(h, workers), workers, [&](int j0, int j1) {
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
  parallel_for(h, chunk, workers, [&](int j0, int j1) {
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
