#include "probe/photometry/photometry.h"

#include "probe/colour/colorspace.h"
#include "probe/core/error.h"
#include "probe/core/number_format.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace probe {

NitsChoice choose_nits(const ImageMeta& meta, std::optional<double> option_nits,
                       std::optional<double> calibrate_lux, double horizontal_units) {
  if (option_nits && calibrate_lux)
    throw UsageError("--nits-per-unit and --calibrate-lux both set the scale: give one");
  NitsChoice c;
  if (option_nits) {
    if (!(*option_nits > 0.0) || !std::isfinite(*option_nits))
      throw UsageError("--nits-per-unit must be a positive number");
    c.nits_per_unit = *option_nits;
    c.rule = "option";
  } else if (calibrate_lux) {
    if (!(*calibrate_lux > 0.0) || !std::isfinite(*calibrate_lux))
      throw UsageError("--calibrate-lux must be a positive illuminance in lux");
    if (!(horizontal_units > 0.0))
      throw DataError("", "cannot calibrate: the upper hemisphere is black");
    c.nits_per_unit = *calibrate_lux / horizontal_units;
    c.rule = "calibrate-lux";
  } else if (meta.nits_per_unit && *meta.nits_per_unit > 0.0) {
    c.nits_per_unit = *meta.nits_per_unit;
    c.rule = "file-probe:nitsPerUnit";
  } else if (meta.white_luminance && *meta.white_luminance > 0.0) {
    c.nits_per_unit = *meta.white_luminance;
    c.rule = "exr-whiteLuminance";
  } else if (meta.radiance_exposure && *meta.radiance_exposure > 0.0) {
    // Why: Radiance stores radiance × EXPOSURE; its readers (pvalue -o, pextrem -o) divide by it
    // and then use 179 lm/W, so cd/m² = 179 · value / EXPOSURE (Radiance
    // src/common/color.h WHTEFFICACY; docs/conventions.md, Units).
    c.nits_per_unit = kRadianceEfficacy / *meta.radiance_exposure;
    c.rule = "radiance-exposure";
  }
  // Why: a tiny EXPOSURE (1e-320) or a near-black sky under --calibrate-lux makes an infinite
  // scale, which would turn every luminance into Inf and every report number into null.
  if (!(std::isfinite(c.nits_per_unit) && c.nits_per_unit > 0.0))
    throw DataError("", "the " + c.rule + " rule gives " + format_sig(c.nits_per_unit, 6) +
                            " cd/m² per unit, not a positive finite number");
  return c;
}

std::array<double, 3> probe_luminance_weights(const ImageMeta& meta,
                                              const std::optional<std::string>& colorspace,
                                              std::string* source) {
  auto say = [&](const std::string& s) {
    if (source) *source = s;
  };
  // Why: photometric luminance is the un-adapted Y of the space's own primaries; OCIO's route
  // to XYZ-D65 adds a chromatic adaptation for non-D65 spaces such as ACEScg (colorspace.h).
  if (colorspace) {
    say("--colorspace " + *colorspace);
    if (auto c = chromaticities_of(*colorspace)) return luminance_weights(*c);
    return luminance_weights(*colorspace);
  }
  if (meta.chromaticities) {
    say("file chromaticities");
    return luminance_weights(*meta.chromaticities);
  }
  if (meta.colorspace) {
    say("file colorspace " + *meta.colorspace);
    if (auto c = chromaticities_of(*meta.colorspace)) return luminance_weights(*c);
    return luminance_weights(*meta.colorspace);
  }
  say("default lin_rec709");
  return luminance_weights(Chromaticities{});
}

PhotometryPass::PhotometryPass(const Layout& layout, const std::array<double, 3>& weights,
                               std::optional<Vec3> normal)
    : layout_(layout), w_(weights), normal_dir_(normal) {
  if (normal_dir_) normal_dir_->normalize();
}

namespace {

// Σ over a row of w0·r + w1·g + w2·b, with four independent accumulators so the loop pipelines
// (a single chained double sum is latency-bound at ~4 cycles a pixel).
double row_luminance_sum(const float* r, const float* g, const float* b, int w,
                         const std::array<double, 3>& wt) {
  double acc[4] = {0, 0, 0, 0};
  int i = 0;
  for (; i + 4 <= w; i += 4)
    for (int q = 0; q < 4; ++q)
      acc[q] += wt[0] * r[i + q] + wt[1] * g[i + q] + wt[2] * b[i + q];
  for (; i < w; ++i) acc[0] += wt[0] * r[i] + wt[1] * g[i] + wt[2] * b[i];
  return (acc[0] + acc[1]) + (acc[2] + acc[3]);
}

}  // namespace

