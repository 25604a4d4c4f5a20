// The Probe value and its one rule for what the image and the lights document say
// (probe/probe.h): every tool opens its probe through it, so these cases hold for all of them.
#include "probe/probe.h"

#include "probe/core/error.h"
#include "probe/io/image_io.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace probe {
namespace {

class ProbeTest : public testing::TempDirTest {
 protected:
  // A grey 16×8 lat-long map (value v), with the attributes asked for.
  std::string map(const std::string& name, float v, std::optional<double> nits, std::optional<double> orientation,
                  const std::string& lights_json = "") {
    Image img(16, 8);
    for (int ch = 0; ch < 3; ++ch)
      for (std::size_t i = 0; i < img.pixel_count(); ++i) img.plane(ch)[i] = v;
    img.meta.nits_per_unit = nits;
    img.meta.orientation_deg = orientation;
    img.meta.lights_json = lights_json;
    const std::string p = path(name);
    WriteOptions wo;
    wo.half = false;
    write_image(p, img, wo);
    return p;
  }
  // A lights document for a map of the given size, measured at `nits`, with one sun of 1000 lx.
  static LightsDocument doc(int w, int h, double nits, double orientation = 0.0) {
    LightsDocument d;
    d.probe.layout = "latlong";
    d.probe.width = w;
    d.probe.height = h;
    d.probe.nits_per_unit = nits;
    d.probe.nits_rule = "option";
    d.probe.orientation_deg = orientation;
    Light sun;
    sun.kind = "sun";
    sun.direction = Vec3(0, 1, 0);
    sun.elevation_deg = 90;
    sun.illuminance_lux = 1000;
    sun.rgb_irradiance = {1000 / nits, 1000 / nits, 1000 / nits};
    d.lights.push_back(sun);
    return d;
  }
  std::string lights_file(const std::string& name, const LightsDocument& d) {
    write_lights(path(name), d);
    return path(name);
  }
};

ProbeOptions with_lights(const std::string& file) {
  ProbeOptions o;
  o.lights_from = LightsFrom::kFileOrMap;
  o.lights_file = file;
  return o;
}

TEST_F(ProbeTest, LayoutWeightsAndOrientationFromTheFile) {
  const std::string m = map("m.exr", 1.0f, 100.0, 30.0);
  Probe p = open_probe(m, ProbeOptions{});
  EXPECT_EQ(p.layout->kind(), LayoutKind::kLatLong);
  EXPECT_EQ(p.width(), 16);
  EXPECT_DOUBLE_EQ(p.orientation_deg, 30.0);
  EXPECT_EQ(p.orientation_from, "file");
  EXPECT_FALSE(p.lights);
  settle_nits(&p, ProbeOptions{}, 1.0, Diagnostics{});
  EXPECT_DOUBLE_EQ(p.nits_per_unit(), 100.0);
  EXPECT_EQ(p.nits.rule, "file-probe:nitsPerUnit");
}

TEST_F(ProbeTest, TheOptionBeatsTheFileAndTheFileBeatsTheDocument) {
  const std::string l = lights_file("l.json", doc(16, 8, 50.0, 90.0));
  const std::string m = map("m.exr", 1.0f, std::nullopt, 30.0);
  ProbeOptions o = with_lights(l);
  EXPECT_DOUBLE_EQ(open_probe(m, o).orientation_deg, 30.0);  // the image's
  o.orientation_deg = 45.0;
  EXPECT_DOUBLE_EQ(open_probe(m, o).orientation_deg, 45.0);  // the option's
  const std::string bare = map("bare.exr", 1.0f, std::nullopt, std::nullopt);
  Probe p = open_probe(bare, with_lights(l));
  EXPECT_DOUBLE_EQ(p.orientation_deg, 90.0);  // the document's, when the image says nothing
  EXPECT_EQ(p.orientation_from, "lights");
}

TEST_F(ProbeTest, WithoutItsOwnAttributeTheMapTakesTheDocumentsNits) {
  // Why: the document records the calibration the extraction used (possibly --nits-per-unit);
  // a map written without probe:nitsPerUnit (a .hdr cut map) is the same calibration.
  const std::string l = lights_file("l.json", doc(16, 8, 50.0));
  const std::string m = map("m.exr", 1.0f, std::nullopt, std::nullopt);
  Probe p = open_probe(m, with_lights(l));
  settle_nits(&p, with_lights(l), 1.0, Diagnostics{});
  EXPECT_DOUBLE_EQ(p.nits_per_unit(), 50.0);
  EXPECT_EQ(p.nits.rule, "lights-document");
  EXPECT_DOUBLE_EQ(p.lights->lights[0].rgb_irradiance[0], 1000.0 / 50.0);  // untouched
}

TEST_F(ProbeTest, LightsMeasuredAtOtherNitsKeepTheirLuxInTheMapsUnits) {
  const std::string l = lights_file("l.json", doc(16, 8, 50.0));
  const std::string m = map("m.exr", 1.0f, 200.0, std::nullopt);
  Probe p = open_probe(m, with_lights(l));
  std::string warned;
  Diagnostics d;
  d.warn_fn = [&](const std::string& s) { warned = s; };
  settle_nits(&p, with_lights(l), 1.0, d);
  EXPECT_DOUBLE_EQ(p.nits_per_unit(), 200.0);
  // 1000 lx at 200 cd/m² per unit: 5 pixel units of irradiance.
  EXPECT_NEAR(p.lights->lights[0].rgb_irradiance[1] * 200.0, 1000.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.lights->probe.nits_per_unit, 200.0);
  EXPECT_NE(warned.find("lights rescaled"), std::string::npos) << warned;
}

TEST_F(ProbeTest, ALightsDocumentOfAnotherSizeIsRefused) {
  const std::string l = lights_file("l.json", doc(32, 16, 50.0));
  const std::string m = map("m.exr", 1.0f, 50.0, std::nullopt);
  try {
    open_probe(m, with_lights(l));
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.exit_code(), kExitData);
    EXPECT_NE(std::string(e.what()).find("the lights of another probe"), std::string::npos) << e.what();
  }
}

