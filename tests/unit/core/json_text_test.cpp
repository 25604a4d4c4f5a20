#include "probe/core/json_text.h"

#include <gtest/gtest.h>

namespace probe {
namespace {

// Regression: a name with invalid UTF-8 made nlohmann::json::dump throw type_error.316 (exit 70).
TEST(JsonText, InvalidUtf8BecomesReplacementCharacter) {
  nlohmann::ordered_json j;
  j["file"] = std::string("in\xff.exr");
  j["ok"] = "Брянск";
  EXPECT_EQ(json_text(j), "{\"file\":\"in\xef\xbf\xbd.exr\",\"ok\":\"Брянск\"}");
  EXPECT_EQ(json_text(j, 2), "{\n  \"file\": \"in\xef\xbf\xbd.exr\",\n  \"ok\": \"Брянск\"\n}");
}

}  // namespace
}  // namespace probe