void PhotometryPass::add_rows(int y0, int n, const float* r, const float* g, const float* b,
                              const float* mask) {
  const int w = layout_.width();
  std::vector<double> omega(w), up(w), down(w);
  // Why a fast path: every pixel of a lat-long row has the same weights, so the row's integrals
  // are its luminance sum times them (the same numbers, summed in another order).
  const bool uniform_rows = layout_.kind() == LayoutKind::kLatLong && !mask && !normal_dir_;
  for (int k = 0; k < n; ++k) {
    const int j = y0 + k;
    const std::size_t o = static_cast<std::size_t>(k) * w;
    if (uniform_rows) {
      const double sum = row_luminance_sum(r + o, g + o, b + o, w, w_);
      const double om = layout_.solid_angle(0, j), u = layout_.up_weight(0, j), d = layout_.down_weight(0, j);
      up_ += sum * u;
      down_ += sum * d;
      sum_l_ += sum * om;
      sum_omega_ += om * w;
      if (u > d) {
        sum_l_up_ += sum * om;
        sum_omega_up_ += om * w;
      }
      continue;
    }
    layout_.row_weights(j, omega.data(), up.data(), down.data());
    double s_up = 0, s_down = 0, s_l = 0, s_o = 0, s_lu = 0, s_ou = 0, s_n = 0;
    for (int i = 0; i < w; ++i) {
      if (omega[i] <= 0.0) continue;
      if (mask && !(mask[o + i] > 0.0f)) continue;
      const double y = w_[0] * r[o + i] + w_[1] * g[o + i] + w_[2] * b[o + i];
      s_up += y * up[i];
      s_down += y * down[i];
      s_l += y * omega[i];
      s_o += omega[i];
      // Why: for means and ranges a pixel belongs to the upper hemisphere when most of its
      // cosine weight lies above the horizon (only pixels the horizon cuts have both); the
      // illuminance above uses the exact clipped weights instead.
      if (up[i] > down[i]) {
        s_lu += y * omega[i];
        s_ou += omega[i];
      }
      Vec3 d;
      if (normal_dir_ && layout_.direction(i + 0.5, j + 0.5, &d)) {
        const double c = normal_dir_->dot(d);
        if (c > 0.0) s_n += y * omega[i] * c;
      }
    }
    up_ += s_up;
    down_ += s_down;
    sum_l_ += s_l;
    sum_omega_ += s_o;
    sum_l_up_ += s_lu;
    sum_omega_up_ += s_ou;
    normal_ += s_n;
  }
}

PhotometryPass measure(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                       std::optional<Vec3> normal) {
  PhotometryPass pass(layout, weights, normal);
  pass.add_rows(0, img.height(), img.plane(0), img.plane(1), img.plane(2));
  return pass;
}

double excess_illuminance_in_cone(const Image& img, const Layout& layout, const std::array<double, 3>& w,
                                  const Vec3& d, double cone_deg) {
  const double cos_in = std::cos(cone_deg * kPi / 180.0);
  const double cos_out = std::cos(std::min(2.0 * cone_deg, 180.0) * kPi / 180.0);
  double in_l = 0.0, in_w = 0.0, ring_l = 0.0, ring_omega = 0.0;
  for (int j = 0; j < img.height(); ++j)
    for (int i = 0; i < img.width(); ++i) {
      Vec3 p;
      if (!layout.pixel_direction(i, j, &p)) continue;
      const double c = p.dot(d);
      if (c < cos_out) continue;
      const std::size_t n = static_cast<std::size_t>(j) * img.width() + i;
      const double y = w[0] * img.plane(0)[n] + w[1] * img.plane(1)[n] + w[2] * img.plane(2)[n];
      const double omega = layout.solid_angle(i, j);
      if (c >= cos_in) {
        in_l += y * omega * c;
        in_w += omega * c;
      } else {
        ring_l += y * omega;
        ring_omega += omega;
      }
    }
  const double ring = ring_omega > 0.0 ? ring_l / ring_omega : 0.0;
  return in_l - ring * in_w;
}

}  // namespace probe
