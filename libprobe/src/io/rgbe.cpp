// Radiance RGBE reader and writer. Format reference: Radiance src/common/color.c (scanline
// encodings, colr_color/setcolr), header.c and resolu.c (header and resolution string).
#include "probe/io/rgbe.h"
#include "probe/core/number_format.h"

#include "probe/core/error.h"
#include "probe/version.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace probe {
namespace {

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

// ---------------------------------------------------------------------------------------------
// Pixel conversion

// Why: Radiance's own colr_color decodes (m + ½)·2^(e−136), and e = 0 as exactly 0. Its
// encoder setcolr truncates each mantissa, so +½ puts the value at the centre of its
// quantisation step (unbiased); OIIO's m·2^(e−136) reads 0.2–0.4 % low on the largest channel
// (reference/anchors.md §4.4). The 2^(e−136) table avoids ldexp per pixel; products are exact
// in float (9 significant bits times a power of two, subnormals included).
std::array<float, 256> make_exponent_table() {
  std::array<float, 256> t{};
  t[0] = 0.0f;
  for (int e = 1; e < 256; ++e) t[e] = static_cast<float>(std::ldexp(1.0, e - 136));
  return t;
}
const std::array<float, 256> kExponentScale = make_exponent_table();

// Pixels [x0, x1) of one scanline held as four planes: R, G, B, E.
void planes_to_float_scalar(const std::uint8_t* pr, const std::uint8_t* pg,
                            const std::uint8_t* pb, const std::uint8_t* pe, int x0, int x1,
                            float* r, float* g, float* b) {
  for (int x = x0; x < x1; ++x) {
    const float s = kExponentScale[pe[x]];
    r[x] = (static_cast<float>(pr[x]) + 0.5f) * s;
    g[x] = (static_cast<float>(pg[x]) + 0.5f) * s;
    b[x] = (static_cast<float>(pb[x]) + 0.5f) * s;
  }
}

#if defined(__SSE2__)
// Zero-extends 16 bytes into four vectors of four 32-bit lanes.
void widen(__m128i v, __m128i out[4]) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i lo = _mm_unpacklo_epi8(v, zero);
  const __m128i hi = _mm_unpackhi_epi8(v, zero);
  out[0] = _mm_unpacklo_epi16(lo, zero);
  out[1] = _mm_unpackhi_epi16(lo, zero);
  out[2] = _mm_unpacklo_epi16(hi, zero);
  out[3] = _mm_unpackhi_epi16(hi, zero);
}

void convert_channel_block(const std::uint8_t* src, const __m128 scale[4], float* dst) {
  __m128i m[4];
  widen(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)), m);
  const __m128 half = _mm_set1_ps(0.5f);
  for (int k = 0; k < 4; ++k)
    _mm_storeu_ps(dst + 4 * k, _mm_mul_ps(_mm_add_ps(_mm_cvtepi32_ps(m[k]), half), scale[k]));
}

// Converts whole blocks of 16 pixels; returns how many pixels it did.
// Why: SSE2 (every x86-64) converts 16 pixels in about the time the scalar loop takes for 4.
// The scale 2^(e−136) is built in the float's exponent bits, (e − 9) << 23, which holds for
// e ≥ 10; e = 0 is masked to 0, and blocks holding e = 1…9 (subnormal scales, in practice
// never) go through the table.
int planes_to_float_sse2(const std::uint8_t* pr, const std::uint8_t* pg, const std::uint8_t* pb,
                         const std::uint8_t* pe, int width, float* r, float* g, float* b) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i one8 = _mm_set1_epi8(1);
  const __m128i eight8 = _mm_set1_epi8(8);
  const __m128i nine = _mm_set1_epi32(9);
  int x = 0;
  for (; x + 16 <= width; x += 16) {
    const __m128i e8 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pe + x));
    const __m128i em1 = _mm_sub_epi8(e8, one8);  // e = 0 wraps to 255
    if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_min_epu8(em1, eight8), em1)) != 0) {
      planes_to_float_scalar(pr, pg, pb, pe, x, x + 16, r, g, b);
      continue;
    }
    __m128i e[4];
    widen(e8, e);
    __m128 scale[4];
    for (int k = 0; k < 4; ++k) {
      const __m128i bits = _mm_slli_epi32(_mm_sub_epi32(e[k], nine), 23);
      scale[k] = _mm_castsi128_ps(_mm_andnot_si128(_mm_cmpeq_epi32(e[k], zero), bits));
    }
    convert_channel_block(pr + x, scale, r + x);
    convert_channel_block(pg + x, scale, g + x);
    convert_channel_block(pb + x, scale, b + x);
  }
  return x;
}
#endif

