#include "probe/capture/place.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>

namespace probe {
namespace {

const std::string kGazetteer = std::string(PROBE_REPO_DATA) + "/gazetteer/gazetteer.tsv.gz";

const Gazetteer& shipped() {
  static const Gazetteer g(kGazetteer);
  return g;
}

Place coords(const std::string& text) {
  const auto p = parse_coordinates(text);
  EXPECT_TRUE(p.has_value()) << text;
  return p.value_or(Place{});
}

template <typename F>
std::string usage_error(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no UsageError";
  return {};
}

// Exact arithmetic of the notation: 53°16' = 53 + 16/60.
constexpr double kLat = 53.0 + 16.0 / 60.0;
constexpr double kLon = 34.0 + 19.0 / 60.0;

TEST(Coordinates, DecimalAndDms) {
  const Place a = coords("53.27 34.32");
  EXPECT_DOUBLE_EQ(a.latitude_deg, 53.27);
  EXPECT_DOUBLE_EQ(a.longitude_deg, 34.32);
  EXPECT_TRUE(a.time_zone.empty());
  EXPECT_EQ(a.name, "53.27 34.32");
  const Place b = coords("53.27,34.32");
  EXPECT_DOUBLE_EQ(b.latitude_deg, 53.27);
  for (const char* s : {"53°16'N 34°19'E", "53d16m N, 34d19m E", "53d16'N 34d19'E", "N 53:16 E 34:19",
                        "34°19′E 53°16′N", "53d16m0s N 34d19m0s E"}) {
    const Place p = coords(s);
    // Degrees, minutes and seconds are exact decimal fractions; 1e-12° is rounding.
    EXPECT_NEAR(p.latitude_deg, kLat, 1e-12) << s;
    EXPECT_NEAR(p.longitude_deg, kLon, 1e-12) << s;
  }
  const Place sw = coords("33°52'S 151°12'E");
  EXPECT_NEAR(sw.latitude_deg, -(33 + 52.0 / 60), 1e-12);
  const Place w = coords("40.7128 -74.006");
  EXPECT_DOUBLE_EQ(w.longitude_deg, -74.006);
  const Place wh = coords("40d42m46s N 74d0m22s W");
  EXPECT_NEAR(wh.longitude_deg, -(74 + 22.0 / 3600), 1e-12);
}

// Meridian arc length of WGS84 (Snyder, Map Projections: A Working Manual, eq. 3-21; series
// error below 1 mm), written here independently of GeographicLib.
double meridian_arc_m(double lat_deg) {
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double e4 = e2 * e2, e6 = e4 * e2, p = lat_deg * kPi / 180;
  return a * ((1 - e2 / 4 - 3 * e4 / 64 - 5 * e6 / 256) * p - (3 * e2 / 8 + 3 * e4 / 32 + 45 * e6 / 1024) * std::sin(2 * p) +
              (15 * e4 / 256 + 45 * e6 / 1024) * std::sin(4 * p) - (35 * e6 / 3072) * std::sin(6 * p));
}

TEST(Coordinates, UtmOnTheCentralMeridian) {
  // Easting 500 000 m is the zone's central meridian, 6·36 − 183 = 33°E; there the northing is
  // k0 = 0.9996 times the meridian arc.
  const Place p = coords("36N 500000 4000000");
  EXPECT_NEAR(p.longitude_deg, 33.0, 1e-9);
  double lo = 30, hi = 40;
  for (int i = 0; i < 60; ++i) (0.9996 * meridian_arc_m(0.5 * (lo + hi)) < 4000000 ? lo : hi) = 0.5 * (lo + hi);
  // 1e-7° is 1 cm, ten times the series' error.
  EXPECT_NEAR(p.latitude_deg, lo, 1e-7);
  const Place q = coords("500000 4000000 36n");
  EXPECT_NEAR(q.latitude_deg, p.latitude_deg, 1e-12);
  // Southern hemisphere: northings count from 10 000 km at the equator.
  const Place s = coords("36S 500000 6000000");
  EXPECT_NEAR(s.latitude_deg, -lo, 1e-7);
}

TEST(Coordinates, MgrsAndUps) {
  // GeographicLib's GeoCoords documentation: 38SMB4484 is the 1 km square whose centre is
  // 38n 444500 3684500.
  const Place m = coords("38SMB4484");
  const Place u = coords("38n 444500 3684500");
  // Both name the same point; 1e-9° is 0.1 mm.
  EXPECT_NEAR(m.latitude_deg, u.latitude_deg, 1e-9);
  EXPECT_NEAR(m.longitude_deg, u.longitude_deg, 1e-9);
  // UPS: the pole is at false easting and northing 2 000 km.
  EXPECT_NEAR(coords("N 2000000 2000000").latitude_deg, 90.0, 1e-9);
  EXPECT_NEAR(coords("s 2000000 2000000").latitude_deg, -90.0, 1e-9);
}

TEST(Coordinates, LongTokensDoNotOverflowTheStack) {
  // Regression: a 200 000-character MGRS-like --place overflowed the stack in std::regex.
  const std::string digits(200000, '1');
  usage_error([&] { parse_coordinates("36UVE" + digits); });   // too precise for MGRS
  usage_error([&] { parse_coordinates("ZAB" + digits); });     // UPS band
  usage_error([&] { parse_coordinates("36UVE" + digits + "x"); });  // not MGRS, starts as a number
  usage_error([&] { parse_coordinates(digits + "N 500000 4000000"); });
  // The same matches as before, at ordinary lengths.
  EXPECT_NEAR(coords("38smb4484").latitude_deg, coords("38SMB4484").latitude_deg, 1e-12);
  EXPECT_NEAR(coords("36north 500000 4000000").latitude_deg, coords("36N 500000 4000000").latitude_deg, 1e-12);
  usage_error([] { parse_coordinates("38IMB4484"); });  // no band I: not MGRS, but a number
  EXPECT_FALSE(parse_coordinates("Zab").has_value());        // a UPS square needs digits
}

TEST(Coordinates, AnglesWithMoreThanTwoColonsAreUsageErrors) {
  // Regression: GeographicLib's DMS decoder corrupted memory on these (a crash, or a
  // std::length_error out of parse_coordinates; found by the capture fuzz harness).
  EXPECT_NE(usage_error([] { parse_coordinates(".30 2'024:06:0112:30:00"); }).find("two colons"),
            std::string::npos);
  usage_error([] { parse_coordinates("1:1:1:1:1:1 10"); });
  // Colons mixed with other marks crashed it too (found by the capture harness in CI's fuzzing).
  usage_error([] { parse_coordinates("29 2''024:6:1%"); });
  usage_error([] { parse_coordinates("53d16:00 34:19"); });
  EXPECT_NEAR(coords("53:16:00 34:19").latitude_deg, kLat, 1e-12);  // D:M:S still reads
  EXPECT_NEAR(coords("53:16:00N 34:19E").latitude_deg, kLat, 1e-12);
}

TEST(Coordinates, NamesAreNotCoordinates) {
  for (const char* s : {"Moscow", "Bryansk, Russia", "Брянск", "Ada", "Route 66", "New York", "Rio de Janeiro",
                        "Nice", "Springfield, US, IL", "", "   "})
    EXPECT_FALSE(parse_coordinates(s).has_value()) << s;
}

TEST(Coordinates, BrokenCoordinatesAreUsageErrors) {
  EXPECT_NE(usage_error([] { parse_coordinates("95 10"); }).find("\"95 10\""), std::string::npos);
  EXPECT_NE(usage_error([] { parse_coordinates("95 10"); }).find("Latitude"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_coordinates("53d61' 34"); }).find("53d61'"), std::string::npos);
  usage_error([] { parse_coordinates("53.27"); });
  usage_error([] { parse_coordinates("53.27 abc"); });
  usage_error([] { parse_coordinates("53 34 12"); });
  usage_error([] { parse_coordinates("53N 34N"); });
  usage_error([] { parse_coordinates("36N 500000"); });  // an easting is not a longitude
  EXPECT_DOUBLE_EQ(coords("10 350").longitude_deg, -10.0);  // 0..360 east
  usage_error([] { parse_coordinates("36N 500000 99999999"); });
  usage_error([] { parse_coordinates("38SMB448"); });  // odd number of digits
}

TEST(FoldPlaceName, CaseAccentsAndPunctuation) {
  EXPECT_EQ(fold_place_name("Hà Nội"), "ha noi");
  EXPECT_EQ(fold_place_name("São Paulo"), "sao paulo");
  EXPECT_EQ(fold_place_name("Kraków"), "krakow");
  EXPECT_EQ(fold_place_name("ŁÓDŹ"), "lodz");
  EXPECT_EQ(fold_place_name("Straße"), "strasse");
  EXPECT_EQ(fold_place_name("Ærøskøbing"), "aeroskobing");
  EXPECT_EQ(fold_place_name("БРЯНСК"), "брянск");
  EXPECT_EQ(fold_place_name("Ёлкино"), "елкино");
  EXPECT_EQ(fold_place_name("Йошкар-Ола"), "йошкар ола");  // й is a letter of its own
  EXPECT_EQ(fold_place_name("Αθήνα"), "αθηνα");
  EXPECT_EQ(fold_place_name("Tver'"), "tver");
  EXPECT_EQ(fold_place_name("Tverʹ"), "tver");
  EXPECT_EQ(fold_place_name("  Rostov-na-Donu "), "rostov na donu");
  EXPECT_EQ(fold_place_name("St. Louis"), "st louis");
  EXPECT_EQ(fold_place_name("東京"), "東京");
  EXPECT_EQ(fold_place_name("Ｔｏｋｙｏ"), "tokyo");
  EXPECT_EQ(fold_place_name("Cafe\xcc\x81"), "cafe");  // decomposed é
  EXPECT_EQ(fold_place_name("bad\xff byte"), "bad\xff byte");
}

// The paper's example place (Valiev et al. §4, "Bryansk, Russia"): 53.27°N 34.32°E, zone
// Europe/Moscow, whichever way it is named.
TEST(Gazetteer, Bryansk) {
  for (const char* q : {"Bryansk, Russia", "Брянск", "BRYANSK", "bryansk, ru", "Bryansk, Russian Federation",
                        "Bryansk, RUS", "Брянск, Россия", "Briansk"}) {
    const auto m = shipped().find(q);
    ASSERT_EQ(m.size(), 1u) << q;
    EXPECT_NEAR(m[0].latitude_deg, 53.27, 0.01) << q;
    EXPECT_NEAR(m[0].longitude_deg, 34.32, 0.01) << q;
    EXPECT_EQ(m[0].time_zone, "Europe/Moscow");
    EXPECT_EQ(m[0].name, "Bryansk");
    EXPECT_EQ(m[0].country_code, "RU");
    EXPECT_EQ(m[0].country, "Russia");
    EXPECT_FALSE(m[0].elevation_m.has_value());
  }
  const auto how = shipped().match("Брянск");
  ASSERT_EQ(how.size(), 1u);
  EXPECT_EQ(how[0].matched_name, "Брянск");
  EXPECT_FALSE(how[0].primary_name);
}

TEST(Gazetteer, CountryAndDivisionQualifiers) {
  const auto all = shipped().find("Moscow");
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[0].country_code, "RU");  // largest first
  const auto us = shipped().find("Moscow, US");
  ASSERT_EQ(us.size(), 1u);
  EXPECT_EQ(us[0].admin1, "ID");
  EXPECT_EQ(us[0].time_zone, "America/Los_Angeles");
  EXPECT_EQ(shipped().find("Moscow, Idaho").size(), 1u);       // US state name
  EXPECT_EQ(shipped().find("Moscow, ID, USA").size(), 1u);     // division then country
  EXPECT_EQ(shipped().find("Moscow, RU").at(0).time_zone, "Europe/Moscow");
  EXPECT_TRUE(shipped().find("Moscow, France").empty());
  EXPECT_NE(usage_error([] { shipped().find("Bryansk, Narnia"); }).find("\"Narnia\""), std::string::npos);
  EXPECT_TRUE(shipped().find("Xyzzyville").empty());
  // A GeoNames name holding a comma is still found whole.
  const auto misato = shipped().find("Misato, Saitama");
  ASSERT_FALSE(misato.empty());
  EXPECT_EQ(misato[0].name, "Misato, Saitama");
}

