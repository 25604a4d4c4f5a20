// write_exr_core (the core-API + libdeflate ZIP writer) checked through independent decoders:
// OpenEXR's C++ reader (Imf::InputFile) must give back exactly the samples Imath::half (or the
// floats themselves) would, and the header must hold the same attributes as the C++ writer's.
#include "io/exr_core_writer.h"  // private header (libprobe/src)

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "env_guard.h"
#include "test_dir.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIO.h>
#include <ImfThreading.h>
#include <ImfVersion.h>
#include <Imath/half.h>
#include <openexr.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <vector>

namespace probe {
namespace {

using probe::testing::EnvGuard;

// Three threads, so the compress-ahead window and the in-order hand-off are what is tested.
class ExrCoreWriterTest : public probe::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    saved_threads_ = Imf::globalThreadCount();
    set_exr_threads(3);
  }
  void TearDown() override {
    Imf::setGlobalThreadCount(saved_threads_);
    TempDirTest::TearDown();
  }

 private:
  int saved_threads_ = 0;
};

// Values covering every kind of half: signs, zeros, subnormals, normals near both ends, exact
// ties for rounding, Inf and NaN, plus a smooth part so chunks do compress.
Image pattern(int w, int h, unsigned seed) {
  Image img(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float special[] = {0.0f, -0.0f, 65504.0f, -65504.0f, 6.1035156e-5f, 5.96e-8f, 2.98e-8f,
                           1.0f + 1.0f / 2048.0f,  // a tie: rounds to even
                           std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(),
                           std::numeric_limits<float>::quiet_NaN()};
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float smooth = 0.5f * (c + 1) + 0.01f * x + 0.1f * y;
        float v = smooth + u(rng) * std::ldexp(1.0f, (x % 40) - 30);
        if ((x * 7 + y * 3 + c) % 97 == 0) v = special[(x + y + c) % std::size(special)];
        img.at(c, x, y) = v;
      }
  return img;
}

// A channel's samples as stored, read by OpenEXR's C++ library in the file's own type.
struct Decoded {
  Imf::PixelType type = Imf::HALF;
  std::vector<std::uint8_t> planes[3];  // R, G, B
};

Decoded read_with_openexr(const std::string& f) {
  Imf::InputFile in(f.c_str());
  const Imath::Box2i dw = in.header().dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  Decoded d;
  d.type = in.header().channels().findChannel("R")->type;
  const std::size_t bytes = d.type == Imf::HALF ? 2 : 4;
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    d.planes[c].assign(bytes * w * h, 0);
    fb.insert(names[c], Imf::Slice::Make(d.type, d.planes[c].data(), dw, bytes, bytes * w));
  }
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  return d;
}

// img's samples as a writer must store them: Imath::half bits (little-endian), or the floats.
std::vector<std::uint8_t> expected_plane(const Image& img, int c, bool half) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < img.pixel_count(); ++i) {
    const float v = img.plane(c)[i];
    if (half) {
      const std::uint16_t b = Imath::half(v).bits();
      out.push_back(static_cast<std::uint8_t>(b));
      out.push_back(static_cast<std::uint8_t>(b >> 8));
    } else {
      std::uint8_t raw[4];
      std::memcpy(raw, &v, 4);
      out.insert(out.end(), raw, raw + 4);
    }
  }
  return out;
}

