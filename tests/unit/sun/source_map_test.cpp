// SourceMapBuilder (extract.h): the source search on the sparse map gives exactly the dense
// map's results whenever the map covers the search, and says so when it does not.
#include "probe/sun/extract.h"

#include "probe/colour/colorspace.h"
#include "probe/io/image_io.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/range.h"
#include "probe/sky/daylight.h"
#include "probe/sky/sky_model.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include "shared_probe.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr double kK = 179.0;
const std::array<double, 3> kW = luminance_weights(Chromaticities{});

Image sunny_sky(int width, double azimuth_deg, double elevation_deg) {
  Layout layout(LayoutKind::kLatLong, width, width / 2);
  const Vec3 sun = direction_from_deg(azimuth_deg, elevation_deg);
  const IesDaylight day = ies_daylight(IesSky::kClear, elevation_deg * kDeg);
  SkyRenderSpec r;
  r.sky = SkySpec::cie_standard(12);
  r.sun_direction = sun;
  r.zenith_luminance_nits = SkyModel(r.sky, sun).zenith_for_horizontal(day.sky_horizontal_lux);
  r.sun_direct_normal_lux = day.direct_normal_lux;
  r.sun_angular_radius_rad = 0.2665 * kDeg;
  r.nits_per_unit = kK;
  Image img;
  render_sky(layout, r, &img);
  return img;
}

DefectReport defects_of(const Image& img, const Layout& layout) {
  RangeAnalysis a(layout, kW);
  a.add_rows(0, img.height(), img.plane(0), img.plane(1), img.plane(2));
  return a.finish(kK).defects;
}

// Streams img in strips of `strip` rows into a builder with `budget` pixels, and into a dense
// map, and runs the search on both. expect: 1 the sparse map must cover the search, 0 it must
// not, −1 either (when it does, the results must still be the dense map's).
void compare(const Image& img, std::size_t budget, int strip, int expect) {
  const Layout layout(LayoutKind::kLatLong, img.width(), img.height());
  const DefectReport d = defects_of(img, layout);
  SourceMapBuilder builder(layout, kW, true, budget);
  LuminanceMap dense;
  const std::size_t w = static_cast<std::size_t>(img.width());
  for (int y0 = 0; y0 < img.height(); y0 += strip) {
    const int n = std::min(strip, img.height() - y0);
    const std::size_t off = static_cast<std::size_t>(y0) * w;
    builder.add_rows(y0, n, img.plane(0) + off, img.plane(1) + off, img.plane(2) + off);
    luminance_rows(layout, kW, y0, n, img.plane(0) + off, img.plane(1) + off, img.plane(2) + off, &dense, true);
  }
  const LuminanceMap sparse = builder.finish();
  ASSERT_TRUE(sparse.sparse);
  ExtractOptions o;
  o.nits_per_unit = kK;
  const ExtractResult a = analyse_sources(dense, layout, kW, d, o);
  const ExtractResult b = analyse_sources(sparse, layout, kW, d, o);
  ASSERT_FALSE(a.map_incomplete);
  if (expect == 0) {
    EXPECT_TRUE(b.map_incomplete) << "budget " << budget;
    return;
  }
  if (expect < 0 && b.map_incomplete) return;
  ASSERT_FALSE(b.map_incomplete) << "budget " << budget;
  EXPECT_EQ(sparse.up_units, dense.up_units);
  EXPECT_EQ(sparse.down_units, dense.down_units);
  EXPECT_EQ(sparse.seg_sum_l, dense.seg_sum_l);
  EXPECT_EQ(sparse.seg_sum_omega, dense.seg_sum_omega);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    EXPECT_EQ(a.segments[s].level_nits, b.segments[s].level_nits) << s;
    EXPECT_EQ(a.segments[s].mean_nits, b.segments[s].mean_nits) << s;
  }
  EXPECT_EQ(a.regions_found, b.regions_found);
  EXPECT_EQ(a.sun_sky_ratio, b.sun_sky_ratio);
  EXPECT_EQ(a.sky_horizontal_lux_after, b.sky_horizontal_lux_after);
  EXPECT_EQ(a.lights_horizontal_lux, b.lights_horizontal_lux);
  ASSERT_EQ(a.sources.size(), b.sources.size());
  for (std::size_t n = 0; n < a.sources.size(); ++n) {
    const CutSource &x = a.sources[n], &y = b.sources[n];
    EXPECT_EQ(x.pixels, y.pixels) << n;
    EXPECT_EQ(x.light.kind, y.light.kind) << n;
    EXPECT_EQ(x.light.illuminance_lux, y.light.illuminance_lux) << n;
    EXPECT_EQ(x.light.rgb_irradiance, y.light.rgb_irradiance) << n;
    EXPECT_EQ(x.light.azimuth_deg, y.light.azimuth_deg) << n;
    EXPECT_EQ(x.light.elevation_deg, y.light.elevation_deg) << n;
    EXPECT_EQ(x.spread_deg, y.spread_deg) << n;
    EXPECT_EQ(x.light.extra.dump(), y.light.extra.dump()) << n;
  }
}

