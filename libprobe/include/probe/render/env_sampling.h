// Importance sampling of a probe as an environment light: a piecewise-constant 2-D
// distribution over its pixels, proportional to luminance × solid angle, built once, O(1) per
// sample: an alias table over the rows (the marginal), then the row's own alias table (Walker,
// "An efficient method for generating discrete random variables with general distributions",
// ACM TOMS 3(3), 1977; built in O(n) by Vose's method, "A linear algorithm for generating random
// numbers with a given distribution", IEEE TSE 17(9), 1991). A sample reads one entry of the
// marginal (h entries, cache-resident) and one of the row: no search.
//
// Light splitting: a map whose light comes mostly from a few very bright pixels (a sun left in
// the map) is sampled as two parts that partition its pixels: the bright part (luminance above a
// threshold, bright_threshold()) and the rest, each its own distribution. A renderer draws one
// sample of each part (two shadow rays) and weighs each against BSDF sampling with the pdf of
// the part the direction falls in, pdf_at(): the sum is an unbiased estimate, and surfaces the
// bright part cannot reach (shadows) get every sample of the rest instead of the few the sun
// leaves over.
//
// Probabilities are not stored: a pixel's probability within its part is Y · Ω / (the part's
// ∑ Y · Ω), computed from the image (which the renderer reads at that pixel anyway), so a
// lat-long map's density per steradian is Y / ∑ Y · Ω: one multiply, no table. The alias
// thresholds are floats: the probabilities the tables realise differ from these by float
// rounding (≤ ~1e-6 relative, tested), far below any render's noise.
//
// Memory: 8 bytes per pixel (a float threshold and a 32-bit alias per pixel of each row) plus
// 24 bytes per row and 16 per column, i.e. two thirds of the float RGB image (a 16k lat-long
// map: 1.07 GB for a 1.61 GB image), plus 16 bytes per bright pixel (at most 0.1 % of the
// sphere).
//
// Within a pixel the direction is exactly distributed as pdf_dir = p(pixel) · ρ(point), the
// density per steradian being known exactly, never approximated:
//   latlong  the pixel is a band [φ0, φ1] × [z0, z1] (z = sin e): φ and z are drawn uniformly, so
//            the point is uniform in solid angle and pdf_dir = p(pixel) / Ω(pixel). (sin φ and
//            cos φ: the column edge's from a table, turned by φ − φ0 < 2π/w, whose sine and
//            cosine a short Taylor series gives to double precision for w ≥ 256.)
//   others   the point (x, y) is uniform in image space over the pixel ∩ domain, so
//            pdf_dir = p(pixel) / (A · J(x, y)), J = |∂d/∂x × ∂d/∂y| (sr per pixel², from central
//            differences of Layout::direction inside the pixel) and A the pixel's in-domain
//            area (1 for every pixel wholly inside the domain). For disc-rim pixels A is
//            estimated as Ω / J(representative direction): the one approximation, confined to
//            the rim of mirror-ball and angular maps.
#pragma once

#include "probe/core/image.h"
#include "probe/core/layout.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace probe {

struct EnvSample {
  Vec3 direction;        // unit, world frame
  double pdf = 0;        // per steradian
  int x = 0, y = 0;      // the pixel sampled
};

class EnvSampler {
 public:
  // Weights: Y = max(0, weights · rgb) of each pixel times its exact solid angle. Pixels with
  // Y > split_threshold form the bright part (none by default: one part). Throws DataError
  // (empty path) when the image size differs from the layout's. img and layout must outlive
  // the sampler (probabilities are read from the image). The tables are built on `threads`
  // threads (0: one per core); they are the same for any count.
  EnvSampler(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
             double split_threshold = HUGE_VAL, int threads = 0);

  // False when every pixel has zero weight (a black map): nothing to sample.
  bool usable() const { return total_ > 0 || bright_total_ > 0; }
  // ∑ Y · Ω over the map (pixel units × sr), both parts.
  double total() const { return total_ + bright_total_; }
  // 1, or 2 when the map is split: part 0 the rest, part 1 the bright pixels.
  int parts() const { return bright_total_ > 0 ? 2 : 1; }
  // ∑ Y · Ω over a part.
  double part_total(int part) const { return part == 1 ? bright_total_ : total_; }

