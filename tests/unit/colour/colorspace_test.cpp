#include "probe/colour/colorspace.h"

#include "probe/core/error.h"

#include <OpenColorIO/OpenColorIO.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace probe {
namespace {

namespace OCIO = OCIO_NAMESPACE;

// Why unset $OCIO: these tests pin the shipped config; a developer's studio config would change
// every number. The config is loaded once per process, at its first use, after this.
class Colorspace : public ::testing::Test {
 protected:
  void SetUp() override { ::unsetenv("OCIO"); }
};

Chromaticities rec709() { return Chromaticities{}; }  // image.h's default: BT.709, D65

Chromaticities ap1() {
  Chromaticities c;
  c.red = {0.713, 0.293};
  c.green = {0.165, 0.830};
  c.blue = {0.128, 0.044};
  c.white = {0.32168, 0.33767};  // ACES white (SMPTE ST 2065-1)
  return c;
}

void expect_weights(const std::array<double, 3>& got, const std::array<double, 3>& want,
                    double tolerance) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tolerance) << "weight " << i;
}

TEST_F(Colorspace, Rec709WeightsFromPrimaries) {
  // Exact RP 177 derivation with BT.709's white (0.3127, 0.3290); 1e-7 = the 7 digits quoted.
  expect_weights(luminance_weights(rec709()), {0.2126390, 0.7151687, 0.0721923}, 1e-7);
}

TEST_F(Colorspace, Rec709WeightsOfTheSrgbTableWhite) {
  // The widely quoted 0.2126729, 0.7151522, 0.0721750 (Lindbloom; IEC 61966-2-1's matrix) come
  // from D65 given as XYZ (0.95047, 1, 1.08883), i.e. xy (0.312727, 0.329023), not from
  // BT.709's rounded xy: the 3e-5 gap to the test above is the white point, not the method.
  Chromaticities c = rec709();
  const double sum = 0.95047 + 1.0 + 1.08883;
  c.white = {0.95047 / sum, 1.0 / sum};
  expect_weights(luminance_weights(c), {0.2126729, 0.7151522, 0.0721750}, 1e-7);
}

TEST_F(Colorspace, AcesCgWeightsFromPrimaries) {
  // Published AP1 Y row (TB-2014-004 / ACEScg NPM), 7 digits.
  expect_weights(luminance_weights(ap1()), {0.2722287, 0.6740818, 0.0536895}, 1e-7);
}

TEST_F(Colorspace, DegenerateChromaticitiesAreBadData) {
  Chromaticities c = rec709();
  c.green = c.red;
  EXPECT_THROW(luminance_weights(c), DataError);
}

TEST_F(Colorspace, ShippedConfigValidates) {
  const std::string file = std::string(PROBE_REPO_DATA) + "/ocio/config.ocio";
  const auto config = OCIO::Config::CreateFromFile(file.c_str());
  EXPECT_NO_THROW(config->validate());
  for (const char* name :
       {"lin_rec709", "acescg", "aces2065-1", "lin_p3d65", "lin_rec2020", "cie_xyz_d65", "raw"})
    EXPECT_TRUE(config->getColorSpace(name)) << name;
  EXPECT_STREQ(config->getColorSpace("scene_linear")->getName(), "lin_rec709");
  EXPECT_STREQ(config->getDefaultView("sRGB"), "Standard");
}

TEST_F(Colorspace, ConfigPathHonoursOcioThenInstalledThenSource) {
  ::setenv("OCIO", "/somewhere/studio.ocio", 1);
  EXPECT_EQ(ocio_config_path(), "/somewhere/studio.ocio");
  ::unsetenv("OCIO");
  const std::string path = ocio_config_path();
  EXPECT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_NE(path.find("/ocio/config.ocio"), std::string::npos);
}

