#include "probe/colour/preview.h"

#include "colour/ocio_support.h"
#include "probe/colour/colorspace.h"
#include "probe/core/error.h"
#include "probe/io/oiio_plugin.h"

#include <algorithm>
#include <cmath>

namespace probe {
namespace {

constexpr double kMidGrey = 0.18;
constexpr std::size_t kMaxExposureSamples = std::size_t{1} << 20;
// Why: +Inf (an overflowed sun) must show as white, but Inf through the display matrix's
// negative coefficients gives Inf − Inf = NaN; a large finite value saturates instead.
constexpr float kBrightest = 1e30f;

std::string views_of(const OCIO::Config& config, const std::string& display) {
  std::string views;
  for (int i = 0; i < config.getNumViews(display.c_str()); ++i)
    views += std::string(i ? ", " : "") + config.getView(display.c_str(), i);
  return views;
}

std::string displays_of(const OCIO::Config& config) {
  std::string displays;
  for (int i = 0; i < config.getNumDisplays(); ++i)
    displays += std::string(i ? ", " : "") + config.getDisplay(i);
  return displays;
}

// The view to use, checked against the config (OCIO's own message would not list choices).
std::string checked_view(const OCIO::Config& config, const PreviewOptions& opt) {
  const char* display = opt.display.c_str();
  if (config.getNumViews(display) == 0)
    throw UsageError("unknown display \"" + opt.display + "\"; the OCIO config has: " +
                     displays_of(config));
  if (opt.view.empty()) return config.getDefaultView(display);
  for (int i = 0; i < config.getNumViews(display); ++i)
    if (opt.view == config.getView(display, i)) return opt.view;
  throw UsageError("unknown view \"" + opt.view + "\" of display \"" + opt.display +
                   "\"; it has: " + views_of(config, opt.display));
}

OCIO::ConstCPUProcessorRcPtr display_processor(const PreviewOptions& opt) {
  const auto config = ocio_config();
  const auto src = find_colorspace(*config, opt.colorspace);
  const std::string view = checked_view(*config, opt);
  auto transform = OCIO::DisplayViewTransform::Create();
  transform->setSrc(src->getName());
  transform->setDisplay(opt.display.c_str());
  transform->setView(view.c_str());
  return with_ocio_errors(
      [&] { return config->getProcessor(transform)->getDefaultCPUProcessor(); });
}

float exposed(float v, float scale) {
  const float x = v * scale;
  if (!(x > 0.0f)) return 0.0f;  // NaN and negative
  return std::min(x, kBrightest);
}

std::uint8_t to_8bit(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}

}  // namespace

double auto_exposure_ev(const Image& img, const std::string& colorspace) {
  const auto w = luminance_weights(colorspace);
  const std::size_t n = img.pixel_count();
  const std::size_t step =
      std::max<std::size_t>(1, (n + kMaxExposureSamples - 1) / kMaxExposureSamples);
  std::vector<float> lum;
  lum.reserve(n / step + 1);
  for (std::size_t i = 0; i < n; i += step) {
    const double y = w[0] * std::max(0.0f, img.plane(0)[i]) +
                     w[1] * std::max(0.0f, img.plane(1)[i]) +
                     w[2] * std::max(0.0f, img.plane(2)[i]);
    if (std::isfinite(y) && y > 0) lum.push_back(static_cast<float>(y));
  }
  if (lum.empty()) return 0.0;
  const auto mid = lum.begin() + static_cast<std::ptrdiff_t>(lum.size() / 2);
  std::nth_element(lum.begin(), mid, lum.end());
  return std::log2(kMidGrey / *mid);
}

std::vector<std::uint8_t> render_preview(const Image& img, const PreviewOptions& opt) {
  const auto cpu = display_processor(opt);
  const double ev =
      opt.exposure_ev + (opt.auto_exposure ? auto_exposure_ev(img, opt.colorspace) : 0.0);
  // Why a plain scale: 2^EV on scene-linear values is what an OCIO ExposureContrastTransform
  // (linear style) does, and it costs nothing while copying into the processor's buffer.
  const float scale = static_cast<float>(std::exp2(ev));
  const int w = img.width();
  std::vector<std::uint8_t> rgb(img.pixel_count() * 3);
  parallel_row_strips(img.height(), opt.threads, [&](int y0, int y1) {
    const std::size_t first = static_cast<std::size_t>(y0) * w;
    const std::size_t count = static_cast<std::size_t>(y1 - y0) * w;
    std::vector<float> strip(count * 3);
    for (int c = 0; c < 3; ++c) {
      const float* plane = img.plane(c) + first;
      for (std::size_t i = 0; i < count; ++i) strip[i * 3 + c] = exposed(plane[i], scale);
    }
    OCIO::PackedImageDesc desc(strip.data(), w, y1 - y0, 3);
    cpu->apply(desc);
    for (std::size_t i = 0; i < count * 3; ++i) rgb[first * 3 + i] = to_8bit(strip[i]);
  });
  return rgb;
}

void write_preview(const std::string& path, const Image& img, const PreviewOptions& opt) {
  const auto rgb = render_preview(img, opt);
  format_plugin().write_8bit(path, img.width(), img.height(), rgb.data());
}

}  // namespace probe