TEST_F(ProbeTest, TheMapsOwnLightsOnlyWhenTheToolTakesThem) {
  const std::string m = map("m.exr", 1.0f, 50.0, std::nullopt, dump_lights(doc(16, 8, 50.0)));
  EXPECT_FALSE(open_probe(m, ProbeOptions{}).lights);
  ProbeOptions o;
  o.lights_from = LightsFrom::kFileOrMap;
  Probe p = open_probe(m, o);
  ASSERT_TRUE(p.lights);
  EXPECT_EQ(p.lights_name, m + " (probe:lights)");
  o.lights_from = LightsFrom::kFile;
  EXPECT_FALSE(open_probe(m, o).lights);
}

TEST_F(ProbeTest, ReadOnceAndStampTheFacts) {
  const std::string m = map("m.exr", 2.0f, 50.0, 10.0);
  Probe p = open_probe(m, ProbeOptions{});
  long strips_rows = 0;
  read_probe(&p, [&](int, int n, const float*, const float*, const float*) { strips_rows += n; });
  EXPECT_EQ(strips_rows, 8);
  EXPECT_FLOAT_EQ(p.image.at(1, 3, 3), 2.0f);
  EXPECT_THROW(read_probe(&p), std::logic_error);
  settle_nits(&p, ProbeOptions{}, 1.0, Diagnostics{});
  ImageMeta out;
  stamp(p, &out);
  EXPECT_EQ(out.layout, "latlong");
  EXPECT_EQ(out.nits_per_unit, 50.0);
  EXPECT_EQ(out.orientation_deg, 10.0);
}

TEST_F(ProbeTest, ReadingReportsItsRowsToTheProgressSinkAndKeepsThePixels) {
  const std::string m = map("m.exr", 2.0f, 50.0, 10.0);
  ProbeOptions o;
  std::vector<std::int64_t> done;
  std::string label;
  o.progress = [&](const ProgressTick& t) {
    EXPECT_EQ(t.total, 8);
    EXPECT_STREQ(t.unit, "rows");
    label = t.label;
    done.push_back(t.done);
  };
  Probe p = open_probe(m, o);
  read_probe(&p);
  ASSERT_FALSE(done.empty());
  EXPECT_EQ(done.back(), 8);
  for (std::size_t i = 1; i < done.size(); ++i) EXPECT_LE(done[i - 1], done[i]);
  EXPECT_EQ(label, "reading m.exr");
  Probe q = open_probe(m, ProbeOptions{});
  read_probe(&q);
  for (int c = 0; c < 3; ++c)
    EXPECT_TRUE(std::equal(p.image.plane(c), p.image.plane(c) + p.image.pixel_count(), q.image.plane(c)));
}

TEST_F(ProbeTest, StreamingReportsUnderTheLabelGiven) {
  const std::string m = map("m.exr", 2.0f, 50.0, 10.0);
  ProbeOptions o;
  o.progress_label = "3/100 m.exr";
  std::int64_t last = 0;
  long rows = 0;
  o.progress = [&](const ProgressTick& t) {
    EXPECT_EQ(t.label, "3/100 m.exr");
    last = t.done;
  };
  Probe p = open_probe(m, o);
  stream_probe(&p, [&](int, int n, const float*, const float*, const float*) { rows += n; });
  EXPECT_EQ(rows, 8);
  EXPECT_EQ(last, 8);
  EXPECT_FALSE(p.read);  // streamed, not kept
}

TEST_F(ProbeTest, MapAndLightsFromStandardInputAtOnceIsAUsageError) {
  ProbeOptions o = with_lights("-");
  EXPECT_THROW(open_probe("-", o), UsageError);
}

}  // namespace
}  // namespace probe