// One scanline held as four planes of width bytes: R, G, B, E.
void rgbe_planes_to_float(const std::uint8_t* planes, int width, float* r, float* g, float* b) {
  const std::uint8_t* pr = planes;
  const std::uint8_t* pg = planes + width;
  const std::uint8_t* pb = planes + 2 * std::size_t(width);
  const std::uint8_t* pe = planes + 3 * std::size_t(width);
  int x = 0;
#if defined(__SSE2__)
  x = planes_to_float_sse2(pr, pg, pb, pe, width, r, g, b);
#endif
  planes_to_float_scalar(pr, pg, pb, pe, x, width, r, g, b);
}

// The largest float below 2^127: its exponent byte is 255, the largest RGBE can hold. (At
// 2^127 and above Radiance's setcolr wraps the exponent byte to 0, i.e. black; we clamp.)
constexpr float kMaxEncodable = 0x1.fffffep126f;

float encodable(float v) {
  if (!(v > 0.0f)) return 0.0f;  // negative, zero and NaN
  return std::min(v, kMaxEncodable);
}

// As Radiance's setcolr: shared exponent of the largest channel, mantissas truncated
// (bit-identical to it for every value below 2^127, checked on 2·10^7 random pixels).
void float_to_rgbe(float r, float g, float b, std::uint8_t out[4]) {
  r = encodable(r);
  g = encodable(g);
  b = encodable(b);
  const double d = std::max({r, g, b});
  if (d <= 1e-32) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  int e = 0;
  const double scale = std::frexp(d, &e) * 256.0 / d;  // exactly 2^(8−e)
  out[0] = static_cast<std::uint8_t>(r * scale);
  out[1] = static_cast<std::uint8_t>(g * scale);
  out[2] = static_cast<std::uint8_t>(b * scale);
  out[3] = static_cast<std::uint8_t>(e + 128);
}

// ---------------------------------------------------------------------------------------------
// Scanline decoding, on bytes already in memory

enum class ScanStatus { kOk, kNeedMore, kBad };

struct ScanOutcome {
  ScanStatus status = ScanStatus::kOk;
  std::size_t used = 0;       // bytes the scanline took (kOk)
  bool rle = false;           // run-length encoded (either style)
  const char* problem = "";   // kBad: what is wrong
};

ScanOutcome need_more() { return {ScanStatus::kNeedMore, 0, false, ""}; }
ScanOutcome bad(const char* problem) { return {ScanStatus::kBad, 0, false, problem}; }

// Bytes the decoders may read past the input's end and write past a scanline's planes.
constexpr std::size_t kSlack = 16;

// Why: spans are at most 128 bytes; whole 16-byte blocks beat the `rep movs` GCC inlines for
// a variable-length memcpy/memset (the whole read ran 1.5× faster). They may overrun by up to
// 15 bytes (kSlack), into bytes that are decoded later or are spare.
void copy_span(std::uint8_t* dst, const std::uint8_t* src, int len) {
  for (int k = 0; k < len; k += 16) std::memcpy(dst + k, src + k, 16);
}
void fill_span(std::uint8_t* dst, std::uint8_t value, int len) {
  for (int k = 0; k < len; k += 16) std::memset(dst + k, value, 16);
}

// New style: after the (2, 2, hi, lo) marker, each of R, G, B, E as its own run-length record
// of chunks: count > 128 repeats the next byte count − 128 times, else count literal bytes.
// p must be readable kSlack bytes past n, planes writable kSlack bytes past 4 × width.
ScanOutcome decode_new_style(const std::uint8_t* p, std::size_t n, int width,
                             std::uint8_t* planes) {
  std::size_t i = 4;
  for (int c = 0; c < 4; ++c) {
    std::uint8_t* dst = planes + c * std::size_t(width);
    int x = 0;
    while (x < width) {
      if (i >= n) return need_more();
      const int code = p[i++];
      if (code > 128) {
        const int count = code - 128;
        if (count > width - x) return bad("a run overflows the scanline");
        if (i >= n) return need_more();
        fill_span(dst + x, p[i++], count);
        x += count;
      } else {
        if (code > width - x) return bad("a literal span overflows the scanline");
        if (n - i < std::size_t(code)) return need_more();
        copy_span(dst + x, p + i, code);
        i += code;
        x += code;
      }
    }
  }
  return {ScanStatus::kOk, i, true, ""};
}