TEST_F(Colorspace, OcioRec709MatchesPrimaries) {
  // 1e-6: OCIO's CPU path runs in float32 (weights < 1, so ~6e-8 rounding).
  expect_weights(luminance_weights("lin_rec709"), luminance_weights(rec709()), 1e-6);
  // Aliases and roles resolve to the same space.
  expect_weights(luminance_weights("scene_linear"), luminance_weights(rec709()), 1e-6);
  expect_weights(luminance_weights("linear"), luminance_weights(rec709()), 1e-6);
}

TEST_F(Colorspace, OcioAcesCgIsTheBradfordAdaptedY) {
  // The config maps ACES white to D65 with a Bradford CAT (OCIO's built-in), which keeps white's
  // Y = 1 but not each primary's Y. The photometric (un-adapted) weights are the chromaticity
  // ones; OCIO gives the adapted ones, computed independently from AP1's NPM and the Bradford
  // matrix (exact rational arithmetic) — 1e-6 for float32 processing.
  const auto adapted = luminance_weights("acescg");
  expect_weights(adapted, {0.2676722, 0.6743400, 0.0579878}, 1e-6);
  const auto native = luminance_weights(ap1());
  EXPECT_NEAR(adapted[0] + adapted[1] + adapted[2], 1.0, 1e-6);
  EXPECT_NEAR(native[0] + native[1] + native[2], 1.0, 1e-12);
  // The size of the CAT's effect: up to 4.6e-3 per weight (blue), i.e. 8 % of blue's weight.
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::fabs(adapted[i] - native[i]), 5e-3);
}

TEST_F(Colorspace, UnknownNameListsTheKnownOnes) {
  try {
    luminance_weights("no_such_space");
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("lin_rec709"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("acescg"), std::string::npos) << e.what();
  }
}

TEST_F(Colorspace, DataSpaceHasNoLuminance) {
  EXPECT_THROW(luminance_weights("raw"), UsageError);
}

Image wide_range_image(int w, int h) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
      img.plane(c)[i] =
          static_cast<float>(std::pow(10.0, -3.0 + 8.0 * ((i * 7 + c * 3) % 97) / 96.0));
  return img;
}

TEST_F(Colorspace, Rec709ToAcesCgAndBackRoundTrips) {
  const Image original = wide_range_image(31, 200);  // several 64-row strips
  Image img = original;
  img.meta.chromaticities = rec709();
  convert_colorspace(img, "lin_rec709", "acescg");
  EXPECT_EQ(img.meta.colorspace, "acescg");
  EXPECT_FALSE(img.meta.chromaticities) << "stale primaries must not survive a conversion";
  convert_colorspace(img, "acescg", "lin_rec709", 3);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i) {
      const float want = original.plane(c)[i];
      // 1e-5 relative: two float32 3×3 products; inputs span 1e-3..1e5 and a channel can be
      // small next to the others, so the bound is on the pixel's largest channel.
      const float scale =
          std::max({original.plane(0)[i], original.plane(1)[i], original.plane(2)[i]});
      ASSERT_NEAR(img.plane(c)[i], want, 1e-5f * scale) << "channel " << c << " pixel " << i;
    }
}

TEST_F(Colorspace, NeutralStaysNeutralAcrossWhites) {
  // Rec.709 white (D65) becomes AP1 (1,1,1) (ACES white): the CAT maps white to white.
  Image img(1, 1);
  for (int c = 0; c < 3; ++c) img.at(c, 0, 0) = 2.0f;
  convert_colorspace(img, "lin_rec709", "acescg");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(c, 0, 0), 2.0f, 2e-5f);  // float32, |v| = 2
}

TEST_F(Colorspace, ThreadCountDoesNotChangeTheResult) {
  Image one = wide_range_image(17, 300);
  Image many = one;
  convert_colorspace(one, "lin_rec709", "lin_rec2020", 1);
  convert_colorspace(many, "lin_rec709", "lin_rec2020", 4);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < one.pixel_count(); ++i)
      ASSERT_EQ(one.plane(c)[i], many.plane(c)[i]);
}

}  // namespace
}  // namespace probe