TEST(Gazetteer, OtherScriptsAndAccents) {
  const auto tokyo = shipped().find("東京");
  ASSERT_FALSE(tokyo.empty());
  EXPECT_EQ(tokyo[0].country_code, "JP");
  EXPECT_EQ(tokyo[0].time_zone, "Asia/Tokyo");
  const auto saopaulo = shipped().find("Sao Paulo, Brazil");
  ASSERT_FALSE(saopaulo.empty());
  EXPECT_EQ(saopaulo[0].name, "São Paulo");
  EXPECT_FALSE(shipped().find("Zürich").empty());
  EXPECT_FALSE(shipped().find("zurich").empty());
}

TEST(Gazetteer, LoadsWholeAndNotQuadratically) {
  // Why the thread's CPU time and not the wall clock: other jobs on the machine (make -j, CI
  // beside a build) stretch the wall time, not the work done.
  auto cpu_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
  };
  const double t0 = cpu_ms();
  const Gazetteer g(kGazetteer);
  const double ms = cpu_ms() - t0;
  // GeoNames cities15000 had 34,006 places when the table was built; 30,000 guards truncation.
  EXPECT_GT(g.size(), 30000u);
  // Measured 70 ms of CPU (~5x that under ASan); 2 s only catches an accidentally quadratic load.
  EXPECT_LT(ms, 2000.0);
  RecordProperty("load_cpu_ms", std::to_string(ms));
}