// Old style and flat: four-byte pixels; after the first, a (1, 1, 1, n) pixel repeats the
// previous one n times, consecutive repeat pixels giving ever more significant count bytes.
ScanOutcome decode_old_style(const std::uint8_t* p, std::size_t n, int width,
                             std::uint8_t* planes) {
  const std::size_t w = width;
  std::size_t i = 0;
  std::size_t x = 0;
  int shift = 0;
  bool rle = false;
  while (x < w) {
    if (n - i < 4) return need_more();
    const std::uint8_t* px = p + i;
    i += 4;
    if (x > 0 && px[0] == 1 && px[1] == 1 && px[2] == 1) {
      // Why: past 5 count bytes (2^40) any nonzero count overflows; the cap keeps the shift
      // defined however many repeat pixels a hostile file chains.
      const std::uint64_t count = shift < 40 ? std::uint64_t{px[3]} << shift
                                             : (px[3] != 0 ? std::uint64_t{w} + 1 : 0);
      if (count > w - x) return bad("a repeat run overflows the scanline");
      for (int c = 0; c < 4; ++c) {
        std::uint8_t* plane = planes + c * w;
        std::memset(plane + x, plane[x - 1], count);
      }
      x += count;
      shift = std::min(shift + 8, 40);
      rle = true;
    } else {
      for (int c = 0; c < 4; ++c) planes[c * w + x] = px[c];
      ++x;
      shift = 0;
    }
  }
  return {ScanStatus::kOk, i, rle, ""};
}

// Decodes one scanline from [p, p + n) into planes (4 × width bytes, see decode_new_style for
// the slack both need).
ScanOutcome decode_scanline(const std::uint8_t* p, std::size_t n, int width,
                            std::uint8_t* planes) {
  if (n < 4) return need_more();
  // Why: a valid pixel always has a mantissa ≥ 128, so (2, 2, hi < 128, lo) marks new style.
  if (p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0) {
    if (((p[2] << 8) | p[3]) != width) return bad("its RLE length does not match the width");
    return decode_new_style(p, n, width, planes);
  }
  return decode_old_style(p, n, width, planes);
}

// ---------------------------------------------------------------------------------------------
// File access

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

int open_for_reading(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(kExitNoInput, path, std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw IoError(kExitNoInput, path, "is a directory");
  }
  return fd;
}

// A sliding window over the file, refilled with large reads.
class ChunkReader {
 public:
  ChunkReader(int fd, const std::string& path) : fd_(fd), path_(path) {
    // Why: a small file needs no 8 MiB buffer (the size is only a hint; fill grows past it).
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && std::size_t(st.st_size) < chunk_)
      chunk_ = std::size_t(st.st_size) + 1;  // + 1 to see the end in one read
  }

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
  void grow(std::size_t capacity) {
    std::unique_ptr<std::uint8_t[]> bigger(new std::uint8_t[capacity + kSlack]);
    if (end_ > 0) std::memcpy(bigger.get(), buf_.get(), end_);
    buf_ = std::move(bigger);
    capacity_ = capacity;
  }

  void read_some() {
    const ssize_t got = ::read(fd_, buf_.get() + end_, capacity_ - end_);
    if (got < 0) {
      if (errno == EINTR) return;
      throw IoError(kExitIo, path_, std::string("read failed: ") + std::strerror(errno));
    }
    if (got == 0) eof_ = true;
    end_ += static_cast<std::size_t>(got);
  }

  int fd_;
  const std::string& path_;
  std::size_t chunk_ = kReadChunk;  // bytes to read at a time
  std::unique_ptr<std::uint8_t[]> buf_;
  std::size_t capacity_ = 0;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
};

// ---------------------------------------------------------------------------------------------
// Header

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r\n\f\v";
  const auto first = s.find_first_not_of(ws);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(ws) - first + 1);
}

// Quotes a line from a file for an error message: short, printable.
std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 60)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (s.size() > 60) out += "...";
  return out + "'";
}

