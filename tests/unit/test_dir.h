// A fresh directory per test, named after it, so tests are safe under ctest -j.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// A fixture whose tests each get test_dir(), removed afterwards, with helpers to name and write
// files in it.
class TempDirTest : public ::testing::Test {
 protected:
  using Bytes = std::vector<std::uint8_t>;
  void SetUp() override { dir_ = test_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write_bytes(const std::string& name, const Bytes& bytes) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  std::filesystem::path dir_;
};

}  // namespace probe::testing
