// The time notations of instant.h's second half. Expected instants come from the rules
// themselves (offset arithmetic, the EU and US daylight-saving rules, IERS leap seconds), not
// from our code.
#include "probe/io/codec.h"
#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/core/image.h"
#include "probe/capture/instant.h"
#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace probe {
namespace {

std::string iso(const ParsedTime& p) { return format_iso8601(p.utc); }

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

TEST(ParseTime, UtcAndOffsets) {
  EXPECT_EQ(iso(parse_time("2024-06-01T12:30:00Z")), "2024-06-01T12:30:00Z");
  EXPECT_EQ(iso(parse_time("2024-06-01t12:30z")), "2024-06-01T12:30:00Z");
  EXPECT_EQ(iso(parse_time("  2024-06-01 12:30:00Z ")), "2024-06-01T12:30:00Z");
  const ParsedTime p = parse_time("2024-06-01T15:30:00+03:00");
  EXPECT_EQ(iso(p), "2024-06-01T12:30:00Z");
  EXPECT_EQ(p.utc_offset_s, 10800.0);
  EXPECT_TRUE(p.zone.empty());
  EXPECT_EQ(iso(parse_time("2024-06-01T12:30:00.25-05:30")), "2024-06-01T18:00:00.250Z");
  EXPECT_EQ(iso(parse_time("2024-06-01T12:30:00,5+0530")), "2024-06-01T07:00:00.500Z");
  EXPECT_EQ(iso(parse_time("2024-06-01 12:30\xe2\x88\x92" "02")), "2024-06-01T14:30:00Z");  // U+2212
  // Offsets carry across the day, month and year.
  EXPECT_EQ(iso(parse_time("2024-01-01T01:00+05:00")), "2023-12-31T20:00:00Z");
  EXPECT_EQ(iso(parse_time("2024-02-29T23:00-02:00")), "2024-03-01T01:00:00Z");
  // An offset in the text wins over a zone.
  EXPECT_EQ(iso(parse_time("2024-06-01T12:00Z", "Europe/Moscow")), "2024-06-01T12:00:00Z");
  const ParsedTime frac = parse_time("2024-06-01T12:30:59.999999Z");
  EXPECT_NEAR(frac.utc.second, 59.999999, 1e-9);  // parsed digit by digit: rounding only
}

// IERS Bulletin C: positive leap seconds at the end of 1972-06-30, ..., 2005-12-31, 2016-12-31.
TEST(ParseTime, LeapSeconds) {
  const ParsedTime a = parse_time("2016-12-31T23:59:60Z");
  EXPECT_EQ(a.utc.second, 60.0);
  EXPECT_EQ(a.utc.day, 31);
  EXPECT_EQ(parse_time("2016-12-31T23:59:60.5Z").utc.second, 60.5);
  EXPECT_EQ(parse_time("1972-06-30T23:59:60Z").utc.month, 6);
  const ParsedTime b = parse_time("2017-01-01T02:59:60+03:00");
  EXPECT_EQ(b.utc.year, 2016);
  EXPECT_EQ(b.utc.hour, 23);
  EXPECT_EQ(b.utc.second, 60.0);
  EXPECT_NE(usage_error([] { parse_time("2024-06-30T23:59:60Z"); }).find("2024-06-30 had no leap second"),
            std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2016-12-31T12:59:60Z"); }).find("only 23:59:60 UTC"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2016-12-31T23:59:60", "UTC"); }).find("needs Z or an offset"),
            std::string::npos);
}

TEST(ParseTime, LocalTimesInZones) {
  // Moscow has kept +03:00 (MSK) all year since 2014; in 2010 its summer time was +04:00 (MSD).
  const ParsedTime m = parse_time("2024-06-01T12:00", "Europe/Moscow");
  EXPECT_EQ(iso(m), "2024-06-01T09:00:00Z");
  EXPECT_EQ(m.utc_offset_s, 10800.0);
  EXPECT_EQ(m.zone, "Europe/Moscow");
  EXPECT_EQ(m.abbreviation, "MSK");
  EXPECT_EQ(iso(parse_time("2010-07-01 12:00:00", "Europe/Moscow")), "2010-07-01T08:00:00Z");
  EXPECT_EQ(iso(parse_time("2024-06-01 12:30:00.5", "UTC")), "2024-06-01T12:30:00.500Z");
  EXPECT_NE(usage_error([] { parse_time("2024-06-01T12:00"); }).find("is a local time"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2024-06-01T12:00", "Mars/Olympus"); }).find("unknown time zone \"Mars/Olympus\""),
            std::string::npos);
}

