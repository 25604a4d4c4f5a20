#include "probe/io/image_io.h"

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "test_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <thread>

#include <sys/stat.h>

namespace probe {
namespace {

namespace fs = std::filesystem;

int entries(const std::string& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

Image grey(int w, int h, float v) {
  Image img(w, h);
  for (int c = 0; c < 3; ++c) std::fill(img.plane(c), img.plane(c) + img.pixel_count(), v);
  return img;
}

TEST(ImageIo, SniffsContentNotExtension) {
  const std::string dir = probe::testing::test_dir();
  write_image(dir + "/a.hdr", grey(8, 4, 2.0f), WriteOptions{});
  fs::rename(dir + "/a.hdr", dir + "/a.exr");  // wrong extension on purpose
  auto src = open_image(dir + "/a.exr", ReadOptions{});
  EXPECT_EQ(src->meta().format, "rgbe");
}

TEST(ImageIo, MissingIsNoInputAndEmptyIsDataError) {
  const std::string dir = probe::testing::test_dir();
  try {
    open_image(dir + "/none.exr", ReadOptions{});
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitNoInput);
  }
  std::ofstream(dir + "/empty.exr").close();
  EXPECT_THROW(open_image(dir + "/empty.exr", ReadOptions{}), DataError);
  EXPECT_THROW(open_image(dir, ReadOptions{}), IoError);
}

TEST(ImageIo, NanIsCountedAndRefusedAtTheEnd) {
  const std::string dir = probe::testing::test_dir();
  Image img = grey(300, 150, 1.0f);
  img.at(1, 5, 3) = std::numeric_limits<float>::quiet_NaN();
  img.at(0, 7, 140) = std::numeric_limits<float>::infinity();
  WriteOptions f;
  f.half = false;
  write_exr(dir + "/nan.exr", img, f);
  try {
    read_image(dir + "/nan.exr", ReadOptions{});
    FAIL();
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("1 NaN and 1 Inf"), std::string::npos) << m;
    EXPECT_NE(m.find("(5, 3)"), std::string::npos) << m;
  }
  ReadOptions zero;
  zero.nan = NanPolicy::kZero;
  PixelCensus census;
  Image back = read_image(dir + "/nan.exr", zero, &census);
  EXPECT_EQ(census.nan, 1u);
  EXPECT_EQ(census.inf, 1u);
  EXPECT_EQ(back.at(1, 5, 3), 0.0f);
  EXPECT_EQ(back.at(0, 7, 140), 0.0f);
}

TEST(ImageIo, NegativesBecomeZeroAndAreCounted) {
  const std::string dir = probe::testing::test_dir();
  Image img = grey(4, 2, 1.0f);
  img.at(2, 3, 1) = -0.5f;
  write_image(dir + "/n.pfm", img, WriteOptions{});
  PixelCensus c;
  Image back = read_image(dir + "/n.pfm", ReadOptions{}, &c);
  EXPECT_EQ(c.negative, 1u);
  EXPECT_EQ(c.first_negative_x, 3);
  EXPECT_EQ(c.first_negative_y, 1);
  EXPECT_EQ(back.at(2, 3, 1), 0.0f);
}

TEST(ImageIo, AtomicOutputLeavesNothingUntilCommit) {
  const std::string dir = probe::testing::test_dir();
  {
    AtomicOutput out(dir + "/x.exr");
    EXPECT_EQ(extension_of(out.temp_path()), "exr");
    EXPECT_TRUE(fs::exists(out.temp_path()));
    EXPECT_FALSE(fs::exists(dir + "/x.exr"));
  }  // never committed: the temporary goes
  EXPECT_EQ(entries(dir), 0);
  write_image(dir + "/x.exr", grey(4, 2, 1.0f), WriteOptions{});
  EXPECT_TRUE(fs::exists(dir + "/x.exr"));
  EXPECT_EQ(entries(dir), 1);
  EXPECT_EQ((fs::status(dir + "/x.exr").permissions() & fs::perms::owner_read), fs::perms::owner_read);
}

TEST(ImageIo, UnwritableOutputIsCantCreate) {
  try {
    AtomicOutput out("/nonexistent-probe-dir/x.exr");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
  }
}

TEST(ImageIo, FailedWriteKeepsOldTarget) {
  const std::string dir = probe::testing::test_dir();
  write_image(dir + "/x.exr", grey(4, 2, 1.0f), WriteOptions{});
  WriteOptions bad;
  bad.compression = "lzma";  // unknown: the writer throws before anything is renamed
  EXPECT_THROW(write_image(dir + "/x.exr", grey(4, 2, 9.0f), bad), UsageError);
  EXPECT_EQ(read_image(dir + "/x.exr", ReadOptions{}).at(0, 0, 0), 1.0f);
  EXPECT_EQ(entries(dir), 1);
}

TEST(ImageIo, ExtensionAndSameFile) {
  EXPECT_EQ(extension_of("a/b.c/D.EXR"), "exr");
  EXPECT_EQ(extension_of("a/b.c/noext"), "");
  EXPECT_EQ(extension_of(".hidden"), "");
  const std::string dir = probe::testing::test_dir();
  std::ofstream(dir + "/f").put('x');
  EXPECT_TRUE(same_file(dir + "/f", dir + "/../" + fs::path(dir).filename().string() + "/f"));
  EXPECT_FALSE(same_file(dir + "/f", dir + "/g"));
}

// Regression: a symlinked output lost its link (the link itself was replaced by a file).
TEST(ImageIo, AtomicOutputFollowsSymlinks) {
  const std::string dir = probe::testing::test_dir();
  std::ofstream(dir + "/real.exr").put('x');
  fs::create_symlink("real.exr", dir + "/link.exr");
  fs::create_symlink("new.exr", dir + "/dangling.exr");
  write_image(dir + "/link.exr", grey(4, 2, 2.0f), WriteOptions{});
  write_image(dir + "/dangling.exr", grey(4, 2, 3.0f), WriteOptions{});
  EXPECT_TRUE(fs::is_symlink(dir + "/link.exr"));
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.exr"));
  EXPECT_EQ(read_image(dir + "/real.exr", ReadOptions{}).at(0, 0, 0), 2.0f);
  EXPECT_EQ(read_image(dir + "/new.exr", ReadOptions{}).at(0, 0, 0), 3.0f);
  EXPECT_EQ(entries(dir), 4);
}

// Regression: a FIFO (like a device node) was replaced by a regular file.
TEST(ImageIo, AtomicOutputWritesThroughWhatIsNotARegularFile) {
  const std::string dir = probe::testing::test_dir();
  const std::string fifo = dir + "/pipe.exr";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] {
    std::ifstream in(fifo, std::ios::binary);
    got.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  });
  {
    AtomicOutput out(fifo);
    EXPECT_TRUE(out.written_through());
    out.write([](const std::string& temp) { std::ofstream(temp) << "through"; });
    out.commit();
  }
  reader.join();
  EXPECT_EQ(got, "through");
  EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
  EXPECT_EQ(entries(dir), 1);
}