// Reads one '\n'-terminated line (without the terminator and a trailing '\r').
std::string next_header_line(ChunkReader& in, std::size_t& header_bytes,
                             const std::string& path) {
  std::size_t scanned = 0;
  for (;;) {
    const auto* begin = reinterpret_cast<const char*>(in.data());
    const void* nl =
        in.avail() > scanned ? std::memchr(begin + scanned, '\n', in.avail() - scanned) : nullptr;
    if (nl) {
      const std::size_t len = static_cast<const char*>(nl) - begin;
      header_bytes += len + 1;
      if (header_bytes > kMaxHeaderBytes) break;
      std::string line(begin, len);
      in.consume(len + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    scanned = in.avail();
    if (header_bytes + scanned > kMaxHeaderBytes) break;
    if (in.at_eof()) {
      throw DataError(path, header_bytes + scanned == 0 ? "empty file"
                                                         : "truncated Radiance header");
    }
    in.fill(in.avail() + 4096);
  }
  throw DataError(path, "Radiance header longer than 4 MiB (no end found)");
}

double parse_number(std::string_view key, std::string_view value, const std::string& path) {
  const std::string s(trim(value));
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw DataError(path, std::string(key) + "= is not a number: " + quoted(s));
  return v;
}

double parse_positive(std::string_view key, std::string_view value, const std::string& path) {
  const double v = parse_number(key, value, path);
  if (!(v > 0.0)) throw DataError(path, std::string(key) + "= must be positive: " + quoted(value));
  return v;
}

// PRIMARIES= rx ry gx gy bx by wx wy. Nothing when unusable (Photoshop writes all zeros).
std::optional<Chromaticities> parse_primaries(std::string_view value) {
  const std::string s(value);
  double v[8];
  const char* p = s.c_str();
  for (double& x : v) {
    char* end = nullptr;
    x = std::strtod(p, &end);
    if (end == p || !std::isfinite(x)) return std::nullopt;
    p = end;
  }
  for (int i = 1; i < 8; i += 2)
    if (!(v[i] > 0.0)) return std::nullopt;  // y = 0 cannot be turned into XYZ
  // Why: zero area (all-equal or collinear primaries) cannot span a colour space.
  const double area = (v[2] - v[0]) * (v[5] - v[1]) - (v[4] - v[0]) * (v[3] - v[1]);
  if (std::fabs(area) < 1e-6) return std::nullopt;
  Chromaticities c;
  c.red = {v[0], v[1]};
  c.green = {v[2], v[3]};
  c.blue = {v[4], v[5]};
  c.white = {v[6], v[7]};
  return c;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// Header lines kept in meta.extra by the reader and written back by the writer: Radiance's
// capture metadata, its colour correction (like EXPOSURE, history of the pixels as stored)
// and our own keys.
bool is_carried_key(std::string_view key) {
  return key == "CAPDATE" || key == "GMT" || key == "LATLONG" || key == "COLORCORR" ||
         starts_with(key, "PROBE_") || starts_with(key, "probe:");
}

void apply_header_line(std::string_view line, ImageMeta& meta, double& exposure,
                       const std::string& path) {
  const auto eq = line.find('=');
  // Why: lines without '=' and tab-indented command lines are the picture's history.
  if (eq == std::string_view::npos || line.empty() || line[0] == '\t' || line[0] == ' ') return;
  const std::string_view key = line.substr(0, eq);
  const std::string_view value = trim(line.substr(eq + 1));
  if (key == "FORMAT") {
    if (value == "32-bit_rle_xyze")
      throw DataError(path, "XYZE pictures are not supported (convert with Radiance's ra_xyze -r)");
    if (value != "32-bit_rle_rgbe") throw DataError(path, "unsupported FORMAT= " + quoted(value));
  } else if (key == "EXPOSURE") {
    exposure *= parse_positive(key, value, path);
    meta.radiance_exposure = exposure;
  } else if (key == "PRIMARIES") {
    if (auto c = parse_primaries(value)) meta.chromaticities = c;
  } else if (key == "PROBE_LAYOUT") {
    meta.layout = std::string(value);
  } else if (key == "PROBE_ORIENTATION") {
    meta.orientation_deg = parse_number(key, value, path);
  } else if (key == "PROBE_NITS_PER_UNIT") {
    meta.nits_per_unit = parse_positive(key, value, path);
  } else if (key == "PROBE_COLORSPACE") {
    meta.colorspace = std::string(value);
  } else if (key == "PROBE_LIGHTS") {
    meta.lights_json = std::string(value);
  } else if (is_carried_key(key)) {
    meta.extra[std::string(key)] = std::string(value);
  }
}

struct Resolution {
  int width = 0;
  int height = 0;
  bool bottom_up = false;
};

int parse_dimension(std::string_view token, const char* what, const std::string& path) {
  int v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec == std::errc::result_out_of_range) v = std::numeric_limits<int>::max();
  else if (ec != std::errc() || end != token.data() + token.size())
    throw DataError(path, std::string("bad ") + what + " in the resolution line: " + quoted(token));
  if (v <= 0 || v > kMaxDimension)
    throw DataError(path, std::string(what) + " " + std::string(token) + " is out of range (1 to " +
                              std::to_string(kMaxDimension) + ")");
  return v;
}

// "-Y H +X W" (rows top to bottom) or "+Y H +X W" (bottom to top).
Resolution parse_resolution(const std::string& line, const std::string& path) {
  std::vector<std::string_view> tok;
  std::string_view rest = line;
  while (!(rest = trim(rest)).empty()) {
    const auto end = std::min(rest.find_first_of(" \t"), rest.size());
    tok.push_back(rest.substr(0, end));
    rest.remove_prefix(end);
  }
  const auto is_axis = [](std::string_view t) {
    return t.size() == 2 && (t[0] == '-' || t[0] == '+') && (t[1] == 'X' || t[1] == 'Y');
  };
  if (tok.size() != 4 || !is_axis(tok[0]) || !is_axis(tok[2]))
    throw DataError(path, "bad resolution line " + quoted(line));
  if (tok[2] != "+X" || tok[0][1] != 'Y')
    throw DataError(path, "picture orientation " + quoted(line) +
                              " is not supported (only -Y H +X W and +Y H +X W)");
  Resolution r;
  r.height = parse_dimension(tok[1], "height", path);
  r.width = parse_dimension(tok[3], "width", path);
  r.bottom_up = tok[0] == "+Y";
  if (std::int64_t{r.width} * r.height > kMaxPixels)
    throw DataError(path, "picture of " + std::to_string(r.width) + " x " +
                              std::to_string(r.height) + " pixels is too large (over 2^31)");
  return r;
}

Resolution read_header(ChunkReader& in, ImageMeta& meta, const std::string& path) {
  std::size_t header_bytes = 0;
  const std::string magic(trim(next_header_line(in, header_bytes, path)));
  if (magic != "#?RADIANCE" && magic != "#?RGBE")
    throw DataError(path, "not a Radiance picture (first line " + quoted(magic) + ")");
  double exposure = 1.0;
  for (;;) {
    const std::string line = next_header_line(in, header_bytes, path);
    if (line.empty()) break;
    apply_header_line(line, meta, exposure, path);
  }
  return parse_resolution(next_header_line(in, header_bytes, path), path);
}

// ---------------------------------------------------------------------------------------------
// The reader

constexpr std::size_t kMaxRoundBytes = std::size_t{16} << 20;

std::atomic<int> g_threads{0};  // set_rgbe_threads

bool may_use_second_thread() {
  const int threads = g_threads.load(std::memory_order_relaxed);
  return threads >= 2 || (threads == 0 && std::thread::hardware_concurrency() >= 2);
}

class RgbeSource final : public RowSource {
 public:
  explicit RgbeSource(const std::string& path)
      : path_(path), fd_(open_for_reading(path)), in_(fd_.get(), path_) {
    const Resolution res = read_header(in_, meta_, path_);
    width_ = res.width;
    height_ = res.height;
    bottom_up_ = res.bottom_up;
    meta_.format = "rgbe";
    meta_.pixel_type = "rgbe";
    planes_.resize(4 * std::size_t(width_) + kSlack);
    if (bottom_up_) {
      decode_whole_picture();
    } else {
      // Why: decoding the first scanline now reports a corrupt file at open and tells
      // meta.compression (rows are only consumed by read_rows).
      meta_.compression = peek_scanline(0, planes_.data()).rle ? "rle" : "flat";
    }
  }

  void read_rows(int n, float* r, float* g, float* b) override {
    if (n < 1 || n > height_ - next_row_)
      throw Error(kExitInternal, path_, "read_rows past the end of the picture");
    if (failure_) std::rethrow_exception(failure_);  // the stream position is lost
    Strip out{r, g, b, std::size_t(width_)};
    // Why: rounds of ≤ 16 MiB of scanline bytes bound the pipeline's buffer whatever n is.
    const int round_rows = int(std::max<std::size_t>(1, kMaxRoundBytes / (4 * out.width)));
    try {
      while (n > 0) {
        const int k = bottom_up_ ? n : std::min(n, round_rows);
        if (bottom_up_) {
          convert_stored_rows(k, out);
        } else if (!decode_rows_pipelined(k, out)) {
          decode_rows(k, out);
        }
        out = out.after(k);
        next_row_ += k;
        n -= k;
      }
    } catch (const Error&) {
      failure_ = std::current_exception();
      throw;
    }
  }

 private:
  // Decodes the scanline at the reader's position without consuming it; throws DataError
  // naming image row y (counted from the top).
  ScanOutcome peek_scanline(int y, std::uint8_t* planes) {
    in_.fill(8 * std::size_t(width_) + 16);  // enough for any sane scanline
    for (;;) {
      const ScanOutcome o = decode_scanline(in_.data(), in_.avail(), width_, planes);
      if (o.status == ScanStatus::kOk) return o;
      if (o.status == ScanStatus::kBad) throw DataError(path_, row_message(y, o.problem));
      if (in_.at_eof())
        throw DataError(path_, row_message(y, "the file ends inside it (truncated)"));
      in_.fill(2 * in_.avail());
    }
  }

  void decode_next_scanline(int y, std::uint8_t* planes) {
    in_.consume(peek_scanline(y, planes).used);
  }

  // The caller's buffers: row i of each channel at pointer + i × width.
  struct Strip {
    float* r;
    float* g;
    float* b;
    std::size_t width;
    void convert(int i, const std::uint8_t* planes) const {
      const std::size_t at = std::size_t(i) * width;
      rgbe_planes_to_float(planes, int(width), r + at, g + at, b + at);
    }
    Strip after(int rows) const {
      const std::size_t at = std::size_t(rows) * width;
      return {r + at, g + at, b + at, width};
    }
  };

  void decode_rows(int n, const Strip& out) {
    for (int i = 0; i < n; ++i) {
      decode_next_scanline(next_row_ + i, planes_.data());
      out.convert(i, planes_.data());
    }
  }

  // Why: run-length decoding is serial, but the conversion to float (about 40 % of the time,
  // bound by storing 12 bytes a pixel) can follow on a second core, handed rows in batches of
  // ~64k pixels so waking it costs little. Only for strips of many pixels (a thread costs
  // ~50 µs to start).
  bool decode_rows_pipelined(int n, const Strip& out) {
    constexpr std::size_t kMinPixels = std::size_t{1} << 18;
    constexpr std::size_t kBatchPixels = std::size_t{1} << 16;
    if (std::size_t(n) * width_ < kMinPixels || !may_use_second_thread()) return false;
    const std::size_t row_bytes = 4 * std::size_t(width_);
    strip_.resize(n * row_bytes + kSlack);
    std::mutex mutex;
    std::condition_variable wake;
    int decoded = 0;  // rows handed over (guarded by mutex)
    bool stop = false;
    const auto convert_rows = [&] {
      int ready = 0;
      for (int i = 0; i < n; ++i) {
        if (i == ready) {
          std::unique_lock<std::mutex> lock(mutex);
          wake.wait(lock, [&] { return decoded > i || stop; });
          if (decoded <= i) return;  // stopped by an error
          ready = decoded;
        }
        out.convert(i, strip_.data() + i * row_bytes);
      }
    };
    const auto hand_over = [&](int rows, bool abort) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        decoded = rows;
        stop = abort;
      }
      wake.notify_one();
    };
    std::thread helper;
    try {
      helper = std::thread(convert_rows);
    } catch (const std::system_error&) {
      return false;  // no thread to be had: decode serially
    }
    const int batch_rows = int(std::max<std::size_t>(1, kBatchPixels / width_));
    try {
      for (int i = 0; i < n; ++i) {
        decode_next_scanline(next_row_ + i, strip_.data() + i * row_bytes);
        if ((i + 1) % batch_rows == 0 || i + 1 == n) hand_over(i + 1, false);
      }
    } catch (...) {
      hand_over(0, true);
      helper.join();
      throw;
    }
    helper.join();
    return true;
  }

  void convert_stored_rows(int n, const Strip& out) {
    for (int i = 0; i < n; ++i) {
      const std::size_t k = std::size_t(height_ - 1 - (next_row_ + i));  // file scanline
      const ScanOutcome o = decode_scanline(stored_.data() + offsets_[k], offsets_[k + 1] - offsets_[k],
                                            width_, planes_.data());
      if (o.status != ScanStatus::kOk)
        throw Error(kExitInternal, path_, "a stored scanline no longer decodes");
      out.convert(i, planes_.data());
    }
  }

  // +Y pictures store the bottom row first: every scanline is decoded now (so a corrupt file
  // fails at open) and kept as stored, to be decoded again top-down by read_rows.
  // Why as stored: memory stays within the file's size. Decoded (4 bytes a pixel), a 40-byte
  // header claiming 2^31 pixels made the reader allocate 8 GiB before reading any data.
  void decode_whole_picture() {
    offsets_.reserve(std::size_t(height_) + 1);
    bool rle = false;
    for (int k = 0; k < height_; ++k) {
      const int y = height_ - 1 - k;
      const ScanOutcome o = peek_scanline(y, planes_.data());
      offsets_.push_back(stored_.size());
      stored_.insert(stored_.end(), in_.data(), in_.data() + o.used);
      in_.consume(o.used);
      if (k == 0) rle = o.rle;
    }
    offsets_.push_back(stored_.size());
    stored_.resize(stored_.size() + kSlack);  // the decoders may read this far past the end
    meta_.compression = rle ? "rle" : "flat";
  }

  std::string row_message(int y, const char* problem) const {
    std::string m = "bad pixel data in row " + std::to_string(y);
    if (bottom_up_) m += " (file scanline " + std::to_string(height_ - 1 - y) + ", +Y order)";
    return m + ": " + problem;
  }

  std::string path_;
  FileDescriptor fd_;
  ChunkReader in_;
  bool bottom_up_ = false;
  std::vector<std::uint8_t> planes_;  // one scanline, R G B E planes
  std::vector<std::uint8_t> strip_;   // decode_rows_pipelined: the strip's scanlines
  std::vector<std::uint8_t> stored_;  // +Y only: every scanline as stored, in file order
  std::vector<std::size_t> offsets_;  // +Y only: where file scanline k starts in stored_ (and ends)
  std::exception_ptr failure_;        // the error that ended decoding, rethrown after
};