  // A sample of part 0 (the whole map when it is not split); u1, u2, u3, u4 uniform in [0, 1):
  // u1 picks the row, u2 the pixel, u3/u4 the point. Returns false (a zero-contribution
  // sample) only when a rim pixel's point falls outside the domain 64 times running (rejection
  // within the pixel), or when the part is empty.
  bool sample(double u1, double u2, double u3, double u4, EnvSample* s) const;
  // A sample of part 1 (the bright pixels): u1 picks the pixel, u3/u4 the point; u2 unused.
  bool sample_bright(double u1, double u2, double u3, double u4, EnvSample* s) const;
  // Probability of pixel (i, j) within its part (sums to 1 over each part).
  double pixel_probability(int i, int j) const;
  // Density per steradian with which the sampler of the part holding direction d produces it
  // (d need not be unit).
  double pdf(const Vec3& d) const;
  // The same for the direction seen at image point (x, y) (from Layout::image_point), for
  // callers that also look the pixel up.
  double pdf_at(double x, double y) const;
  // Lat-long maps only: the same for any direction in pixel (i, j) (constant over the pixel):
  // Y / the part's ∑ Y · Ω. 0 outside the image.
  double latlong_pdf(int i, int j) const {
    if (i < 0 || j < 0 || i >= w_ || j >= h_) return 0.0;
    const double y = luminance(static_cast<std::size_t>(j) * w_ + i);
    return y * (y > split_ ? inv_bright_total_ : inv_total_);
  }

  // The probability with which sample() / sample_bright() actually pick pixel (i, j), read
  // back from the alias tables (O(w + h) or O(bright pixels): for tests). Equals
  // pixel_probability() up to the thresholds' float rounding.
  double realised_probability(int i, int j) const;

  // Bytes held by the tables; table_bytes() the same for a w × h lat-long map with n_bright
  // bright pixels (without building it).
  std::size_t memory_bytes() const;
  static std::size_t table_bytes(int w, int h, std::size_t n_bright);

  struct Alias {  // one outcome k of an alias table: k itself if the fraction < q, else alias
    float q;
    std::uint32_t alias;
  };
  struct RowAlias {
    double q;
    std::uint32_t alias;
  };

 private:
  // max(0, weights · rgb) of pixel o = j·w + i, 0 if not finite.
  double luminance(std::size_t o) const {
    const double y = wr_ * r_[o] + wg_ * g_[o] + wb_ * b_[o];
    return (std::isfinite(y) && y > 0) ? y : 0.0;
  }
  double point_density(int i, int j, double x, double y) const;  // 1/(A·J) or 1/Ω
  // A point of pixel (i, j) (a pixel of positive probability), uniform over its in-domain part.
  bool sample_in_pixel(int i, int j, double u3, double u4, EnvSample* s) const;
  const Layout& layout_;
  const float *r_, *g_, *b_;
  double wr_, wg_, wb_;
  int w_, h_;
  double split_;
  double total_ = 0, bright_total_ = 0, inv_total_ = 0, inv_bright_total_ = 0;
  std::vector<std::uint64_t> bright_;  // bright pixels' indices j·w + i, increasing
  std::vector<Alias> bright_alias_;    // their alias table, in the same order
  std::vector<Alias> rows_;            // w × h: each row's alias table over its pixels
  std::vector<RowAlias> marginal_;     // h: the alias table over the rows
  std::vector<double> band_z_;         // lat-long: sin(elevation) of the h + 1 row edges
  std::vector<double> col_cs_;         // lat-long: cos φ, sin φ of the w column left edges
};

// The luminance above which a map is worth splitting (see above): the brightest pixels that
// together cover at most 0.1 % of the sphere (12.6 msr, a cap of 3.6° radius: a sun and its
// aureole, not a sky), only those at least 16 × the map's mean luminance, and only if they hold
// at least 10 % of ∑ Y·Ω (less is not worth a second shadow ray). HUGE_VAL when the map is not
// worth splitting (a uniform or overcast sky, a cut map). Resolution: 1/16 stop.
double bright_threshold(const Image& img, const Layout& layout, const std::array<double, 3>& weights);

// Jacobian |∂d/∂x × ∂d/∂y| (sr per square pixel) of a layout at image point (x, y) inside pixel
// (i, j): central differences kept inside the pixel. 0 when the point is outside the domain.
double layout_jacobian(const Layout& layout, int i, int j, double x, double y);

}  // namespace probe
