// Private to libprobe: what the Radiance RGBE reader and writer (rgbe.h) share between
// io/rgbe_rle.cpp (pixels ↔ RGBE bytes, scanline run-length coding), io/rgbe_header.cpp (the
// text header and resolution line), io/rgbe_reader.cpp and io/rgbe_writer.cpp. Format: Radiance
// src/common/color.c (scanline encodings, colr_color/setcolr), header.c and resolu.c.
#pragma once

#include "probe/core/image.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace probe::rgbe_detail {

constexpr int kMaxDimension = 1 << 20;
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 31;
constexpr std::size_t kMaxHeaderBytes = std::size_t{4} << 20;
// Why: large read()s into our own buffer, not getc per byte (Radiance, OIIO), are where much of
// the speed comes from.
constexpr std::size_t kReadChunk = std::size_t{8} << 20;
// Radiance's fwritecolrs limits: shorter or longer scanlines are written flat; runs shorter
// than kMinRun are cheaper as literals.
constexpr int kMinRleWidth = 8;
constexpr int kMaxRleWidth = 0x7fff;
constexpr int kMinRun = 4;
constexpr int kMaxRun = 127;
constexpr int kMaxLiteral = 128;

// Bytes the decoders may read past the input's end and write past a scanline's planes.
constexpr std::size_t kSlack = 16;

// ---- pixels ↔ RGBE bytes (rgbe_rle.cpp)

// Converts one scanline held as four planes of width bytes (R, G, B, E) to float, as Radiance's
// colr_color does: (m + ½)·2^(e−136), and e = 0 as exactly 0.
void rgbe_planes_to_float(const std::uint8_t* planes, int width, float* r, float* g, float* b);

// The largest float below 2^127: its exponent byte is 255, the largest RGBE can hold. (At
// 2^127 and above Radiance's setcolr wraps the exponent byte to 0, i.e. black; we clamp.)
constexpr float kMaxEncodable = 0x1.fffffep126f;

inline float encodable(float v) {
  if (!(v > 0.0f)) return 0.0f;  // negative, zero and NaN
  return std::min(v, kMaxEncodable);
}

// As Radiance's setcolr: shared exponent of the largest channel, mantissas truncated.
// setcolr computes frexp(d, &e)·256/d in double, which is exactly 2^(8−e); here the exponent is
// read from the float's bits (d > 1e-32 is a normal float, so frexp's e is its biased exponent
// − 126) and the channels are scaled in float, exact for a power of two (tests/unit/io/rgbe_test:
// bit-identical to setcolr's formula on random and edge values).
inline void float_to_rgbe(float r, float g, float b, std::uint8_t out[4]) {
  r = encodable(r);
  g = encodable(g);
  b = encodable(b);
  const float d = std::max({r, g, b});
  if (static_cast<double>(d) <= 1e-32) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  std::uint32_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  const std::uint32_t biased = bits >> 23;  // 21 … 253 for 1e-32 < d < 2^127
  const std::uint32_t scale_bits = (261 - biased) << 23;  // 2^(8 − e), e = biased − 126
  float scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  out[0] = static_cast<std::uint8_t>(r * scale);
  out[1] = static_cast<std::uint8_t>(g * scale);
  out[2] = static_cast<std::uint8_t>(b * scale);
  out[3] = static_cast<std::uint8_t>(biased + 2);  // e + 128
}

// ---- scanline run-length coding (rgbe_rle.cpp)

enum class ScanStatus { kOk, kNeedMore, kBad };

struct ScanOutcome {
  ScanStatus status = ScanStatus::kOk;
  std::size_t used = 0;       // bytes the scanline took (kOk)
  bool rle = false;           // run-length encoded (either style)
  const char* problem = "";   // kBad: what is wrong
};

// Decodes one scanline from [p, p + n) into planes (4 × width bytes, see decode_new_style for
// the slack both need).
ScanOutcome decode_scanline(const std::uint8_t* p, std::size_t n, int width, std::uint8_t* planes);

// As decode_scanline, but a new-style scanline is only walked, not decoded (planes are then
// untouched): for finding where scanlines end.
ScanOutcome scanline_extent(const std::uint8_t* p, std::size_t n, int width, std::uint8_t* planes);

// Appends one channel of a new-style scanline, choosing runs as Radiance's fwritecolrs does:
// runs of ≥ kMinRun become run chunks, a lone short run just before one too, the rest literals.
void encode_channel(const std::uint8_t* v, int width, std::vector<std::uint8_t>& out);

// ---- file access (rgbe_reader.cpp)

// What set_rgbe_threads asked for (0: one per core).
int rgbe_threads();

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

// Opens path for reading; throws IoError(kExitNoInput) when it cannot, or it is a directory.
int open_for_reading(const std::string& path);

// A sliding window over the file, refilled with large reads.
class ChunkReader {
 public:
  ChunkReader(int fd, const std::string& path);

  const std::uint8_t* data() const { return buf_.get() + begin_; }
  std::size_t avail() const { return end_ - begin_; }
  bool at_eof() const { return eof_; }
  void consume(std::size_t n) { begin_ += n; }

  // Makes at least `want` bytes available unless the file ends first. kSlack more bytes past
  // the end are always allocated (not meaningful, but readable).
  void fill(std::size_t want) {
    if (avail() >= want || eof_) return;
    if (begin_ > 0) {
      std::memmove(buf_.get(), buf_.get() + begin_, avail());
      end_ -= begin_;
      begin_ = 0;
    }
    if (capacity_ < std::max(want, chunk_)) grow(std::max(want, chunk_));
    while (end_ < want && !eof_) read_some();
  }

 private:
  // Why: not a std::vector, whose zero-filling of 8 MiB would cost more than reading a small
  // file.
  void grow(std::size_t capacity);

  void read_some();

  int fd_;
  const std::string& path_;
  std::size_t chunk_ = kReadChunk;  // bytes to read at a time
  std::unique_ptr<std::uint8_t[]> buf_;
  std::size_t capacity_ = 0;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
};

// ---- the header (rgbe_header.cpp)

// The resolution line: the picture's size and row order (bottom_up: +Y, bottom row first).
struct Resolution {
  int width = 0;
  int height = 0;
  bool bottom_up = false;
};

// Reads the header up to and including the resolution line, filling meta; throws DataError.
Resolution read_header(ChunkReader& in, ImageMeta& meta, const std::string& path);

// Header lines kept in meta.extra by the reader and written back by the writer: Radiance's
// capture metadata, its colour correction (like EXPOSURE, history of the pixels as stored)
// and our own keys.
bool is_carried_key(std::string_view key);

}  // namespace probe::rgbe_detail