std::vector<unsigned char> slurp(const std::string& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// In-memory sink for Attribute::writeValueTo, to compare attribute values byte for byte.
class MemoryStream final : public Imf::OStream {
 public:
  MemoryStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override { bytes_.append(c, static_cast<std::size_t>(n)); }
  std::uint64_t tellp() override { return bytes_.size(); }
  void seekp(std::uint64_t) override {}
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Every attribute of f's header as name → type and serialized value.
std::map<std::string, std::string> attributes(const std::string& f) {
  Imf::InputFile in(f.c_str());
  std::map<std::string, std::string> out;
  for (auto it = in.header().begin(); it != in.header().end(); ++it) {
    MemoryStream s;
    it.attribute().writeValueTo(s, Imf::EXR_VERSION);
    out[it.name()] = std::string(it.attribute().typeName()) + ":" + s.bytes();
  }
  return out;
}

TEST_F(ExrCoreWriterTest, HalfAndFloatDecodeByOpenExrToExactlyTheWrittenSamples) {
  struct Size {
    int w, h;
  };
  // Width 1, a single pixel, heights that are and are not multiples of 16, a wide short one.
  for (const Size s : {Size{37, 301}, Size{1, 1}, Size{1, 33}, Size{5, 16}, Size{2000, 17}})
    for (const bool half : {true, false})
      for (const char* compression : {"zip", "zips"}) {
        const std::string f = path(std::to_string(s.w) + "x" + std::to_string(s.h) +
                                   (half ? "_half_" : "_float_") + compression + ".exr");
        const Image img = pattern(s.w, s.h, 11u * s.w + s.h);
        ASSERT_TRUE(write_exr_core(f, img, half, compression)) << f;
        const Decoded d = read_with_openexr(f);
        EXPECT_EQ(d.type, half ? Imf::HALF : Imf::FLOAT) << f;
        for (int c = 0; c < 3; ++c)
          EXPECT_TRUE(d.planes[c] == expected_plane(img, c, half)) << f << " plane " << c;
        Imf::InputFile in(f.c_str());
        EXPECT_EQ(in.header().compression(),
                  std::string(compression) == "zip" ? Imf::ZIP_COMPRESSION : Imf::ZIPS_COMPRESSION);
        EXPECT_TRUE(in.isComplete()) << f;
      }
}

TEST_F(ExrCoreWriterTest, HalfConversionMatchesImathAcrossTheFloatRange) {
  // Float bit patterns 4096 apart (so the 13 dropped bits are 0 or exactly a tie, 0x1000),
  // plus as many with random low bits, plus every pattern within 64 of each boundary of the
  // fast (SSE2, normal halves) path: subnormal/normal, overflow, Inf/NaN, underflow to zero.
  std::vector<std::uint32_t> bits;
  std::mt19937 rng(17);
  for (std::uint64_t b = 0; b < (1ull << 32); b += 4096) {
    bits.push_back(static_cast<std::uint32_t>(b));
    bits.push_back(static_cast<std::uint32_t>(b + (rng() & 4095u)));
  }
  for (const std::uint32_t edge : {0x38800000u, 0x477ff000u, 0x7f800000u, 0x33000000u, 0x33000001u})
    for (const std::uint32_t sign : {0u, 0x80000000u})
      for (int d = -64; d < 64; ++d) bits.push_back((edge + static_cast<std::uint32_t>(d)) | sign);
  const int w = 1024, h = static_cast<int>((bits.size() + 3 * w - 1) / (3 * w));
  Image img(w, h);
  for (std::size_t i = 0; i < bits.size(); ++i)
    std::memcpy(img.plane(static_cast<int>(i / img.pixel_count())) + i % img.pixel_count(), &bits[i], 4);
  ASSERT_TRUE(write_exr_core(path("sweep.exr"), img, true, "zip"));
  const Decoded d = read_with_openexr(path("sweep.exr"));
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(d.planes[c] == expected_plane(img, c, true)) << c;
}

TEST_F(ExrCoreWriterTest, HalfRangeLimitIs65504) {
  // 65504 is the largest half: it stays half; the next float up switches the file to float.
  Image img = pattern(33, 18, 6);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
      if (!std::isfinite(img.plane(c)[i]) || std::fabs(img.plane(c)[i]) > 65504.0f) img.plane(c)[i] = 0.5f;
  img.at(2, 32, 17) = -65504.0f;
  EXPECT_TRUE(write_exr(path("max.exr"), img, WriteOptions{}).empty());
  EXPECT_EQ(read_with_openexr(path("max.exr")).type, Imf::HALF);
  img.at(0, 31, 17) = std::nextafter(65504.0f, 1e9f);
  EXPECT_EQ(write_exr(path("over.exr"), img, WriteOptions{}).size(), 1u);
  EXPECT_EQ(read_with_openexr(path("over.exr")).type, Imf::FLOAT);
}

TEST_F(ExrCoreWriterTest, OneThreadGivesTheSameFile) {
  // The file's bytes may not depend on how chunks were shared out: chunks are written in order.
  const Image img = pattern(300, 200, 5);
  write_exr_core(path("three.exr"), img, true, "zip");
  Imf::setGlobalThreadCount(0);
  write_exr_core(path("one.exr"), img, true, "zip");
  EXPECT_EQ(slurp(path("three.exr")), slurp(path("one.exr")));
}

TEST_F(ExrCoreWriterTest, SamePixelsAndAttributesAsTheCppWriter) {
  Image img = pattern(123, 77, 3);
  img.meta.layout = "latlong";
  img.meta.orientation_deg = 12.5;
  img.meta.nits_per_unit = 250.0;
  img.meta.colorspace = "lin_rec709";
  img.meta.lights_json = R"([{"kind":"sun","azimuth_deg":120.5}])";
  Chromaticities ch;
  ch.red = {0.64, 0.33};
  ch.green = {0.30, 0.60};
  ch.blue = {0.15, 0.06};
  ch.white = {0.3127, 0.3290};
  img.meta.chromaticities = ch;
  img.meta.extra["capDate"] = "2024:06:01 12:00:00";
  for (const char* k : {"utcOffset", "latitude", "longitude", "altitude"}) img.meta.extra[k] = "-7.25";
  for (const char* layout : {"latlong", "cube-strip", "angular"}) {
    img.meta.layout = layout;
    for (const bool half : {true, false})
      for (const char* compression : {"zip", "zips"}) {
        WriteOptions opt;
        opt.half = half;
        opt.compression = compression;
        const std::string stem = std::string(layout) + (half ? "_h_" : "_f_") + compression;
        const std::string fresh = path(stem + "_core.exr"), old = path(stem + "_cpp.exr");
        {
          EnvGuard on(nullptr);
          EXPECT_TRUE(write_exr(fresh, img, opt).empty());
        }
        {
          EnvGuard off("0");
          EXPECT_TRUE(write_exr(old, img, opt).empty());
        }
        // Different deflate encoders: the bytes differ, so the new path did write `fresh`.
        EXPECT_NE(slurp(fresh), slurp(old)) << stem;
        const Decoded a = read_with_openexr(fresh), b = read_with_openexr(old);
        EXPECT_EQ(a.type, b.type);
        for (int c = 0; c < 3; ++c) EXPECT_TRUE(a.planes[c] == b.planes[c]) << stem << " plane " << c;
        const auto want = attributes(old), got = attributes(fresh);
        for (const auto& [name, value] : want) {
          const auto it = got.find(name);
          EXPECT_TRUE(it != got.end() && it->second == value) << stem << ": attribute " << name;
        }
        // Why one extra: OpenEXR's core library always stores the part's "type", which the C++
        // writer leaves out of single-part files; "scanlineimage" is what readers assume then.
        for (const auto& entry : got)
          if (entry.first == "type")
            EXPECT_EQ(entry.second, "string:scanlineimage") << stem;
          else
            EXPECT_EQ(want.count(entry.first), 1u) << stem << ": extra " << entry.first;
        EXPECT_EQ(want.count("probe:lights"), 1u);
        EXPECT_EQ(want.count("chromaticities"), 1u);
        EXPECT_EQ(want.count("envmap"), std::string(layout) == "angular" ? 0u : 1u);
        // Our reader gives the same metadata from both.
        auto sa = open_exr(fresh), sb = open_exr(old);
        EXPECT_EQ(sa->meta().extra, sb->meta().extra);
        EXPECT_EQ(sa->meta().lights_json, img.meta.lights_json);
        EXPECT_EQ(sa->meta().colorspace, img.meta.colorspace);
      }
  }
}

TEST_F(ExrCoreWriterTest, ValuesBeyondHalfRangeSwitchToFloatWithANote) {
  // Regression guard (as for the C++ path): a sun of 1e6 as half would be Inf.
  Image img = pattern(40, 20, 9);
  img.at(1, 2, 1) = 1.0e6f;
  EnvGuard on(nullptr);
  const auto notes = write_exr(path("sun.exr"), img, WriteOptions{});
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("65504"), std::string::npos);
  const Decoded d = read_with_openexr(path("sun.exr"));
  EXPECT_EQ(d.type, Imf::FLOAT);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(d.planes[c] == expected_plane(img, c, false)) << c;
}

TEST_F(ExrCoreWriterTest, IncompressibleChunksAreStoredRawAndStillRead) {
  // Random bits do not deflate: every chunk must be stored as raw samples (packed size ==
  // unpacked size), which OpenEXR reads as such.
  Image img(64, 40);
  std::mt19937 rng(1);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < img.pixel_count(); ++i) {
      const std::uint32_t bits = rng();
      std::memcpy(&img.plane(c)[i], &bits, 4);
    }
  ASSERT_TRUE(write_exr_core(path("noise.exr"), img, false, "zip"));
  const Decoded d = read_with_openexr(path("noise.exr"));
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(d.planes[c] == expected_plane(img, c, false)) << c;

  exr_context_t ctx = nullptr;
  ASSERT_EQ(exr_start_read(&ctx, path("noise.exr").c_str(), nullptr), EXR_ERR_SUCCESS);
  int raw = 0;
  for (int y = 0; y < img.height(); y += 16) {
    exr_chunk_info_t ci;
    ASSERT_EQ(exr_read_scanline_chunk_info(ctx, 0, y, &ci), EXR_ERR_SUCCESS);
    raw += ci.packed_size == ci.unpacked_size;
  }
  exr_finish(&ctx);
  EXPECT_EQ(raw, 3);
}

