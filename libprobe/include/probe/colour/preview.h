// 8-bit display previews of a scene-linear probe through the OCIO config's display/view
// transform (docs/architecture.md: previews go through OpenColorIO; writing them needs the OIIO
// plugin).
#pragma once

#include "probe/core/image.h"

#include <cstdint>
#include <string>
#include <vector>

namespace probe {

struct PreviewOptions {
  double exposure_ev = 0;      // stops (2^EV scale of the scene-linear values), after auto
  bool auto_exposure = false;  // first scale so the median luminance maps to 0.18
  std::string display = "sRGB";            // OCIO display
  std::string view;                        // OCIO view; empty: the display's default view
  std::string colorspace = "lin_rec709";   // OCIO colour space of the pixel values
  int threads = 0;                         // 0: one per core
};

// The exposure (stops) that maps the median luminance of img's pixels to 0.18 (mid grey).
// The median is per pixel, not weighted by solid angle, over pixels with finite, positive
// luminance (masked black corners do not count), from a regular subsample of at most 2^20
// pixels. 0 when no pixel qualifies. Luminance uses luminance_weights(colorspace).
double auto_exposure_ev(const Image& img, const std::string& colorspace);

// img as interleaved 8-bit RGB, row 0 at the top (width × height × 3 bytes): each value scaled
// by 2^(auto + exposure_ev), then the display/view transform, clipped to [0, 1] and rounded.
// NaN and negative values show as 0, +Inf as display white. Throws UsageError for an unknown
// colour space, display or view (listing what the config has).
std::vector<std::uint8_t> render_preview(const Image& img, const PreviewOptions& opt);

// render_preview written to exactly path (PNG, JPEG at quality 90, ... by extension) through
// the OpenImageIO plugin; the caller makes it atomic (AtomicOutput). Errors as
// FormatPlugin::write_8bit and format_plugin().
void write_preview(const std::string& path, const Image& img, const PreviewOptions& opt);

}  // namespace probe