// EU rule (Directive 2000/84/EC): summer time from 01:00 UTC on the last Sunday of March,
// 2024-03-31, when Berlin's clocks jump from 02:00 CET to 03:00 CEST.
TEST(ParseTime, SpringForwardGap) {
  const ParsedTime before = parse_time("2024-03-31T01:59", "Europe/Berlin");
  EXPECT_EQ(iso(before), "2024-03-31T00:59:00Z");
  EXPECT_EQ(before.abbreviation, "CET");
  const ParsedTime after = parse_time("2024-03-31T03:00", "Europe/Berlin");
  EXPECT_EQ(iso(after), "2024-03-31T01:00:00Z");
  EXPECT_EQ(after.abbreviation, "CEST");
  EXPECT_EQ(after.utc_offset_s, 7200.0);
  const std::string gap = usage_error([] { parse_time("2024-03-31T02:30", "Europe/Berlin"); });
  EXPECT_NE(gap.find("\"2024-03-31T02:30\" does not exist in Europe/Berlin"), std::string::npos) << gap;
  EXPECT_NE(gap.find("from 02:00 to 03:00"), std::string::npos) << gap;
  // The choice of occurrence does not make a gap exist.
  usage_error([] { parse_time("2024-03-31T02:00", "Europe/Berlin", AmbiguousLocalTime::kEarliest); });
}

// US rule (Energy Policy Act of 2005): standard time from 02:00 local on the first Sunday of
// November, 2024-11-03, when New York's 02:00 EDT (06:00 UTC) becomes 01:00 EST.
TEST(ParseTime, FallBackAmbiguity) {
  EXPECT_EQ(iso(parse_time("2024-11-03T00:59", "America/New_York")), "2024-11-03T04:59:00Z");
  EXPECT_EQ(iso(parse_time("2024-11-03T02:00", "America/New_York")), "2024-11-03T07:00:00Z");
  const std::string twice = usage_error([] { parse_time("2024-11-03T01:30", "America/New_York"); });
  EXPECT_NE(twice.find("happens twice in America/New_York"), std::string::npos) << twice;
  EXPECT_NE(twice.find("-04:00 EDT it is 2024-11-03T05:30:00Z"), std::string::npos) << twice;
  EXPECT_NE(twice.find("-05:00 EST 2024-11-03T06:30:00Z"), std::string::npos) << twice;
  const ParsedTime early = parse_time("2024-11-03T01:30", "America/New_York", AmbiguousLocalTime::kEarliest);
  EXPECT_EQ(iso(early), "2024-11-03T05:30:00Z");
  EXPECT_EQ(early.abbreviation, "EDT");
  const ParsedTime late = parse_time("2024-11-03T01:30", "America/New_York", AmbiguousLocalTime::kLatest);
  EXPECT_EQ(iso(late), "2024-11-03T06:30:00Z");
  EXPECT_EQ(late.utc_offset_s, -18000.0);
  // The same instant written with its offset is never ambiguous.
  EXPECT_EQ(iso(parse_time("2024-11-03T01:30-05:00")), "2024-11-03T06:30:00Z");
}