TEST(ResolvePlace, Rules) {
  ::setenv("PROBE_GAZETTEER", kGazetteer.c_str(), 1);
  EXPECT_EQ(default_gazetteer_path(), kGazetteer);
  // Rule 3: Moscow, RU has 10.4 M people, Moscow, Idaho 25 k.
  EXPECT_EQ(resolve_place("Moscow").country_code, "RU");
  EXPECT_EQ(resolve_place("Moscow, RU").country_code, "RU");
  EXPECT_EQ(resolve_place("Moscow, US").admin1, "ID");
  EXPECT_NEAR(resolve_place("Брянск").latitude_deg, 53.27, 0.01);
  // Coordinates come first and carry no zone.
  const Place c = resolve_place("53.27 34.32");
  EXPECT_TRUE(c.time_zone.empty());
  const std::string amb = usage_error([] { resolve_place("Springfield"); });
  EXPECT_NE(amb.find("places match"), std::string::npos) << amb;
  EXPECT_NE(amb.find("\"Springfield, US, IL\""), std::string::npos) << amb;
  EXPECT_NEAR(resolve_place("Springfield, US, IL").latitude_deg, 39.80, 0.02);
  const std::string unknown = usage_error([] { resolve_place("Xyzzyville"); });
  EXPECT_NE(unknown.find("no place \"Xyzzyville\""), std::string::npos) << unknown;
  const std::string elsewhere = usage_error([] { resolve_place("Bryansk, US"); });
  EXPECT_NE(elsewhere.find("RU"), std::string::npos) << elsewhere;
  ::unsetenv("PROBE_GAZETTEER");
}