TEST(ImageIo, OutputSetRefusesOneFileTwiceAndCommitsAllOrNone) {
  const std::string dir = probe::testing::test_dir();
  {
    OutputSet set;
    set.add(dir + "/a.json", "-o");
    EXPECT_THROW(set.add(dir + "/../" + fs::path(dir).filename().string() + "/a.json", "--lights-out"), UsageError);
  }
  std::ofstream(dir + "/b.json").put('x');
  fs::create_symlink("b.json", dir + "/alias.json");
  {
    OutputSet set;
    set.add(dir + "/b.json", "-o");
    EXPECT_THROW(set.add(dir + "/alias.json", "--png"), UsageError);
  }
  EXPECT_EQ(entries(dir), 2);  // b.json and its link: no temporaries
  {
    OutputSet set;
    AtomicOutput* a = set.add(dir + "/a.txt", "-o");
    EXPECT_EQ(set.add("", "--none"), nullptr);
    a->write([](const std::string& t) { std::ofstream(t) << "a"; });
    EXPECT_THROW(set.add(dir + "/nodir/c.txt", "--truth"), IoError);
  }  // a later output could not be created: the first is never committed
  EXPECT_FALSE(fs::exists(dir + "/a.txt"));
  EXPECT_EQ(entries(dir), 2);
  OutputSet set;
  set.add(dir + "/a.txt", "-o")->write([](const std::string& t) { std::ofstream(t) << "a"; });
  set.add(dir + "/c.txt", "--truth")->write([](const std::string& t) { std::ofstream(t) << "c"; });
  set.commit();
  EXPECT_TRUE(fs::exists(dir + "/a.txt") && fs::exists(dir + "/c.txt"));
  EXPECT_EQ(entries(dir), 4);
}

// Regression: errors named the hidden temporary ("./.o.xyz.98XD1r.xyz") instead of the target.
TEST(ImageIo, WriteErrorsNameTheTarget) {
  const std::string dir = probe::testing::test_dir();
  AtomicOutput out(dir + "/o.xyz");
  try {
    out.write([](const std::string& temp) { throw DataError(temp, "cannot write this"); });
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), "\"" + dir + "/o.xyz\": cannot write this");
  }
}

}  // namespace
}  // namespace probe