// ---------------------------------------------------------------------------------------------
// The writer

// Appends one channel of a new-style scanline, choosing runs as Radiance's fwritecolrs does:
// runs of ≥ kMinRun become run chunks, a lone short run just before one too, the rest literals.
void encode_channel(const std::uint8_t* v, int width, std::vector<std::uint8_t>& out) {
  int j = 0;
  while (j < width) {
    int beg = j;
    int run = 0;
    while (beg < width) {
      int cnt = 1;
      while (cnt < kMaxRun && beg + cnt < width && v[beg + cnt] == v[beg]) ++cnt;
      if (cnt >= kMinRun) {
        run = cnt;
        break;
      }
      beg += cnt;
    }
    const int gap = beg - j;
    if (gap > 1 && gap < kMinRun && std::all_of(v + j, v + beg, [&](std::uint8_t c) {
          return c == v[j];
        })) {
      out.push_back(static_cast<std::uint8_t>(128 + gap));
      out.push_back(v[j]);
      j = beg;
    }
    while (j < beg) {
      const int len = std::min(beg - j, kMaxLiteral);
      out.push_back(static_cast<std::uint8_t>(len));
      out.insert(out.end(), v + j, v + j + len);
      j += len;
    }
    if (run > 0) {
      out.push_back(static_cast<std::uint8_t>(128 + run));
      out.push_back(v[beg]);
      j = beg + run;
    }
  }
}

