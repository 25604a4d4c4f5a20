// A fresh directory per test, named after it, so tests are safe under ctest -j.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace probe::testing {

inline std::string test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path p = std::filesystem::temp_directory_path() / "probe-unit" /
                            (std::string(info->test_suite_name()) + "." + info->name() + "." +
                             std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace probe::testing
