#include "probe/capture/capture_stamp.h"

#include "probe/core/error.h"
#include "probe/core/image.h"
#include "probe/io/image_io.h"
#include "probe/capture/instant.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace probe {
namespace {

class CaptureMetadata : public probe::testing::TempDirTest {};

Image small_image() {
  Image img(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) img.at(c, x, y) = 1.0f + x + y;
  return img;
}

void expect_same_instant(const UtcInstant& a, const UtcInstant& b) {
  EXPECT_EQ(a.year, b.year);
  EXPECT_EQ(a.month, b.month);
  EXPECT_EQ(a.day, b.day);
  EXPECT_EQ(a.hour, b.hour);
  EXPECT_EQ(a.minute, b.minute);
  EXPECT_DOUBLE_EQ(a.second, b.second);
}

TEST_F(CaptureMetadata, OpenExrConventionAndSign) {
  // OpenEXR (ImfStandardAttributes.h): "UTC == local time + utcOffset". 08:00 EDT is 12:00 UTC,
  // so utcOffset is +14400; 12:00 MSK is 09:00 UTC, so −10800.
  ImageMeta ny, msk;
  ASSERT_TRUE(set_capture_metadata(parse_time("2024-06-01T08:00:00-04:00"), 40.7, -74.0, std::nullopt, &ny));
  EXPECT_EQ(ny.extra.at("capDate"), "2024:06:01 08:00:00");
  EXPECT_EQ(ny.extra.at("utcOffset"), "14400");
  EXPECT_EQ(ny.extra.at("GMT"), "2024:06:01 12:00:00");
  EXPECT_EQ(ny.extra.at("CAPDATE"), "2024:06:01 08:00:00");
  EXPECT_EQ(ny.extra.at("LATLONG"), "40.700000 -74.000000");  // Radiance: east positive
  EXPECT_EQ(ny.extra.count("altitude"), 0u);  // unknown: not written as 0
  ASSERT_TRUE(set_capture_metadata(parse_time("2024-06-01T12:00", "Europe/Moscow"), 53.27, 34.32, 180.0, &msk));
  EXPECT_EQ(msk.extra.at("capDate"), "2024:06:01 12:00:00");
  EXPECT_EQ(msk.extra.at("utcOffset"), "-10800");
  EXPECT_EQ(msk.extra.at("altitude"), "180.00");
}

TEST_F(CaptureMetadata, RoundTripsThroughExrAndRadiance) {
  const ParsedTime t = parse_time("2024-06-01T12:00:00", "Europe/Moscow");
  for (const char* ext : {".exr", ".hdr"}) {
    Image img = small_image();
    ASSERT_TRUE(set_capture_metadata(t, 53.27096, 34.32143, 180.0, &img.meta));
    const std::string file = path(std::string("c") + ext);
    write_image(file, img, WriteOptions{});
    const Image back = read_image(file, ReadOptions{});
    const auto c = capture_time(back.meta);
    ASSERT_TRUE(c) << ext;
    EXPECT_EQ(c->source, std::string(ext) == ".exr" ? "capDate+utcOffset" : "GMT") << ext;
    expect_same_instant(c->time.utc, t.utc);
    EXPECT_EQ(format_iso8601(c->time.utc), "2024-06-01T09:00:00Z");
    EXPECT_DOUBLE_EQ(c->time.utc_offset_s, 10800.0) << ext;
  }
  // The EXR place: 32-bit floats, so within 4e-6° (a float's spacing at 53 is 3.8e-6).
  Image img = small_image();
  set_capture_metadata(t, 53.27096, 34.32143, 180.0, &img.meta);
  write_image(path("p.exr"), img, WriteOptions{});
  const Image back = read_image(path("p.exr"), ReadOptions{});
  EXPECT_NEAR(std::stod(back.meta.extra.at("latitude")), 53.27096, 4e-6);
  EXPECT_NEAR(std::stod(back.meta.extra.at("longitude")), 34.32143, 4e-6);
  EXPECT_NEAR(std::stod(back.meta.extra.at("altitude")), 180.0, 1e-9);
}

TEST_F(CaptureMetadata, WholeMinutesStayWholeMinutes) {
  // Regression: 14:30 MSK was written "14:29:59" (the Julian day held 29:59.99998, truncated).
  for (const char* t : {"2024-06-01T14:30", "2024-06-01T00:00", "2023-12-31T23:59", "2024-03-31T07:07"}) {
    ImageMeta m;
    ASSERT_TRUE(set_capture_metadata(parse_time(t, "Europe/Moscow"), 53.27, 34.32, std::nullopt, &m));
    std::string want = t;
    want = want.substr(0, 4) + ":" + want.substr(5, 2) + ":" + want.substr(8, 2) + " " + want.substr(11) + ":00";
    EXPECT_EQ(m.extra.at("capDate"), want) << t;
  }
}

TEST_F(CaptureMetadata, RoundsToTheWholeSecondAcrossTheDate) {
  ImageMeta m;
  ASSERT_TRUE(set_capture_metadata(parse_time("2024-12-31T23:59:59.7Z"), 0, 0, std::nullopt, &m));
  EXPECT_EQ(m.extra.at("capDate"), "2025:01:01 00:00:00");
  EXPECT_EQ(m.extra.at("utcOffset"), "0");
  // A leap second is the next day's first second on the attributes' clock (they cannot say :60).
  ImageMeta leap;
  ASSERT_TRUE(set_capture_metadata(parse_time("2016-12-31T23:59:60Z"), 0, 0, std::nullopt, &leap));
  EXPECT_EQ(leap.extra.at("GMT"), "2017:01:01 00:00:00");
}

TEST_F(CaptureMetadata, YearsTheDateCannotHold) {
  ParsedTime t;
  t.utc.year = -500;
  ImageMeta m;
  EXPECT_FALSE(set_capture_metadata(t, 10, 20, std::nullopt, &m));
  EXPECT_EQ(m.extra.count("capDate"), 0u);
  EXPECT_EQ(m.extra.at("latitude"), "10.000000");  // the place is still recorded
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(set_capture_metadata(ParsedTime{}, nan, 0, std::nullopt, &m), UsageError);
}

}  // namespace
}  // namespace probe
