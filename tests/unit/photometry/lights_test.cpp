#include "probe/photometry/lights.h"

#include "probe/core/error.h"
#include "probe/core/limits.h"
#include "probe/core/math.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace probe {
namespace {

// The example of docs/conventions.md, plus keys our model does not know.
const char* kExample = R"({
  "format": "probe-lights/1",
  "probe": {"file": "x.exr", "layout": "latlong", "width": 2048, "height": 1024,
            "nits_per_unit": 179.0, "nits_rule": "default-179", "orientation_deg": 0.0,
            "camera": "unknown-key"},
  "lights": [{
    "type": "directional", "kind": "sun",
    "azimuth_deg": 31.2, "elevation_deg": 40.1, "direction": [0.39, 0.64, -0.66],
    "illuminance_lux": 90000.0, "rgb_irradiance": [1.0, 0.98, 0.95],
    "solid_angle_sr": 6.8e-5, "angular_radius_deg": 0.27,
    "pixels": 7, "peak_nits": 1.3e9, "saturated": false, "reason": "compact, neutral"
  }],
  "horizontal_illuminance_lux": {"sky": 13000.0, "lights": 57800.0, "total": 70800.0},
  "history": [{"tool": "probe-sun-extract", "version": "0.1.0", "args": ["..."]}],
  "note": {"kept": true}
})";

TEST(Lights, DirectionMatchesDesignFormula) {
  // docs/conventions.md: d = (sin φ cos e, sin e, −cos φ cos e); the map centre looks along −Z.
  const Vec3 d = direction_from_deg(31.2, 40.1);
  EXPECT_NEAR(d.x, 0.3962, 1e-4);
  EXPECT_NEAR(d.y, 0.6441, 1e-4);
  EXPECT_NEAR(d.z, -0.6543, 1e-4);
  double az = 0, el = 0;
  azimuth_elevation_deg(Vec3(1, 0, 0), &az, &el);
  EXPECT_DOUBLE_EQ(az, 90.0);
  azimuth_elevation_deg(Vec3(0, 0, 1), &az, &el);
  EXPECT_DOUBLE_EQ(az, 180.0);
  azimuth_elevation_deg(Vec3(0, 1, 0), &az, &el);
  EXPECT_DOUBLE_EQ(el, 90.0);
}

TEST(Lights, ParsesTheDesignExampleAndKeepsUnknownKeys) {
  const LightsDocument doc = parse_lights(kExample, "x.json");
  ASSERT_EQ(doc.lights.size(), 1u);
  const Light& l = doc.lights[0];
  EXPECT_EQ(l.kind, "sun");
  EXPECT_NEAR(l.elevation_deg, 40.1, 0.5);  // re-derived from the two-decimal direction
  EXPECT_EQ(l.pixels, 7);
  EXPECT_EQ(l.extra["reason"], "compact, neutral");
  EXPECT_EQ(doc.probe.extra["camera"], "unknown-key");
  EXPECT_EQ(doc.extra["note"]["kept"], true);
  EXPECT_DOUBLE_EQ(*doc.sky_horizontal_lux, 13000.0);
  const LightsDocument back = parse_lights(dump_lights(doc), "y.json");
  EXPECT_EQ(back.lights[0].extra["reason"], "compact, neutral");
  EXPECT_EQ(back.extra["note"]["kept"], true);
  EXPECT_EQ(back.history.size(), 1u);
  EXPECT_NEAR(back.lights[0].horizontal_illuminance_lux(), 90000.0 * std::sin(l.elevation_deg * kPi / 180), 1e-6);
}

TEST(Lights, HistoryGrows) {
  LightsDocument doc = parse_lights(kExample, "x.json");
  doc.append_history("probe-compensate", {"--ratio", "4"}, {{"ratio", 4.0}});
  ASSERT_EQ(doc.history.size(), 2u);
  EXPECT_EQ(doc.history[1]["tool"], "probe-compensate");
  EXPECT_EQ(doc.history[1]["ratio"], 4.0);
}

