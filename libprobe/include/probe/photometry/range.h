// Dynamic range, luminance statistics and capture-defect detection of a probe (the paper's §3),
// in one streaming pass. Luminance is accumulated in pixel units and scaled to cd/m² at the end,
// so nits-per-unit calibration (which needs the same pass) costs no second read.
#pragma once

#include "probe/io/image_io.h"
#include "probe/core/layout.h"
#include "probe/photometry/log_histogram.h"

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace probe {

// Solid-angle-weighted luminance statistics of a region, in cd/m².
struct LuminanceStats {
  double min = 0, max = 0, mean = 0;
  double min_positive = 0;         // smallest luminance above 0 (0 when none)
  double dynamic_range_floor1 = 1; // max(max, 1) / max(min, 1): the paper's definition
  double dynamic_range = 0;        // max / min_positive, unfloored (0 when no positive pixel)
  // Percentiles by solid angle, at kPercentiles.
  std::array<double, 5> percentiles{};
  double solid_angle_sr = 0;
};
inline constexpr std::array<double, 5> kPercentiles{0.01, 1.0, 50.0, 99.0, 99.99};

// What the pixels say about clipping and other capture defects.
struct DefectReport {
  double max_channel = 0;          // largest channel value (pixel units)
  // Neutral pixels (R = G = B to one half-float step) whose largest channel is within one
  // half-float step of max_channel: a saturated sensor gives the same code in every channel.
  std::uint64_t near_max_pixels = 0;
  bool plateau = false;            // near_max_pixels ≥ the plateau threshold
  bool neutral_peak = false;       // the brightest pixel has R = G = B (saturated white)
  std::uint64_t at_half_ceiling = 0;  // channel values ≥ 65504 in a half-float file
  std::uint64_t zero_pixels = 0;   // pixels whose three channels are exactly 0
  bool peak_in_sky = false;        // the brightest pixel lies in the upper hemisphere
  int peak_x = -1, peak_y = -1;    // where the brightest pixel (by luminance) is
  double peak_luminance = 0;       // its luminance (pixel units)
  bool clipped() const { return plateau || neutral_peak || at_half_ceiling > 0; }
};

struct RangeResult {
  LuminanceStats whole, sky;
  double horizontal_illuminance_lux = 0;  // upper hemisphere on an upward normal
  double downward_illuminance_lux = 0;    // lower hemisphere on a downward normal
  DefectReport defects;
};

class RangeAnalysis {
 public:
  // plateau_pixels: how many neutral pixels within one half-float step of the maximum make a
  // plateau. half_source: the file stores half floats, so 65504 is its ceiling.
  // statistics false: only the defects and the illuminance integrals (what a tool that cuts
  // the probe needs), without the luminance statistics' histograms — a third of the pass.
  RangeAnalysis(const Layout& layout, const std::array<double, 3>& weights, int plateau_pixels = 4,
                bool half_source = false, bool statistics = true);
  // Rows y0 … y0+n−1, in order. alongside, when given, is one more task of the same strip
  // (another pass over it, such as SourceMapBuilder's), run with the parts on the threads there
  // are, after them on one thread.
  void add_rows(int y0, int n, const float* r, const float* g, const float* b,
                const std::function<void()>& alongside = {});
  // The pass in kParts independent parts: 0 the luminance statistics, 1 the illuminance
  // integrals and the defects. Each keeps its own sums in pixel order, so the parts of a strip
  // may run on different threads at once and the results stay the same bits as one thread's.
  // add_rows runs them all (without statistics, part 1 only), on up to set_threads() threads
  // (default 1).
  static constexpr int kParts = 2;
  void add_rows_part(int part, int y0, int n, const float* r, const float* g, const float* b);
  void set_threads(int threads) { threads_ = threads; }
  // Horizontal illuminance of the upper hemisphere in pixel units (for --calibrate-lux).
  double horizontal_units() const { return up_; }
  RangeResult finish(double nits_per_unit) const;

 private:
  struct Region {
    LogHistogram hist;
    double min = 1e300, max = 0, min_positive = 1e300, sum_l = 0, sum_omega = 0;
    void add(long bin, double l, double omega);
    // n ≥ 1 pixels of one solid angle, pixel i's luminance l_at(i): add() for each in turn.
    template <typename Luminance>
    void add_row(int n, double omega, Luminance l_at);
    void merge(const Region& other);
    LuminanceStats stats(double k) const;
  };
  void note_channel_max(float m, bool is_neutral);
  // Row j of part `part` (range.cpp); Uniform: every pixel has the weights omega[0], up[0], down[0].
  template <bool Uniform>
  void add_row(int part, int j, const float* r, const float* g, const float* b, const double* omega,
               const double* up, const double* down);

  const Layout& layout_;
  std::array<double, 3> w_;
  int plateau_pixels_;
  bool half_source_;
  bool statistics_;
  int threads_ = 1;
  Region sky_, ground_;  // upper and lower hemisphere; the whole map is their merge
  double up_ = 0, down_ = 0;
  DefectReport d_;
  // Exact largest-channel values near the running maximum, with their counts (a few entries:
  // everything below one half-float step of the maximum is pruned).
  std::map<float, std::uint64_t> near_max_;
  float near_floor_ = 0.0f;  // max_channel − one half-float step
  bool peak_neutral_ = false;
};

// The half-float step (one unit in the last place) at magnitude v: 2^(floor(log2 v) − 10).
double half_step(double v);

}  // namespace probe
