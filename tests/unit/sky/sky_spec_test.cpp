#include "probe/sky/sky_spec.h"

#include "probe/core/error.h"

#include <gtest/gtest.h>

#include <string>

namespace probe {
namespace {

TEST(SkySpec, ParsesNamesAndWritesThemBack) {
  for (const char* name : {"cie:1", "cie:12", "cie:15", "cie-custom:4,-0.7,0,-1,0", "cie-clear",
                           "ies-partly-cloudy", "cie-overcast", "radiance-intermediate",
                           "perez:2.5,0.2"}) {
    EXPECT_EQ(parse_sky_spec(name).name(), name);
  }
  EXPECT_EQ(parse_sky_spec("cie:7").cie.c, 5.0);
  EXPECT_EQ(parse_sky_spec("perez:1.2,0.35").perez_delta, 0.35);
  for (const char* bad : {"", "cie", "cie:0", "cie:16", "cie:1.5", "cie:+3", "cie-custom:1,2,3,4",
                          "cie-custom:4,0.7,0,-1,0", "perez", "perez:2", "perez:2,x", "sunny",
                          "cie-clear:1", "perez:nan,0.2"}) {
    EXPECT_THROW(parse_sky_spec(bad), UsageError) << bad;
  }
  try {
    parse_sky_spec("sunny");
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("ies-partly-cloudy"), std::string::npos);
  }
}

}  // namespace
}  // namespace probe
