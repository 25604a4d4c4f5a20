#include "probe/colour/preview.h"

#include "probe/core/error.h"
#include "probe/io/oiio_plugin.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

namespace probe {
namespace {

namespace fs = std::filesystem;

class Preview : public ::testing::Test {
 protected:
  void SetUp() override { ::unsetenv("OCIO"); }  // pin the shipped config (colorspace_test.cpp)
};

Image flat(int w, int h, float value) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i) img.plane(c)[i] = value;
  return img;
}

TEST_F(Preview, MidGreyIsSrgbCode118) {
  // 0.18 linear → sRGB 1.055·0.18^(1/2.4) − 0.055 = 0.46136 → 117.65 → 118.
  const auto rgb = render_preview(flat(3, 2, 0.18f), PreviewOptions{});
  ASSERT_EQ(rgb.size(), 3u * 2 * 3);
  for (auto v : rgb) EXPECT_EQ(v, 118);
}

TEST_F(Preview, ExposureDoublesPerStop) {
  PreviewOptions opt;
  opt.exposure_ev = 1.0;  // 0.09 · 2 = 0.18
  for (auto v : render_preview(flat(2, 2, 0.09f), opt)) EXPECT_EQ(v, 118);
}

TEST_F(Preview, AutoExposureMapsTheMedianToMidGrey) {
  Image img = flat(5, 1, 0.72f);  // median 0.72 → −2 EV
  img.at(0, 0, 0) = img.at(1, 0, 0) = img.at(2, 0, 0) = 1e6f;  // a sun does not move the median
  EXPECT_NEAR(auto_exposure_ev(img, "lin_rec709"), -2.0, 1e-6);  // float32 luminance sums
  PreviewOptions opt;
  opt.auto_exposure = true;
  const auto rgb = render_preview(img, opt);
  EXPECT_EQ(rgb[3], 118);
  EXPECT_EQ(rgb[0], 255);
}

TEST_F(Preview, BadValuesShowAsBlackAndInfinityAsWhite) {
  Image img = flat(4, 1, 0.18f);
  for (int c = 0; c < 3; ++c) {
    img.at(c, 0, 0) = std::numeric_limits<float>::quiet_NaN();
    img.at(c, 1, 0) = -5.0f;
    img.at(c, 2, 0) = std::numeric_limits<float>::infinity();
  }
  const auto rgb = render_preview(img, PreviewOptions{});
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(rgb[0 * 3 + c], 0);
    EXPECT_EQ(rgb[1 * 3 + c], 0);
    EXPECT_EQ(rgb[2 * 3 + c], 255);
    EXPECT_EQ(rgb[3 * 3 + c], 118);
  }
}

TEST_F(Preview, UnknownDisplayOrViewIsUsageError) {
  PreviewOptions opt;
  opt.display = "Cinema";
  EXPECT_THROW(render_preview(flat(1, 1, 1.0f), opt), UsageError);
  opt.display = "sRGB";
  opt.view = "Filmic";
  EXPECT_THROW(render_preview(flat(1, 1, 1.0f), opt), UsageError);
  opt.view = "Standard";
  EXPECT_NO_THROW(render_preview(flat(1, 1, 1.0f), opt));
}

TEST_F(Preview, WrittenPngReadsBack) {
  Image img(8, 70);  // more than one strip
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      for (int c = 0; c < 3; ++c) img.at(c, x, y) = 0.01f * (x + 1) * (y + 1) * (c + 1);
  const std::string file = (fs::path(probe::testing::test_dir()) / "preview.png").string();
  write_preview(file, img, PreviewOptions{});
  const auto rgb = render_preview(img, PreviewOptions{});
  const auto src = format_plugin().open(file, -1);
  const Image back = read_all(*src);
  ASSERT_EQ(back.width(), 8);
  ASSERT_EQ(back.height(), 70);
  EXPECT_EQ(back.meta.pixel_type, "uint8");
  for (int y = 0; y < back.height(); ++y)
    for (int x = 0; x < back.width(); ++x)
      for (int c = 0; c < 3; ++c)
        // Codes, not floats: OIIO decodes v as v · (1/255) (oiio_plugin_test.cpp).
        ASSERT_EQ(std::lround(back.at(c, x, y) * 255.0f),
                  rgb[(static_cast<std::size_t>(y) * 8 + x) * 3 + c]);
}

}  // namespace
}  // namespace probe
