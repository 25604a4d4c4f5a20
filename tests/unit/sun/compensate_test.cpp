#include "probe/sun/compensate.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "reference_tsv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace probe {
namespace {

// IES RP-21 clear sky written out from IES RP-21-1984 eqs. (15), (19), (22), independently of
// daylight.cpp: E_dn = 127.5 klx · exp(−0.21 m) with the Kasten–Young air mass, and
// E_kh = 0.8 + 15.5 √sin α klx.
double rp21_clear_direct_normal_lux(double alpha_deg) {
  const double z = 90.0 - alpha_deg;
  const double m = 1.0 / (std::cos(z * kDeg) + 0.50572 * std::pow(96.07995 - z, -1.6364));
  return 127500.0 * std::exp(-0.21 * m);
}
double rp21_clear_sky_lux(double alpha_deg) { return 800.0 + 15500.0 * std::sqrt(std::sin(alpha_deg * kDeg)); }

// A document as probe-sun-extract writes it: one sun at elevation_deg giving ratio × the sky.
LightsDocument sun_document(double elevation_deg, double sky_lux, double ratio, bool calibrated = true) {
  LightsDocument doc;
  doc.probe.layout = "latlong";
  doc.probe.width = 1024;
  doc.probe.height = 512;
  doc.probe.nits_rule = calibrated ? "file-probe:nitsPerUnit" : "default-179";
  Light sun;
  sun.kind = "sun";
  sun.elevation_deg = elevation_deg;
  sun.azimuth_deg = 30.0;
  sun.direction = direction_from_deg(30.0, elevation_deg);
  sun.illuminance_lux = ratio * sky_lux / std::sin(elevation_deg * kDeg);
  const std::array<double, 3> colour{1.04, 1.0, 0.9};  // probe-sky's sun
  const double y = 0.2126 * colour[0] + 0.7152 * colour[1] + 0.0722 * colour[2];
  for (int c = 0; c < 3; ++c) sun.rgb_irradiance[c] = sun.illuminance_lux / 179.0 * colour[c] / y;
  sun.angular_radius_deg = 0.48;
  sun.extra["kind_reason"] = "strongest compact source above the horizon";
  sun.extra["spread_deg"] = 0.24;
  doc.lights.push_back(sun);
  Light lamp;
  lamp.kind = "bright-source";
  lamp.elevation_deg = 20.0;
  lamp.direction = direction_from_deg(-100.0, 20.0);
  lamp.azimuth_deg = -100.0;
  lamp.illuminance_lux = 50.0;
  lamp.rgb_irradiance = {0.3, 0.28, 0.2};
  lamp.extra["kind_reason"] = "weaker than the sun";
  doc.lights.push_back(lamp);
  doc.sky_horizontal_lux = sky_lux;
  return doc;
}

const CompensateCheck& check(const Compensation& c, const std::string& name) {
  for (const auto& k : c.checks)
    if (k.name == name) return k;
  static CompensateCheck none;
  ADD_FAILURE() << "no check " << name;
  return none;
}

TEST(Compensate, ModelRatiosReproduceTheReferenceTable) {
  const testing::ReferenceTable t = testing::read_reference("sun_sky_ratio.tsv");
  ASSERT_EQ(t.rows.size(), 14u);
  RatioChoice ies, pc, gensky, j172;
  pc.model = RatioModel::kIesPartlyCloudy;
  gensky.model = RatioModel::kGenskyClear;
  j172.day_of_year = 172;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double alpha = t.number(r, "alt_deg");
    // The table has 4 decimals: half a unit in the last.
    EXPECT_NEAR(target_sun_sky_ratio(ies, alpha), t.number(r, "IES_ratio_KY"),
                testing::half_last_digit(t.text(r, "IES_ratio_KY")) + 1e-12)
        << alpha << "°";
    // gensky_ratio is radiometric (× 203/208 from lux) with gensky's normsc() sky fit, ±0.21 %
    // from the exact integral (docs/formulas.md §9.3), hence 0.25 %.
    EXPECT_NEAR(target_sun_sky_ratio(gensky, alpha) * 203.0 / 208.0 / t.number(r, "gensky_ratio"), 1.0, 2.5e-3)
        << alpha << "°";
    if (alpha >= 45.0) {
      // The table's partly cloudy and J = 172 columns use the secant air mass; from 45° up it
      // differs from Kasten–Young by < 0.002 in m, i.e. < 0.15 % of exp(−0.80 m).
      EXPECT_NEAR(target_sun_sky_ratio(pc, alpha) / t.number(r, "IES_pc_ratio"), 1.0, 1.5e-3) << alpha << "°";
      EXPECT_NEAR(target_sun_sky_ratio(j172, alpha) / t.number(r, "IES_ratio_J172"), 1.0, 1e-3) << alpha << "°";
    }
  }
  // docs/formulas.md §4: the clear-sky ratio is 4 at 34.5° (secant m; Kasten–Young adds < 0.1 %
  // there).
  EXPECT_NEAR(target_sun_sky_ratio(ies, 34.5), 4.0, 0.01);
  RatioChoice four;
  four.fixed = 4.0;
  EXPECT_EQ(target_sun_sky_ratio(four, 10.0), 4.0);
  EXPECT_EQ(four.describe(), "fixed");
  EXPECT_EQ(gensky.describe(), "gensky-clear");
  EXPECT_THROW(target_sun_sky_ratio(ies, 0.0), UsageError);
  EXPECT_THROW(target_sun_sky_ratio(ies, -3.0), UsageError);
}

