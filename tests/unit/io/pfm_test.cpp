#include "probe/io/pfm.h"

#include "probe/core/error.h"

#include "test_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace probe {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// Each test gets a directory of its own (safe under ctest -j).
class Pfm : public probe::testing::TempDirTest {};

Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }

// Appends v in the given byte order, whatever the host's.
void append_float(Bytes& b, float v, bool little_endian) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) {
    const int shift = little_endian ? 8 * i : 8 * (3 - i);
    b.push_back(static_cast<std::uint8_t>(bits >> shift));
  }
}

Image read_pfm(const std::string& p) {
  auto src = open_pfm(p);
  return read_all(*src);
}

void expect_data_error(const std::string& p, const std::string& needle) {
  try {
    read_pfm(p);
    ADD_FAILURE() << "no DataError for " << p;
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(Pfm, RoundTripsBitForBit) {
  Image img(5, 130);  // more rows than one strip, so strips reverse correctly
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        img.at(c, x, y) = static_cast<float>((c + 1) * 1e-3 * (y * 7 + x) - 0.2);
  img.at(1, 2, 3) = 1e30f;
  img.at(2, 4, 129) = std::nanf("");
  const std::string p = path("rt.pfm");
  write_pfm(p, img);
  const Image back = read_pfm(p);
  ASSERT_EQ(back.width(), 5);
  ASSERT_EQ(back.height(), 130);
  EXPECT_EQ(back.meta.format, "pfm");
  EXPECT_EQ(back.meta.pixel_type, "float");
  EXPECT_EQ(back.meta.extra.at("pfm:scale"), "1");
  EXPECT_EQ(std::memcmp(back.plane(0), img.plane(0), img.pixel_count() * 3 * sizeof(float)), 0);
  // The writer's header and bottom-up order, as other readers expect.
  std::ifstream in(p, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(all.substr(0, 13), "PF\n5 130\n-1.0");
  float first;
  std::memcpy(&first, all.data() + 14, 4);  // little-endian host: the bottom-left red value
  EXPECT_EQ(first, img.at(0, 0, 129));
}

TEST_F(Pfm, ReadsBothByteOrdersTopDown) {
  for (bool little : {true, false}) {
    SCOPED_TRACE(little ? "little endian" : "big endian");
    Bytes b = text(little ? "PF\n2 3\n-2.5\n" : "PF 2 3 4.0\n");
    for (int file_row = 0; file_row < 3; ++file_row) {  // bottom row first
      for (int x = 0; x < 2; ++x)
        for (int c = 0; c < 3; ++c) append_float(b, 100.0f * file_row + 10.0f * x + c, little);
    }
    const Image img = read_pfm(write_bytes("order.pfm", b));
    ASSERT_EQ(img.width(), 2);
    ASSERT_EQ(img.height(), 3);
    EXPECT_EQ(img.at(0, 0, 0), 200.0f);  // top row is the file's last
    EXPECT_EQ(img.at(2, 1, 0), 212.0f);
    EXPECT_EQ(img.at(1, 1, 2), 11.0f);
    EXPECT_EQ(img.meta.extra.at("pfm:scale"), little ? "2.5" : "4");
    EXPECT_EQ(img.meta.source_channels, 3);
  }
}

TEST_F(Pfm, GreyGivesEqualChannels) {
  Bytes b = text("Pf\n3 2\n-1.0\n");
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f}) append_float(b, v, true);
  const Image img = read_pfm(write_bytes("grey.pfm", b));
  EXPECT_EQ(img.meta.source_channels, 1);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(img.at(c, 0, 0), 4.0f);
    EXPECT_EQ(img.at(c, 2, 1), 3.0f);
  }
}

TEST_F(Pfm, TruncatedDataNamesTheRow) {
  Image img(4, 10);
  const std::string good = path("good.pfm");
  write_pfm(good, img);
  const auto size = fs::file_size(good);
  // Keep the header and 6.5 of 10 rows (48 bytes each): file rows 0–5 and half of row 6,
  // so the data ends in image row 10 − 1 − 6 = 3.
  const std::size_t header = std::string("PF\n4 10\n-1.0\n").size();
  fs::resize_file(good, header + 6 * 48 + 24);
  expect_data_error(good, "ends in row 3");
  fs::resize_file(good, header);
  expect_data_error(good, "ends in row 9");
  EXPECT_GT(size, header);
}

TEST_F(Pfm, RefusesBadHeaders) {
  expect_data_error(write_bytes("empty.pfm", {}), "empty");
  expect_data_error(write_bytes("magic.pfm", text("P6\n1 1\n255\n...")), "not a PFM");
  expect_data_error(write_bytes("neg.pfm", text("PF\n-3 2\n-1\n")), "width -3");
  expect_data_error(write_bytes("zero.pfm", text("PF\n3 0\n-1\n")), "height 0");
  expect_data_error(write_bytes("huge.pfm", text("PF\n3 99999999999\n-1\n")), "out of range");
  expect_data_error(write_bytes("big.pfm", text("PF\n1048576 1048576\n-1\n")), "too large");
  expect_data_error(write_bytes("scale.pfm", text("PF\n3 2\n0\n")), "scale");
  expect_data_error(write_bytes("nan.pfm", text("PF\n3 2\nnan\n")), "scale");
  expect_data_error(write_bytes("short.pfm", text("PF\n3 2")), "incomplete");
  expect_data_error(write_bytes("nosep.pfm", text("PF3 2 -1\n")), "whitespace");
}

TEST_F(Pfm, MissingFileIsNoInput) {
  try {
    open_pfm(path("absent.pfm"));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitNoInput);
  }
}

TEST_F(Pfm, UncreatableOutputIsCantCreate) {
  try {
    write_pfm(path("no/such/dir/x.pfm"), Image(2, 2));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
  }
}

TEST_F(Pfm, SniffsTheMagic) {
  const auto sniff = [](const std::string& s) {
    return looks_like_pfm(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  };
  EXPECT_TRUE(sniff("PF\n1 1\n"));
  EXPECT_TRUE(sniff("Pf 1 1"));
  EXPECT_FALSE(sniff("PF"));
  EXPECT_FALSE(sniff("P6\n"));
  EXPECT_FALSE(sniff("PFX"));
}

}  // namespace
}  // namespace probe