TEST(Lights, BadDocumentsAreDataErrors) {
  EXPECT_THROW(parse_lights("not json", "a"), DataError);
  EXPECT_THROW(parse_lights("[]", "a"), DataError);
  EXPECT_THROW(parse_lights(R"({"format": "other/1"})", "a"), DataError);
  EXPECT_THROW(parse_lights(R"({"format": "probe-lights/1", "lights": [{"kind": "sun"}]})", "a"), DataError);
  EXPECT_THROW(parse_lights(R"({"format": "probe-lights/1", "lights": [{"direction": [0, 2, 0]}]})", "a"),
               DataError);
  // Regression guard: a direction whose sign disagrees with its angles is refused, not guessed.
  EXPECT_THROW(parse_lights(R"({"format": "probe-lights/1", "lights": [{"direction": [0, 0, 1],
               "azimuth_deg": 0, "elevation_deg": 0}]})", "a"), DataError);
  EXPECT_THROW(parse_lights(R"({"format": "probe-lights/1", "lights": [{"elevation_deg": "high", "azimuth_deg": 0}]})", "a"),
               DataError);
}

TEST(Lights, FilesAreWrittenAtomicallyAndRead) {
  const std::string dir = probe::testing::test_dir();
  const LightsDocument doc = parse_lights(kExample, "x.json");
  write_lights(dir + "/l.json", doc);
  EXPECT_EQ(read_lights(dir + "/l.json").lights.size(), 1u);
  try {
    read_lights(dir + "/missing.json");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitNoInput);
  }
  try {
    write_lights("/nonexistent-probe-dir/l.json", doc);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
  }
}

// Regression: 70,000 levels of nesting overflowed the stack in the recursive copy of a value.
TEST(Lights, DeepNestingIsRefusedAtAnyLevel) {
  const std::string deep = std::string(70000, '[') + std::string(70000, ']');
  for (const std::string& text :
       {deep, R"({"format": "probe-lights/1", "lights": [{"elevation_deg": 30, "x": )" + deep + "}]}",
        R"({"format": "probe-lights/1", "probe": {"x": )" + deep + "}}"}) {
    try {
      parse_lights(text, "d.json");
      FAIL() << "accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("nested deeper than the limit of 64 levels"), std::string::npos);
    }
  }
  // 64 levels are fine (kMaxJsonDepth), brackets inside strings are not nesting.
  const std::string ok = R"({"format": "probe-lights/1", "lights": [], "x": )" + std::string(62, '[') +
                         "\"[[[[[[[[\"" + std::string(62, ']') + "}";
  EXPECT_NO_THROW(parse_lights(ok, "ok.json"));
}

TEST(Lights, TooManyLightsAreRefused) {
  std::string text = R"({"format": "probe-lights/1", "lights": [)";
  for (std::size_t n = 0; n <= kMaxLights; ++n) text += std::string(n ? "," : "") + R"({"elevation_deg": 30})";
  text += "]}";
  EXPECT_THROW(parse_lights(text, "many.json"), DataError);
}

// Regression: 1e308 and negative irradiances became Inf and negative pixels downstream.
TEST(Lights, ImpossibleValuesAreRefused) {
  for (const char* light : {R"("rgb_irradiance": [1e308, 1, 1])", R"("rgb_irradiance": [-1, 1, 1])",
                            R"("illuminance_lux": 1e21)", R"("illuminance_lux": -1)"}) {
    const std::string text =
        std::string(R"({"format": "probe-lights/1", "lights": [{"elevation_deg": 30, )") + light + "}]}";
    EXPECT_THROW(parse_lights(text, "x.json"), DataError) << light;
  }
  EXPECT_THROW(parse_lights(R"({"format": "probe-lights/1", "probe": {"nits_per_unit": 0}, "lights": []})", "x"),
               DataError);
  EXPECT_NO_THROW(parse_lights(
      R"({"format": "probe-lights/1", "lights": [{"elevation_deg": 30, "rgb_irradiance": [1e20, 0, 0]}]})", "x"));
  // Regression (found by the lights fuzz harness): elevation 99 was taken as azimuth -161,
  // elevation 81, and the rewritten document read back as other angles.
  for (const char* el : {"99", "-90.5"})
    EXPECT_THROW(parse_lights(std::string(R"({"format": "probe-lights/1", "lights": [{"elevation_deg": )") + el + "}]}", "x"),
                 DataError)
        << el;
  EXPECT_NO_THROW(parse_lights(R"({"format": "probe-lights/1", "lights": [{"elevation_deg": -90}]})", "x"));
}

// Regression: a file name with invalid UTF-8 made dump throw (exit 70).
TEST(Lights, InvalidUtf8IsReplacedWhenWritten) {
  LightsDocument doc;
  doc.probe.file = "bad\xff.exr";
  const std::string text = dump_lights(doc);
  EXPECT_NE(text.find("bad\xef\xbf\xbd.exr"), std::string::npos);
  EXPECT_EQ(parse_lights(text, "x").probe.file, "bad\xef\xbf\xbd.exr");
}

}  // namespace
}  // namespace probe