TEST(Compensate, ModelNamesAndRefusedSkies) {
  for (RatioModel m : {RatioModel::kIesClear, RatioModel::kIesPartlyCloudy, RatioModel::kGenskyClear})
    EXPECT_EQ(parse_ratio_model(ratio_model_name(m)), m);
  for (const char* cie : {"cie-clear", "cie:12", "cie-custom:1,2,3,4,5"}) {
    try {
      parse_ratio_model(cie);
      ADD_FAILURE() << cie;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("without an absolute sun"), std::string::npos) << e.what();
    }
  }
  for (const char* overcast : {"ies-overcast", "cie-overcast"}) {
    try {
      parse_ratio_model(overcast);
      ADD_FAILURE() << overcast;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("no direct sun"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parse_ratio_model("perez"), UsageError);
  EXPECT_EQ(parse_compensate_mode("off"), CompensateMode::kOff);
  EXPECT_THROW(parse_compensate_mode("maybe"), UsageError);
}

TEST(Compensate, UnderExposedSunRestoredToTheIesTruth) {
  // The required round trip on the document alone: an RP-21 clear-sky sun under-exposed ×1/5 comes
  // back to E_dn; the formulas here are written from the reference, not taken from daylight.cpp,
  // so 1e-9 is their double rounding.
  for (double alpha : {10.0, 20.0, 35.0, 50.0, 65.0, 80.0}) {
    const double sky = rp21_clear_sky_lux(alpha), e_dn = rp21_clear_direct_normal_lux(alpha);
    LightsDocument doc = sun_document(alpha, sky, e_dn * std::sin(alpha * kDeg) / sky / 5.0);
    const LightsDocument before = doc;
    const Compensation c = decide_compensation(doc, sky, {}, "l.json");
    EXPECT_EQ(c.decision, "compensated") << c.reason;
    EXPECT_TRUE(c.applied && c.is_sun && c.under_estimated && c.auto_would);
    EXPECT_NEAR(c.scale, 5.0, 5e-9);
    apply_compensation(c, &doc);
    const Light& sun = doc.lights[0];
    EXPECT_NEAR(sun.illuminance_lux / e_dn, 1.0, 1e-9) << alpha << "°";
    // One factor for illuminance and colour; direction and the other light untouched.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(sun.rgb_irradiance[k] / before.lights[0].rgb_irradiance[k], c.scale, 1e-9);
    EXPECT_EQ(sun.direction, before.lights[0].direction);
    EXPECT_EQ(doc.lights[1].illuminance_lux, before.lights[1].illuminance_lux);
    EXPECT_EQ(doc.lights[1].rgb_irradiance, before.lights[1].rgb_irradiance);
    ASSERT_TRUE(sun.extra.contains("compensation"));
    EXPECT_EQ(sun.extra["compensation"]["ratio_source"], "ies-clear");
    EXPECT_NEAR(sun.extra["compensation"]["illuminance_lux_before"].get<double>(), e_dn / 5.0, 1e-6 * e_dn);
  }
}

TEST(Compensate, FixedRatioIsExact) {
  LightsDocument doc = sun_document(40.0, 13000.0, 0.7);
  CompensateOptions o;
  o.ratio.fixed = 4.0;
  const Compensation c = decide_compensation(doc, 13000.0, o, "l.json");
  apply_compensation(c, &doc);
  // The acceptance: sun : sky 4 (here to double rounding; the CLI test checks it through files).
  EXPECT_NEAR(doc.lights[0].horizontal_illuminance_lux() / *doc.sky_horizontal_lux, 4.0, 1e-12);
  EXPECT_NEAR(c.ratio_after, 4.0, 1e-12);
  EXPECT_NEAR(c.ratio_before, 0.7, 1e-12);
}

TEST(Compensate, CorrectlyExposedSunIsLeftAlone) {
  const double sky = rp21_clear_sky_lux(35.0);
  const double truth = rp21_clear_direct_normal_lux(35.0) * std::sin(35.0 * kDeg) / sky;
  for (double f : {1.0, 0.6, 1.4}) {  // within a factor 2 of the model either way
    LightsDocument doc = sun_document(35.0, sky, truth * f);
    const Compensation c = decide_compensation(doc, sky, {}, "l.json");
    EXPECT_EQ(c.decision, "left-alone") << f;
    EXPECT_FALSE(c.applied);
    EXPECT_EQ(c.scale, 1.0);
    EXPECT_NE(c.reason.find("not under-estimated"), std::string::npos) << c.reason;
    const double e = doc.lights[0].illuminance_lux;
    apply_compensation(c, &doc);
    EXPECT_EQ(doc.lights[0].illuminance_lux, e);
    EXPECT_FALSE(doc.lights[0].extra.contains("compensation"));
  }
}

TEST(Compensate, SaturatedSunIsCompensatedBelowTheTargetOnly) {
  LightsDocument doc = sun_document(35.0, 12500.0, 3.0);  // 0.74 of the target: not far below
  doc.lights[0].saturated = true;
  Compensation c = decide_compensation(doc, 12500.0, {}, "l.json");
  EXPECT_EQ(c.decision, "compensated");
  EXPECT_NE(check(c, "under-estimated").detail.find("saturated"), std::string::npos);
  doc = sun_document(35.0, 12500.0, 4.5);
  doc.lights[0].saturated = true;
  c = decide_compensation(doc, 12500.0, {}, "l.json");
  EXPECT_EQ(c.decision, "left-alone");
}

TEST(Compensate, AutoBelowSetsTheUnderEstimationBar) {
  LightsDocument doc = sun_document(35.0, 12500.0, 3.0);
  CompensateOptions o;
  o.auto_below = 0.8;
  EXPECT_EQ(decide_compensation(doc, 12500.0, o, "l.json").decision, "compensated");
  o.auto_below = 0.7;
  EXPECT_EQ(decide_compensation(doc, 12500.0, o, "l.json").decision, "left-alone");
}

TEST(Compensate, LampInACalibratedRoomIsRefused) {
  // A warm compact "sun" in a room: 300 lx of sky. Calibrated, the daylight check refuses it;
  // uncalibrated (default-179) the lux say nothing and the check is skipped.
  LightsDocument doc = sun_document(60.0, 300.0, 0.8);
  Compensation c = decide_compensation(doc, 300.0, {}, "l.json");
  EXPECT_EQ(c.decision, "refused");
  EXPECT_FALSE(c.is_sun);
  EXPECT_TRUE(c.under_estimated);
  EXPECT_FALSE(check(c, "daylight").passed);
  EXPECT_NE(c.reason.find("not the sun (daylight"), std::string::npos) << c.reason;
  doc = sun_document(60.0, 300.0, 0.8, /*calibrated=*/false);
  c = decide_compensation(doc, 300.0, {}, "l.json");
  EXPECT_EQ(c.decision, "compensated");
  EXPECT_TRUE(check(c, "daylight").passed);
  EXPECT_NE(check(c, "daylight").detail.find("not checked"), std::string::npos);
}

TEST(Compensate, NotTheSunByColourSizeOrElevation) {
  LightsDocument doc = sun_document(35.0, 12500.0, 0.5);
  doc.lights[0].rgb_irradiance = {1.0, 1.1, 1.4};  // a blue window
  Compensation c = decide_compensation(doc, 12500.0, {}, "l.json");
  EXPECT_EQ(c.decision, "refused");
  EXPECT_FALSE(check(c, "colour").passed);

  doc = sun_document(35.0, 12500.0, 0.5);
  doc.lights[0].extra["spread_deg"] = 4.5;
  c = decide_compensation(doc, 12500.0, {}, "l.json");
  EXPECT_FALSE(check(c, "size").passed);
  EXPECT_EQ(c.decision, "refused");
  doc.lights[0].extra.erase("spread_deg");  // without the extraction's spread: the radius
  doc.lights[0].angular_radius_deg = 1.0;
  EXPECT_EQ(decide_compensation(doc, 12500.0, {}, "l.json").decision, "compensated");

  doc = sun_document(3.0, 5000.0, 0.01);
  c = decide_compensation(doc, 5000.0, {}, "l.json");
  EXPECT_EQ(c.decision, "refused");
  EXPECT_NE(c.reason.find("too close to the horizon"), std::string::npos) << c.reason;
  CompensateOptions force;
  force.mode = CompensateMode::kForce;
  c = decide_compensation(doc, 5000.0, force, "l.json");
  EXPECT_EQ(c.decision, "forced");
  EXPECT_TRUE(c.applied);
  EXPECT_NE(c.reason.find("auto would not"), std::string::npos) << c.reason;
}

TEST(Compensate, TargetBeyondTheExtraterrestrialSunIsRefused) {
  // The paper's fixed 4 at a 10° sun asks for 4 × 7.3 klx / sin 10° = 167 klx, more than the
  // sun outside the atmosphere (131.8 klx).
  const double sky = rp21_clear_sky_lux(10.0);
  LightsDocument doc = sun_document(10.0, sky, 0.3);
  CompensateOptions o;
  o.ratio.fixed = 4.0;
  Compensation c = decide_compensation(doc, sky, o, "l.json");
  EXPECT_EQ(c.decision, "refused");
  EXPECT_TRUE(c.is_sun);
  EXPECT_FALSE(check(c, "feasible").passed);
  EXPECT_NE(c.reason.find("not physical"), std::string::npos);
  o.mode = CompensateMode::kForce;
  c = decide_compensation(doc, sky, o, "l.json");
  EXPECT_TRUE(c.applied);
  EXPECT_GT(c.normal_lux_after, 131835.0);
}

TEST(Compensate, NoSunAndForce) {
  LightsDocument doc = sun_document(35.0, 12500.0, 0.5);
  doc.lights[0].kind = "bright-source";
  doc.lights[0].extra["kind_reason"] = "not neutral or warm";
  Compensation c = decide_compensation(doc, 12500.0, {}, "l.json");
  EXPECT_EQ(c.decision, "no-sun");
  EXPECT_EQ(c.light, -1);
  EXPECT_NE(c.reason.find("not neutral or warm"), std::string::npos) << c.reason;
  CompensateOptions o;
  o.mode = CompensateMode::kForce;
  try {
    decide_compensation(doc, 12500.0, o, "l.json");
    ADD_FAILURE();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("\"l.json\": --mode force: no light of kind sun"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--light N"), std::string::npos);
  }
  o.light = 0;
  c = decide_compensation(doc, 12500.0, o, "l.json");
  EXPECT_EQ(c.light, 0);
  EXPECT_TRUE(c.applied);
  o.light = 2;
  EXPECT_THROW(decide_compensation(doc, 12500.0, o, "l.json"), UsageError);
  // Below the horizon: nothing a horizontal ratio can scale.
  doc.lights[0].elevation_deg = -5.0;
  doc.lights[0].direction = direction_from_deg(30.0, -5.0);
  o.light = 0;
  EXPECT_THROW(decide_compensation(doc, 12500.0, o, "l.json"), DataError);
  o.mode = CompensateMode::kAuto;
  c = decide_compensation(doc, 12500.0, o, "l.json");
  EXPECT_EQ(c.decision, "refused");
  EXPECT_FALSE(c.applied);
  LightsDocument empty;
  EXPECT_EQ(decide_compensation(empty, 100.0, {}, "l.json").decision, "no-sun");
}

TEST(Compensate, OffReportsWhatAutoWouldDo) {
  LightsDocument doc = sun_document(35.0, 12500.0, 0.5);
  CompensateOptions o;
  o.mode = CompensateMode::kOff;
  const Compensation c = decide_compensation(doc, 12400.0, o, "l.json");
  EXPECT_EQ(c.decision, "report-only");
  EXPECT_TRUE(c.auto_would);
  EXPECT_FALSE(c.applied);
  EXPECT_NE(c.reason.find("auto would compensate"), std::string::npos);
  const double e = doc.lights[0].illuminance_lux;
  apply_compensation(c, &doc);
  EXPECT_EQ(doc.lights[0].illuminance_lux, e);
  EXPECT_EQ(*doc.sky_horizontal_lux, 12400.0);  // the measured sky replaces the recorded one
  const auto j = c.to_json();
  EXPECT_EQ(j["light"], 1);
  EXPECT_EQ(j["decision"], "report-only");
  EXPECT_EQ(j["checks"].size(), c.checks.size());
}

TEST(Compensate, LightWithoutColourBecomesNeutral) {
  LightsDocument doc = sun_document(35.0, 12500.0, 0.5, false);
  doc.lights[0].rgb_irradiance = {0.0, 0.0, 0.0};
  const Compensation c = decide_compensation(doc, 12500.0, {}, "l.json");
  ASSERT_TRUE(c.applied);
  apply_compensation(c, &doc);
  const auto& rgb = doc.lights[0].rgb_irradiance;
  EXPECT_EQ(rgb[0], rgb[1]);
  EXPECT_EQ(rgb[1], rgb[2]);
  EXPECT_NEAR(rgb[0] * 179.0, doc.lights[0].illuminance_lux, 1e-9 * doc.lights[0].illuminance_lux);
}

}  // namespace
}  // namespace probe
