#include "probe/core/text_file.h"

#include "probe/core/error.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace probe {
namespace {

using probe::testing::TempDirTest;
class TextFile : public TempDirTest {};

TEST_F(TextFile, ReadsWholeFilesWithinTheLimit) {
  std::ofstream(path("a.txt")) << "hello";
  EXPECT_EQ(read_text_file(path("a.txt"), 5), "hello");
  try {
    read_text_file(path("a.txt"), 4);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the limit of 4 bytes"), std::string::npos);
  }
}

// Regression: a directory read as an empty file (65) or a read error (74), not a missing input.
TEST_F(TextFile, DirectoryAndMissingAreNoInput) {
  std::filesystem::create_directory(path("d"));
  for (const std::string& p : {path("d"), path("nope")}) {
    try {
      read_text_file(p, 100);
      FAIL() << p;
    } catch (const IoError& e) {
      EXPECT_EQ(e.exit_code(), kExitNoInput) << p;
    }
    EXPECT_THROW(check_text_input(p), IoError);
  }
  EXPECT_NO_THROW(check_text_input("-"));
}

TEST(JsonDepth, CountsBracketsOutsideStrings) {
  EXPECT_NO_THROW(check_json_depth("[[[]]]", 3, "x"));
  EXPECT_THROW(check_json_depth("[[[[]]]]", 3, "x"), DataError);
  EXPECT_THROW(check_json_depth("{\"a\": {\"b\": [[]]}}", 3, "x"), DataError);
  EXPECT_NO_THROW(check_json_depth("[\"[[[[\\\"[[[\"]", 1, "x"));  // in a string, past an escaped quote
  EXPECT_NO_THROW(check_json_depth("[][][][]", 1, "x"));
}

}  // namespace
}  // namespace probe