TEST_F(ExrCoreWriterTest, TheSwitchTurnsItOffAndOtherCompressionsAreNotItsJob) {
  const Image img = pattern(8, 8, 2);
  {
    EnvGuard off("0");
    EXPECT_FALSE(write_exr_core(path("a.exr"), img, true, "zip"));
  }
  EXPECT_FALSE(write_exr_core(path("b.exr"), img, true, "piz"));
  EXPECT_FALSE(std::filesystem::exists(path("a.exr")));
  EXPECT_FALSE(std::filesystem::exists(path("b.exr")));
}

TEST_F(ExrCoreWriterTest, CannotCreateIs73AndWriteFailureIs74) {
  const Image img = pattern(500, 300, 4);
  try {
    write_exr_core(path("no/such/dir/a.exr"), img, true, "zip");
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitCantCreate);
    EXPECT_NE(std::string(e.what()).find("no/such/dir/a.exr"), std::string::npos) << e.what();
  }
  // A full disk: /dev/full accepts open() and fails every write with ENOSPC.
  if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no writable /dev/full";
  try {
    write_exr_core("/dev/full", img, true, "zip");
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_EQ(e.exit_code(), kExitIo) << e.what();
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
  // Regression: the core library's own file handling (EXR_WRITE_FILE_DIRECTLY) unlinks the
  // path when a write fails; run as root, that deleted /dev/full.
  EXPECT_TRUE(std::filesystem::exists("/dev/full"));
}