TEST(ParseTime, InvalidStrings) {
  for (const char* s : {"", "2024-06-01", "2024-6-1T12:00Z", "24-06-01T12:00Z", "2024-06-01T12Z",
                        "2024-06-01T12:00Zjunk", "2024-06-01T12:00:5Z", "2024-06-01T12:00:00.Z",
                        "2024-06-01T12:00+25:00", "2024-06-01T12:00+03:60", "2024-06-01T12:00+3",
                        "tomorrow", "2024-06-01  12:00Z", "2024/06/01 12:00Z", "2024:06:01 12:00:00"}) {
    const std::string e = usage_error([&] { parse_time(s, "UTC"); });
    EXPECT_NE(e.find("\"" + std::string(s).substr(0, 4)), std::string::npos) << s << ": " << e;
  }
  // Well-formed but out of range: the message names the field.
  EXPECT_NE(usage_error([] { parse_time("2024-13-01T00:00Z"); }).find("month 13"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2023-02-29T00:00Z"); }).find("day 29"), std::string::npos);
  EXPECT_NO_THROW(parse_time("2024-02-29T00:00Z"));  // a leap year
  EXPECT_NE(usage_error([] { parse_time("2024-06-01T24:00Z"); }).find("hour 24"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2024-06-01T12:60Z"); }).find("minute 60"), std::string::npos);
  EXPECT_NE(usage_error([] { parse_time("2024-06-01T12:00:61Z"); }).find("second"), std::string::npos);
}

ImageMeta meta_with(std::initializer_list<std::pair<const std::string, std::string>> extra) {
  ImageMeta m;
  m.extra = extra;
  return m;
}

TEST(CaptureTime, ExrCapDateAndUtcOffset) {
  // OpenEXR's ImfStandardAttributes.h: UTC == local time + utcOffset. Its StillLife.exr sample
  // has utcOffset 25200, i.e. Pacific daylight time (UTC−7).
  const auto c = capture_time(meta_with({{"capDate", "2002:06:23 10:00:00"}, {"utcOffset", "25200"}}));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->source, "capDate+utcOffset");
  EXPECT_EQ(iso(c->time), "2002-06-23T17:00:00Z");
  EXPECT_EQ(c->time.utc_offset_s, -25200.0);
  const auto msk = capture_time(meta_with({{"capDate", "2024:06:01 15:30:00"}, {"utcOffset", "-10800"}}));
  EXPECT_EQ(iso(msk->time), "2024-06-01T12:30:00Z");
  // Without an offset capDate is local time: a zone is needed.
  const auto z = capture_time(meta_with({{"capDate", "2024:06:01 15:30:00"}}), "Europe/Moscow");
  EXPECT_EQ(z->source, "capDate");
  EXPECT_EQ(iso(z->time), "2024-06-01T12:30:00Z");
  EXPECT_NE(usage_error([] { capture_time(meta_with({{"capDate", "2024:06:01 15:30:00"}})); })
                .find("give the time zone"),
            std::string::npos);
  EXPECT_THROW(capture_time(meta_with({{"capDate", "2002"}, {"utcOffset", "0"}})), DataError);
  EXPECT_THROW(capture_time(meta_with({{"capDate", "2002:13:01 00:00:00"}, {"utcOffset", "0"}})), DataError);
  EXPECT_THROW(capture_time(meta_with({{"capDate", "2002:06:23 10:00:00"}, {"utcOffset", "x"}})), DataError);
  EXPECT_THROW(capture_time(meta_with({{"capDate", "2002:06:23 10:00:00"}, {"utcOffset", "1e9"}})), DataError);
  EXPECT_FALSE(capture_time(ImageMeta{}));
  EXPECT_FALSE(capture_time(meta_with({{"latitude", "53.27"}})));
}

TEST(CaptureTime, RadianceGmtAndCapdate) {
  const auto both = capture_time(meta_with({{"GMT", "2024:06:01 12:30:00"}, {"CAPDATE", "2024:06:01 15:30:00"}}));
  ASSERT_TRUE(both);
  EXPECT_EQ(both->source, "GMT");
  EXPECT_EQ(iso(both->time), "2024-06-01T12:30:00Z");
  EXPECT_EQ(both->time.utc_offset_s, 10800.0);
  const auto local = capture_time(meta_with({{"CAPDATE", "2024:03:31 03:00:00"}}), "Europe/Berlin");
  EXPECT_EQ(local->source, "CAPDATE");
  EXPECT_EQ(iso(local->time), "2024-03-31T01:00:00Z");
  usage_error([] { capture_time(meta_with({{"CAPDATE", "2024:03:31 02:30:00"}}), "Europe/Berlin"); });
  EXPECT_THROW(capture_time(meta_with({{"GMT", "2024-06-01 12:30:00"}})), DataError);
}

class CaptureFile : public testing::TempDirTest {};

// The EXR reader carries capDate and utcOffset into ImageMeta::extra with OpenEXR's meaning.
TEST_F(CaptureFile, ThroughTheExrReader) {
  const std::string p = path("cap.exr");
  {
    Imf::Header h(2, 1);
    h.channels().insert("R", Imf::Channel(Imf::FLOAT));
    h.channels().insert("G", Imf::Channel(Imf::FLOAT));
    h.channels().insert("B", Imf::Channel(Imf::FLOAT));
    Imf::addCapDate(h, "2024:06:01 15:30:00");
    Imf::addUtcOffset(h, -10800.0f);
    std::vector<float> px(2, 1.0f);
    Imf::FrameBuffer fb;
    for (const char* c : {"R", "G", "B"})
      fb.insert(c, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()), sizeof(float), 2 * sizeof(float)));
    Imf::OutputFile out(p.c_str(), h);
    out.setFrameBuffer(fb);
    out.writePixels(1);
  }
  const auto src = open_exr(p);
  const auto c = capture_time(src->meta());
  ASSERT_TRUE(c);
  EXPECT_EQ(iso(c->time), "2024-06-01T12:30:00Z");
}

}  // namespace
}  // namespace probe
