// Where, when and which way a probe was taken (probe/capture/capture_context.h), on the NREL SPA
// report's worked example (Reda & Andreas 2004, table A5.1 / spa_tester): 2003-10-17 12:30:30 at
// UTC−7 (19:30:30Z), 39.742476° N, 105.1786° W, 1830.14 m: zenith 50.11162°, azimuth 194.34024°.
// The decisions (which crossing, which source, which error) are what the library now makes.
#include "probe/capture/capture_context.h"

#include "probe/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace probe {
namespace {

constexpr double kSpaZenith = 50.11162, kSpaAzimuth = 194.34024;  // the report's results
constexpr double kSpaUtcJd = 2452930.312847;                       // its JD for 19:30:30Z

// Why 0.02°: the report's air is 820 hPa and 11 °C, ours the standard 1013.25 hPa and 15 °C
// (refraction at 40°: 0.0193° × 0.81 × 1.01 against 0.0193°, 0.004° apart), and its ΔT is 67 s
// where ours is the Espenak–Meeus model's 64.5 s (2.5 s of rotation: 0.01° of hour angle).
constexpr double kSpaTolDeg = 0.02;
// Why 60 s: near the example the elevation changes by 0.048° a minute (hour angle 11°), so the
// 0.01° difference above moves the instant of that elevation by about 12 s.
constexpr double kSpaTolS = 60.0;

CaptureOptions spa_site() {
  CaptureOptions o;
  o.where.lat = "39.742476";
  o.where.lon = "-105.1786";
  o.elevation_m = 1830.14;
  return o;
}
double seconds_from_spa(const UtcInstant& t) { return (julian_day(t) - kSpaUtcJd) * 86400.0; }

// The map azimuth at which a probe turned by orientation_deg sees the example's sun.
double map_azimuth(double orientation_deg) { return std::remainder(kSpaAzimuth - orientation_deg, 360.0); }
constexpr double kMapElevation = 90.0 - kSpaZenith;

TEST(CaptureContext, AnIsoTimeGivesTheSpaExamplesSun) {
  CaptureOptions o = spa_site();
  o.time = "2003-10-17T12:30:30-07:00";
  o.orientation_deg = 30.0;
  const CaptureContext c = resolve_capture(o, ImageMeta{}, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_EQ(c.place_how, "--lat/--lon");
  EXPECT_EQ(c.time_how, "--time");
  EXPECT_NEAR(seconds_from_spa(c.time.utc), 0.0, 0.05);  // the JD's six decimals: ±0.043 s
  EXPECT_NEAR(c.sun.zenith_deg, kSpaZenith, kSpaTolDeg);
  EXPECT_NEAR(c.sun.azimuth_deg, kSpaAzimuth, kSpaTolDeg);
  EXPECT_NEAR(c.sun_elevation_deg, 90.0 - c.sun.zenith_deg, 1e-12);
  EXPECT_DOUBLE_EQ(c.orientation_deg, 30.0);
  EXPECT_EQ(c.orientation_how, "--orientation");
  EXPECT_TRUE(c.derived.empty());
  EXPECT_TRUE(c.warnings.empty());
}

// Without --orientation the orientation follows from the sun: the one the probe was turned by.
TEST(CaptureContext, TheOrientationIsDerivedFromTheSun) {
  CaptureOptions o = spa_site();
  o.time = "2003-10-17T19:30:30Z";
  ImageMeta meta;
  meta.orientation_deg = 120.0;  // a file's orientation the sun contradicts: warned, not used
  const CaptureContext c = resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_NEAR(c.orientation_deg, 30.0, kSpaTolDeg);
  EXPECT_EQ(c.orientation_how.rfind("derived from the extracted sun's map azimuth", 0), 0u) << c.orientation_how;
  ASSERT_EQ(c.derived.size(), 1u);
  EXPECT_EQ(c.derived[0].rfind("orientation ", 0), 0u) << c.derived[0];
  EXPECT_NE(c.derived[0].find("°: derived from the extracted sun's map azimuth"), std::string::npos) << c.derived[0];
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find("probe:orientation 120.00° differs from the sun's"), std::string::npos);
}

// On a date the time follows from the elevation. The example's elevation is reached twice that
// day, nearly symmetrically about solar noon (about 11:46 MST: mean noon at 105.1786° W is 12:00:43
// MST, less 17 October's equation of time, +14.6 min): at 12:30:30 in the afternoon, azimuth 194.34°,
// and about 44.4 minutes before noon in the morning (11:01:40 MST), azimuth about 360 − 194.34°.
TEST(CaptureContext, TheTimeFromTheSunPicksTheCrossingByAzimuth) {
  CaptureOptions o = spa_site();
  o.date = "2003-10-17";
  o.tz = "America/Denver";
  o.orientation_deg = 30.0;
  const CaptureContext c = resolve_capture(o, ImageMeta{}, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_NEAR(seconds_from_spa(c.time.utc), 0.0, kSpaTolS);
  EXPECT_NE(c.time_how.find("afternoon, chosen by azimuth, searching the local day in America/Denver"),
            std::string::npos)
      << c.time_how;
  ASSERT_EQ(c.derived.size(), 1u);
  EXPECT_EQ(c.derived[0].rfind("time 2003-10-17T19:", 0), 0u) << c.derived[0];

  // The same elevation with the sun east of south (map azimuth for a compass 166°): the morning.
  const double morning_az = 360.0 - kSpaAzimuth;  // mirror of the afternoon about the meridian
  const CaptureContext m = resolve_capture(o, ImageMeta{}, map_azimuth(30.0 + kSpaAzimuth - morning_az),
                                           kMapElevation, "p.exr");
  EXPECT_NE(m.time_how.find("(morning, chosen by azimuth"), std::string::npos) << m.time_how;
  // Why 120 s: the noon above is good to the equation of time's rounding (0.1 min, counted twice),
  // and the mirror image about it is exact only to the change of declination over 1.5 hours
  // (0.024°), a few tens of seconds of elevation time.
  EXPECT_NEAR(seconds_from_spa(m.time.utc), -2.0 * (44.0 * 60 + 25), 120.0);

  // By --morning / --afternoon when the orientation is unknown.
  o.orientation_deg.reset();
  o.morning = true;
  const CaptureContext mm = resolve_capture(o, ImageMeta{}, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_NEAR(julian_day(mm.time.utc), julian_day(m.time.utc), 1.0 / 86400.0);
  EXPECT_NE(mm.time_how.find("(morning, as asked"), std::string::npos) << mm.time_how;
  // ...and the orientation then follows from the morning sun: 28.7° less than the afternoon's (0.5°:
  // the mirror's azimuth is as approximate as its time).
  EXPECT_NEAR(std::remainder(mm.orientation_deg - (30.0 - (kSpaAzimuth - morning_az)), 360.0), 0.0, 0.5);
  o.morning = false;
  const CaptureContext a = resolve_capture(o, ImageMeta{}, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_NEAR(seconds_from_spa(a.time.utc), 0.0, kSpaTolS);
  // Why 0.1°: the derived instant is within about 12 s (above), in which the azimuth turns 0.06°
  // (14.3° in the 44 minutes since noon: 0.33° a minute).
  EXPECT_NEAR(a.orientation_deg, 30.0, 0.1) << seconds_from_spa(a.time.utc);
  EXPECT_EQ(a.derived.size(), 2u);  // the time and the orientation
}

// A file's non-zero probe:orientation decides the crossing when nothing else does.
TEST(CaptureContext, AFileOrientationPicksTheCrossing) {
  CaptureOptions o = spa_site();
  o.date = "2003-10-17";
  o.tz = "America/Denver";
  ImageMeta meta;
  meta.orientation_deg = 30.0;
  const CaptureContext c = resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_EQ(c.orientation_how, "the file's probe:orientation");
  EXPECT_DOUBLE_EQ(c.orientation_deg, 30.0);
  EXPECT_NEAR(seconds_from_spa(c.time.utc), 0.0, kSpaTolS);
}

// Twice at that elevation with nothing to choose: a usage error naming both instants.
TEST(CaptureContext, AnAmbiguousCrossingListsBoth) {
  CaptureOptions o = spa_site();
  o.date = "2003-10-17";
  o.tz = "America/Denver";
  try {
    resolve_capture(o, ImageMeta{}, map_azimuth(30.0), kMapElevation, "p.exr");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("twice on 2003-10-17"), std::string::npos) << m;
    EXPECT_NE(m.find("give --morning, --afternoon or --orientation"), std::string::npos) << m;
    EXPECT_NE(m.find("\n  2003-10-17T18:0"), std::string::npos) << m;  // the morning, ~11:02 MST
    EXPECT_NE(m.find("(morning, compass azimuth 16"), std::string::npos) << m;
    EXPECT_NE(m.find("\n  2003-10-17T19:"), std::string::npos) << m;
    EXPECT_NE(m.find("(afternoon, compass azimuth 194.3"), std::string::npos) << m;
  }
  // At 39.7° N on 17 October (declination −9.4°) the sun culminates at 40.9°: never 60°.
  EXPECT_THROW(resolve_capture(o, ImageMeta{}, 0.0, 60.0, "p.exr"), DataError);
}

// The file's capture attributes: place and time, read when the options do not give them.
TEST(CaptureContext, TheFilesCaptureTimeAndPlaceServeWithoutOptions) {
  ImageMeta meta;
  meta.extra["latitude"] = "39.742476";
  meta.extra["longitude"] = "-105.1786";
  meta.extra["capDate"] = "2003:10:17 12:30:30";
  meta.extra["utcOffset"] = "25200";  // UTC − local: UTC−7
  CaptureOptions o;
  o.elevation_m = 1830.14;
  o.orientation_deg = 30.0;
  const CaptureContext c = resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_EQ(c.place_how, "the file's latitude/longitude attributes");
  EXPECT_EQ(c.time_how, "the file's capDate+utcOffset");
  EXPECT_NEAR(seconds_from_spa(c.time.utc), 0.0, 0.05);  // as above
  EXPECT_NEAR(c.sun.zenith_deg, kSpaZenith, kSpaTolDeg);

  // A clock --time on the file's local date, in --tz: 12:30:30 MDT (UTC−6) is an hour earlier.
  o.time = "12:30:30";
  o.tz = "America/Denver";
  const CaptureContext t = resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr");
  EXPECT_EQ(t.time_how, "--time");
  EXPECT_NEAR(seconds_from_spa(t.time.utc), -3600.0, 0.05);

  // Options win over the file; --lat/--lon text the coordinates parser refuses is named.
  o.time.reset();
  o.where.place = "40 -105";
  EXPECT_EQ(resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr").place_how, "--place");
  ImageMeta radiance;
  radiance.extra["LATLONG"] = "39.742476 -105.1786";
  std::string how;
  const auto p = resolve_capture_place(PlaceOptions{}, radiance, &how);
  ASSERT_TRUE(p);
  EXPECT_EQ(how, "the file's LATLONG");
  EXPECT_DOUBLE_EQ(p->latitude_deg, 39.742476);
  EXPECT_FALSE(resolve_capture_place(PlaceOptions{}, ImageMeta{}, &how));
}

TEST(CaptureContext, InconsistentOrMissingOptionsAreUsageErrors) {
  const auto message = [](const CaptureOptions& o, const ImageMeta& meta = {}) -> std::string {
    try {
      resolve_capture(o, meta, map_azimuth(30.0), kMapElevation, "p.exr");
    } catch (const UsageError& e) {
      return e.what();
    }
    return "no usage error";
  };
  CaptureOptions o = spa_site();
  o.time = "2003-10-17T12:30:30-07:00";
  o.date = "2003-10-17";
  EXPECT_EQ(message(o), "--time 2003-10-17T12:30:30-07:00 already has a date: drop --date");
  o.time = "12:30";
  o.date.reset();
  EXPECT_EQ(message(o), "--time 12:30 needs --date YYYY-MM-DD (the file has no capture date)");
  o.date = "2003-10-17";
  EXPECT_EQ(message(o).find("--time 12:30 is a local time and 39.742476 -105.1786 has no time zone"), 0u)
      << message(o);
  o.time.reset();
  o.date.reset();
  EXPECT_EQ(message(o).rfind("when was the probe taken?", 0), 0u);
  o.date = "2003-10-x";
  EXPECT_EQ(message(o), "--date wants YYYY-MM-DD, not \"2003-10-x\"");
  CaptureOptions nowhere;
  nowhere.date = "2003-10-17";
  EXPECT_EQ(message(nowhere), "where was the probe taken? give --place NAME or --lat DEG --lon DEG");
  o.date = "2003-10-17";
  o.tz = "Mars/Olympus";
  EXPECT_NE(message(o), "no usage error");
  // A sun below the horizon at the given time contradicts the probe's: a data error.
  CaptureOptions night = spa_site();
  night.time = "2003-10-17T05:00:00Z";  // 22:00 MST
  EXPECT_THROW(resolve_capture(night, ImageMeta{}, 0.0, 40.0, "p.exr"), DataError);
}

TEST(CaptureContext, TheZoneIsTheOptionsOrThePlaces) {
  Place p;
  p.time_zone = "Europe/Moscow";
  EXPECT_EQ(resolve_time_zone(std::nullopt, p), "Europe/Moscow");
  EXPECT_EQ(resolve_time_zone(std::string("UTC"), p), "UTC");
  EXPECT_EQ(resolve_time_zone(std::nullopt, Place{}), "");
  EXPECT_THROW(resolve_time_zone(std::string("Mars/Olympus"), p), UsageError);
}

// The observer: the elevation given, else the place's, else the file's altitude attribute, and
// the standard atmosphere's pressure there (ISO 2533's table: 795.01 hPa at 2000 m geometric,
// 1013.25 at sea level; the table's 5 digits, hence 0.01).
TEST(CaptureContext, TheSiteTakesTheElevationAndItsStandardPressure) {
  Place p;
  p.latitude_deg = 39.74;
  p.longitude_deg = -105.18;
  Site s = capture_site(p, 2000.0);
  EXPECT_EQ(s.latitude_deg, 39.74);
  EXPECT_EQ(s.elevation_m, 2000.0);
  EXPECT_NEAR(s.pressure_hpa, 795.01, 0.01);
  EXPECT_NEAR(capture_site(p, std::nullopt).pressure_hpa, 1013.25, 1e-9);
  ImageMeta meta;
  meta.extra["altitude"] = "2000";
  EXPECT_EQ(capture_site(p, std::nullopt, meta).elevation_m, 2000.0);  // the file's altitude
  EXPECT_EQ(capture_site(p, 10.0, meta).elevation_m, 10.0);           // the option first
  p.elevation_m = 1829.0;
  EXPECT_EQ(capture_site(p, std::nullopt, meta).elevation_m, 1829.0);  // then the place's
  EXPECT_THROW(capture_site(p, 200000.0), UsageError);  // the option's
  p.elevation_m.reset();
  meta.extra["altitude"] = "250000";
  EXPECT_THROW(capture_site(p, std::nullopt, meta, "x.exr"), DataError);  // the file's: bad data
}

}  // namespace
}  // namespace probe