TEST_F(ExrCoreWriterTest, OpenImageIoReadsTheFileAsTheCppWritersFile) {
  // A third decoder: oiiotool --diff of the new file against the C++ writer's must find no
  // difference, and --info -v must show our attributes.
  if (::access("/usr/bin/oiiotool", X_OK) != 0) GTEST_SKIP() << "no oiiotool";
  Image img = pattern(257, 35, 8);
  for (int c = 0; c < 3; ++c)  // no NaN/Inf: --diff counts them as differences
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
      if (!std::isfinite(img.plane(c)[i])) img.plane(c)[i] = 1.0f;
  img.meta.layout = "latlong";
  img.meta.nits_per_unit = 250.0;
  const std::string fresh = path("core.exr"), old = path("cpp.exr");
  write_exr_core(fresh, img, true, "zip");
  {
    EnvGuard off("0");
    write_exr(old, img, WriteOptions{});
  }
  const std::string out = path("info.txt");
  ASSERT_EQ(std::system(("oiiotool --info -v " + fresh + " > " + out + " 2>&1").c_str()), 0);
  std::stringstream info;
  info << std::ifstream(out).rdbuf();
  EXPECT_NE(info.str().find("probe:layout: \"latlong\""), std::string::npos) << info.str();
  EXPECT_NE(info.str().find("zip"), std::string::npos) << info.str();
  EXPECT_EQ(std::system(("oiiotool " + fresh + " " + old + " --diff > " + out + " 2>&1").c_str()), 0);
}

}  // namespace
}  // namespace probe