TEST(SourceMap, SparseSearchMatchesTheDenseMap) {
  const Image img = sunny_sky(1024, 33.0, 40.0);
  compare(img, std::size_t{1} << 30, 64, 1);  // every tile kept
  compare(img, 20000, 37, 1);                 // the level rises, still under T_min
  compare(img, 4000, 16, 1);
}

TEST(SourceMap, SunNearTheSeamAndThePole) {
  compare(sunny_sky(1024, 179.9, 40.0), 4000, 50, 1);
  compare(sunny_sky(1024, -179.9, 88.0), 20000, 50, 1);
  compare(sunny_sky(1024, -179.9, 88.0), 4000, 50, -1);
}

TEST(SourceMap, TooSmallABudgetIsReported) {
  const Image img = sunny_sky(512, 33.0, 40.0);
  compare(img, 256, 64, 0);  // one tile: the level rises above the sun's T_min
}

// The search on luminance alone (probe-range) takes a source's colour from the chroma codes; the
// search on the image (probe-sun-extract) from the pixels. They must agree to the codes'
// rounding: 1/64 of an octave (1.1 %) a pixel, plus what the fill's colour adds to the image's
// figure (the removed light is the pixel less the sky behind it; the sun stands ~10⁴× above it).
TEST(SourceMap, ColoursFromTheCodesAreTheImages) {
  for (const double azimuth : {33.0, -120.0}) {
    const Image img = sunny_sky(1024, azimuth, 25.0);
    const Layout layout(LayoutKind::kLatLong, img.width(), img.height());
    const DefectReport d = defects_of(img, layout);
    LuminanceMap map;
    luminance_rows(layout, kW, 0, img.height(), img.plane(0), img.plane(1), img.plane(2), &map, true);
    ExtractOptions o;
    o.nits_per_unit = kK;
    const ExtractResult from_codes = analyse_sources(map, layout, kW, d, o);
    Image copy = img;
    const ExtractResult from_image = extract_sources(&copy, layout, kW, d, o, false);
    ASSERT_EQ(from_codes.sources.size(), 1u);
    ASSERT_EQ(from_image.sources.size(), 1u);
    const auto& a = from_codes.sources[0].light.rgb_irradiance;
    const auto& b = from_image.sources[0].light.rgb_irradiance;
    EXPECT_NEAR(a[2] / a[0], b[2] / b[0], 0.012 * b[2] / b[0]) << azimuth;
    EXPECT_NEAR(a[1] / a[0], b[1] / b[0], 0.012 * b[1] / b[0]) << azimuth;
  }
}

TEST(SourceMap, RealProbesMatchTheDenseMap) {
  for (const std::string& name : {std::string("rooitou_park_1k.hdr"), std::string("venice_sunset_1k.hdr"),
                                   std::string("kiara_1_dawn_1k.hdr"), std::string("lebombo_1k.hdr")}) {
    const std::string path = name == "rooitou_park_1k.hdr" ? testing::sample_probe() : testing::shared_probe(name);
    if (!std::filesystem::exists(path)) continue;
    SCOPED_TRACE(name);
    const Image img = read_image(path, ReadOptions{});
    compare(img, std::size_t{1} << 30, 64, 1);
    for (std::size_t budget : {100000, 30000, 10000}) compare(img, budget, 29, name == "rooitou_park_1k.hdr" && budget >= 30000 ? 1 : -1);
  }
}

}  // namespace
}  // namespace probe