// Encodes row y of img as one scanline (planes: scratch of 4 × width bytes).
void encode_row(const Image& img, int y, std::vector<std::uint8_t>& planes,
                std::vector<std::uint8_t>& out) {
  const int w = img.width();
  const std::size_t row = std::size_t(y) * w;
  const float* r = img.plane(0) + row;
  const float* g = img.plane(1) + row;
  const float* b = img.plane(2) + row;
  out.clear();
  if (w < kMinRleWidth || w > kMaxRleWidth) {
    out.resize(4 * std::size_t(w));
    for (int x = 0; x < w; ++x) float_to_rgbe(r[x], g[x], b[x], &out[4 * std::size_t(x)]);
    return;
  }
  std::uint8_t px[4];
  for (int x = 0; x < w; ++x) {
    float_to_rgbe(r[x], g[x], b[x], px);
    for (int c = 0; c < 4; ++c) planes[c * std::size_t(w) + x] = px[c];
  }
  out.insert(out.end(), {2, 2, static_cast<std::uint8_t>(w >> 8),
                         static_cast<std::uint8_t>(w & 0xff)});
  for (int c = 0; c < 4; ++c) encode_channel(planes.data() + c * std::size_t(w), w, out);
}

// Header values are single lines.
std::string one_line(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

std::string make_header(const Image& img) {
  const ImageMeta& m = img.meta;
  std::string h = "#?RADIANCE\nSOFTWARE=probe-tools " + std::string(kVersion) + "\n";
  // Why: the pixels are written as they are, so an EXPOSURE the source declared still holds.
  if (m.radiance_exposure && *m.radiance_exposure != 1.0)
    h += "EXPOSURE=" + format_shortest(*m.radiance_exposure) + "\n";
  if (const auto& c = m.chromaticities) {
    h += "PRIMARIES=";
    for (const auto& xy : {c->red, c->green, c->blue, c->white})
      h += " " + format_shortest(xy[0]) + " " + format_shortest(xy[1]);
    h += "\n";
  }
  if (m.layout) h += "PROBE_LAYOUT=" + one_line(*m.layout) + "\n";
  if (m.orientation_deg) h += "PROBE_ORIENTATION=" + format_shortest(*m.orientation_deg) + "\n";
  if (m.nits_per_unit) h += "PROBE_NITS_PER_UNIT=" + format_shortest(*m.nits_per_unit) + "\n";
  if (m.colorspace) h += "PROBE_COLORSPACE=" + one_line(*m.colorspace) + "\n";
  if (!m.lights_json.empty()) h += "PROBE_LIGHTS=" + one_line(m.lights_json) + "\n";
  for (const auto& [key, value] : m.extra) {
    const bool header_safe = key.find_first_of("= \t\r\n") == std::string::npos;
    if (is_carried_key(key) && header_safe) h += key + "=" + one_line(value) + "\n";
  }
  h += "FORMAT=32-bit_rle_rgbe\n\n";
  h += "-Y " + std::to_string(img.height()) + " +X " + std::to_string(img.width()) + "\n";
  return h;
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

void write_or_throw(std::FILE* f, const void* data, std::size_t n, const std::string& path) {
  if (n > 0 && std::fwrite(data, 1, n, f) != n)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

}  // namespace

std::unique_ptr<RowSource> open_rgbe(const std::string& path) {
  return std::make_unique<RgbeSource>(path);
}

void write_rgbe(const std::string& path, const Image& img) {
  if (img.width() <= 0 || img.height() <= 0)
    throw Error(kExitInternal, path, "cannot write an empty image as RGBE");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw IoError(kExitCantCreate, path, std::strerror(errno));
  const std::string header = make_header(img);
  write_or_throw(f.get(), header.data(), header.size(), path);
  std::vector<std::uint8_t> planes(4 * std::size_t(img.width()));
  std::vector<std::uint8_t> scanline;
  for (int y = 0; y < img.height(); ++y) {
    encode_row(img, y, planes, scanline);
    write_or_throw(f.get(), scanline.data(), scanline.size(), path);
  }
  const bool failed = std::ferror(f.get()) != 0;
  if (std::fclose(f.release()) != 0 || failed)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

void set_rgbe_threads(int threads) { g_threads.store(std::max(threads, 0)); }

bool looks_like_rgbe(const unsigned char* head, std::size_t n) {
  const auto starts = [&](std::string_view magic) {
    return n >= magic.size() && std::memcmp(head, magic.data(), magic.size()) == 0 &&
           (n == magic.size() || std::isspace(head[magic.size()]));
  };
  return starts("#?RADIANCE") || starts("#?RGBE");
}

}  // namespace probe