class GazetteerFile : public testing::TempDirTest {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

// A hand-made table pins the ambiguity rules with populations chosen around the factor of 10.
TEST_F(GazetteerFile, AmbiguityRules) {
  const std::string p = write("g.tsv",
                              "# probe-tools gazetteer 1\n"
                              "C\tAA\tAAA\tAland\t\n"
                              "C\tBB\tBBB\tBland\tBeeland\n"
                              "A\tAA\t01\tNorth Province\n"
                              "P\t1\tTwin\t10\t20\tAA\t01\t100000\tEurope/Paris\t\n"
                              "P\t2\tTwin\t11\t21\tBB\t02\t10001\tEurope/Paris\t\n"
                              "P\t3\tBig\t12\t22\tAA\t01\t100000\tEurope/Paris\tTwin-Alt\n"
                              "P\t4\tSmall\t13\t23\tBB\t02\t9999\tEurope/Paris\tBig\n"
                              "P\t5\tOther\t14\t24\tBB\t02\t500000\tEurope/Paris\tShared\n"
                              "P\t6\tShared\t15\t25\tBB\t03\t20000\tEurope/Paris\t\n");
  const Gazetteer g(p);
  EXPECT_EQ(g.size(), 6u);
  // Rule 3: 100,000 < 10 × 10,001, ambiguous; 100,000 ≥ 10 × 9,999, the big one.
  const std::string twin = usage_error([&] { g.resolve("Twin"); });
  EXPECT_NE(twin.find("\"Twin\": 2 places match"), std::string::npos) << twin;
  EXPECT_NE(twin.find("\"Twin, AA, 01\" (100,000); \"Twin, BB, 02\" (10,001)"), std::string::npos) << twin;
  EXPECT_EQ(g.find("Big").size(), 2u);
  EXPECT_EQ(g.resolve("Big").geonames_id, 3);
  // Rule 1, through qualifiers: a country by name or alias, a division by code or name.
  EXPECT_EQ(g.resolve("Twin, Beeland").geonames_id, 2);
  EXPECT_EQ(g.resolve("Twin, bland").geonames_id, 2);
  EXPECT_EQ(g.resolve("Twin, North Province").geonames_id, 1);
  EXPECT_EQ(g.resolve("Twin, 01, Aland").geonames_id, 1);
  EXPECT_EQ(g.resolve("Twin-Alt").geonames_id, 3);
  EXPECT_EQ(g.resolve("twin alt").geonames_id, 3);
  // Rule 2 before rule 3: with a country given, the one primary-name match wins over a larger
  // alternate-name match; without one, population decides.
  EXPECT_EQ(g.match("Shared, BB").size(), 2u);
  EXPECT_EQ(g.resolve("Shared, BB").geonames_id, 6);
  EXPECT_EQ(g.resolve("Shared").geonames_id, 5);
  usage_error([&] { g.resolve("Twin, Nowhere"); });
  usage_error([&] { g.resolve(" , "); });
}

TEST_F(GazetteerFile, BadFiles) {
  try {
    Gazetteer g(path("missing.tsv.gz"));
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitNoInput);
    EXPECT_NE(std::string(e.what()).find("missing.tsv.gz"), std::string::npos);
  }
  for (const std::string& text : {std::string("garbage\n"), std::string("# probe-tools gazetteer 1\nP\t1\tX\n"),
                                  std::string("# probe-tools gazetteer 1\nP\t1\tX\t95\t0\tAA\t\t0\tUTC\t\n"),
                                  std::string("# probe-tools gazetteer 1\n"), std::string("\x1f\x8b\x08garbage-gzip-data")}) {
    const std::string p = write("bad.tsv", text);
    EXPECT_THROW(Gazetteer{p}, DataError) << text;
  }
}

}  // namespace
}  // namespace probe
