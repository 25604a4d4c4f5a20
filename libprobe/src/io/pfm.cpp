// PFM reader and writer. The format: "PF" or "Pf", width, height and scale as text separated
// by whitespace, one whitespace byte, then width × height × channels 32-bit floats, rows from
// the bottom of the image to the top, in the byte order the scale's sign gives.
#include "probe/io/pfm.h"
#include "probe/core/number_format.h"

#include "probe/core/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr int kMaxDimension = 1 << 20;
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 31;
constexpr std::size_t kMaxHeaderBytes = 256;  // three short text fields
constexpr std::size_t kMaxRoundBytes = std::size_t{16} << 20;

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

std::uint32_t byte_swap(std::uint32_t v) { return __builtin_bswap32(v); }

// Reads up to n bytes at offset; returns how many were there (fewer only at the end of file).
std::size_t read_at(int fd, void* dst, std::size_t n, std::int64_t offset,
                    const std::string& path) {
  auto* p = static_cast<unsigned char*>(dst);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd, p + done, n - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw IoError(kExitIo, path, std::string("read failed: ") + std::strerror(errno));
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

struct PfmHeader {
  int width = 0;
  int height = 0;
  int channels = 3;
  bool little_endian = true;
  double scale = 1.0;          // |scale| from the file
  std::size_t data_offset = 0;  // first byte of pixel data
};

// A cursor over the header bytes.
class HeaderScanner {
 public:
  HeaderScanner(const unsigned char* p, std::size_t n, const std::string& path)
      : p_(p), n_(n), path_(path) {}

  void skip_space() {
    if (i_ >= n_ || !std::isspace(p_[i_])) fail("fields must be separated by whitespace");
    while (i_ < n_ && std::isspace(p_[i_])) ++i_;
  }
  std::string token() {
    const std::size_t start = i_;
    while (i_ < n_ && !std::isspace(p_[i_])) ++i_;
    if (i_ == start || i_ >= n_) fail("the header is incomplete");
    return std::string(reinterpret_cast<const char*>(p_ + start), i_ - start);
  }
  int dimension(const char* what) {
    const std::string t = token();
    int v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range) v = kMaxDimension + 1;
    else if (ec != std::errc() || end != t.data() + t.size())
      fail(std::string("bad ") + what + " '" + t.substr(0, 20) + "'");
    if (v <= 0 || v > kMaxDimension)
      fail(std::string(what) + " " + t + " is out of range (1 to " +
           std::to_string(kMaxDimension) + ")");
    return v;
  }
  double number(const char* what) {
    const std::string t = token();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v) || v == 0.0)
      fail(std::string("bad ") + what + " '" + t.substr(0, 20) + "' (a nonzero number)");
    return v;
  }
  // Why: exactly one whitespace byte ends the header; the data may start with any byte.
  std::size_t end_of_header() {
    if (i_ >= n_ || !std::isspace(p_[i_])) fail("the header is incomplete");
    return i_ + 1;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw DataError(path_, "bad PFM header: " + why);
  }

 private:
  const unsigned char* p_;
  std::size_t n_;
  std::size_t i_ = 2;  // after the magic
  const std::string& path_;
};

PfmHeader parse_header(const unsigned char* p, std::size_t n, const std::string& path) {
  if (n == 0) throw DataError(path, "empty file");
  if (n < 3 || p[0] != 'P' || (p[1] != 'F' && p[1] != 'f'))
    throw DataError(path, "not a PFM file (no PF / Pf magic)");
  PfmHeader h;
  h.channels = p[1] == 'F' ? 3 : 1;
  HeaderScanner s(p, n, path);
  s.skip_space();
  h.width = s.dimension("width");
  s.skip_space();
  h.height = s.dimension("height");
  s.skip_space();
  const double scale = s.number("scale");
  h.data_offset = s.end_of_header();
  h.little_endian = scale < 0.0;
  h.scale = std::fabs(scale);
  if (std::int64_t{h.width} * h.height > kMaxPixels)
    s.fail(std::to_string(h.width) + " x " + std::to_string(h.height) +
           " pixels is too large (over 2^31)");
  return h;
}

class PfmSource final : public RowSource {
 public:
  explicit PfmSource(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw IoError(kExitNoInput, path, std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || S_ISDIR(st.st_mode)) {
      const std::string why = S_ISDIR(st.st_mode) ? "is a directory" : std::strerror(errno);
      ::close(fd_);
      throw IoError(kExitNoInput, path, why);
    }
    try {
      init(st);
    } catch (...) {
      ::close(fd_);
      throw;
    }
  }
  ~PfmSource() override { ::close(fd_); }
  PfmSource(const PfmSource&) = delete;
  PfmSource& operator=(const PfmSource&) = delete;

  void read_rows(int n, float* r, float* g, float* b) override {
    if (n < 1 || n > height_ - next_row_)
      throw Error(kExitInternal, path_, "read_rows past the end of the image");
    // Why: rounds of ≤ 16 MiB bound the read buffer whatever n is.
    const int round_rows = int(std::max<std::size_t>(1, kMaxRoundBytes / row_bytes_));
    const std::size_t w = width_;
    for (int done = 0; done < n;) {
      const int k = std::min(n - done, round_rows);
      const std::size_t at = std::size_t(done) * w;
      read_round(k, r + at, g + at, b + at);
      done += k;
    }
  }

 private:
  // Image rows y … y+n−1 are file rows H−y−n … H−1−y: one contiguous block, reversed.
  void read_round(int n, float* r, float* g, float* b) {
    const int first_file_row = height_ - next_row_ - n;
    const std::size_t bytes = std::size_t(n) * row_bytes_;
    buf_.resize(bytes);
    const std::int64_t offset = static_cast<std::int64_t>(header_.data_offset) +
                                std::int64_t(first_file_row) * std::int64_t(row_bytes_);
    const std::size_t got = read_at(fd_, buf_.data(), bytes, offset, path_);
    if (got < bytes) throw truncated(first_file_row + static_cast<int>(got / row_bytes_));
    const std::size_t w = width_;
    for (int i = 0; i < n; ++i) {
      const unsigned char* src = buf_.data() + std::size_t(n - 1 - i) * row_bytes_;
      convert_row(src, r + i * w, g + i * w, b + i * w);
    }
    next_row_ += n;
  }

  void init(const struct stat& st) {
    unsigned char head[kMaxHeaderBytes];
    const std::size_t n = read_at(fd_, head, sizeof head, 0, path_);
    header_ = parse_header(head, n, path_);
    width_ = header_.width;
    height_ = header_.height;
    row_bytes_ = std::size_t(width_) * header_.channels * sizeof(float);
    meta_.format = "pfm";
    meta_.pixel_type = "float";
    meta_.source_channels = header_.channels;
    meta_.extra["pfm:scale"] = format_shortest(header_.scale);
    // Why: PFM stores the top row last, so a short file misses the top of the image; a regular
    // file's size tells that at open rather than at the first read.
    if (S_ISREG(st.st_mode)) {
      const std::int64_t data = std::int64_t(st.st_size) - std::int64_t(header_.data_offset);
      const std::int64_t need = std::int64_t(row_bytes_) * height_;
      if (data < need) throw truncated(static_cast<int>(std::max<std::int64_t>(data, 0) /
                                                        std::int64_t(row_bytes_)));
    }
  }

  // The data ends inside file row k (counted from the bottom).
  DataError truncated(int k) const {
    const int y = height_ - 1 - k;
    return DataError(path_, "truncated: pixel data ends in row " + std::to_string(y) +
                                " (rows 0 to " + std::to_string(y) +
                                " from the top are missing; PFM stores rows bottom-up)");
  }

  float load(const unsigned char* p) const {
    std::uint32_t bits;
    std::memcpy(&bits, p, 4);
    if (header_.little_endian != kHostLittleEndian) bits = byte_swap(bits);
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }

  void convert_row(const unsigned char* src, float* r, float* g, float* b) const {
    if (header_.channels == 1) {
      for (int x = 0; x < width_; ++x) r[x] = g[x] = b[x] = load(src + 4 * std::size_t(x));
      return;
    }
    for (int x = 0; x < width_; ++x) {
      const unsigned char* p = src + 12 * std::size_t(x);
      r[x] = load(p);
      g[x] = load(p + 4);
      b[x] = load(p + 8);
    }
  }

  std::string path_;
  int fd_ = -1;
  PfmHeader header_;
  std::size_t row_bytes_ = 0;
  std::vector<unsigned char> buf_;
};

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

std::uint32_t little_endian_bits(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return kHostLittleEndian ? bits : byte_swap(bits);
}

}  // namespace

std::unique_ptr<RowSource> open_pfm(const std::string& path) {
  return std::make_unique<PfmSource>(path);
}

void write_pfm(const std::string& path, const Image& img) {
  if (img.width() <= 0 || img.height() <= 0)
    throw Error(kExitInternal, path, "cannot write an empty image as PFM");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw IoError(kExitCantCreate, path, std::strerror(errno));
  const std::string header =
      "PF\n" + std::to_string(img.width()) + " " + std::to_string(img.height()) + "\n-1.0\n";
  bool ok = std::fwrite(header.data(), 1, header.size(), f.get()) == header.size();
  const std::size_t w = img.width();
  std::vector<std::uint32_t> row(3 * w);
  for (int y = img.height() - 1; y >= 0 && ok; --y) {
    for (std::size_t x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) row[3 * x + c] = little_endian_bits(img.at(c, int(x), y));
    }
    ok = std::fwrite(row.data(), sizeof(std::uint32_t), row.size(), f.get()) == row.size();
  }
  ok = ok && std::ferror(f.get()) == 0;
  const int saved = errno;
  if (std::fclose(f.release()) != 0 || !ok)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(ok ? errno : saved));
}

bool looks_like_pfm(const unsigned char* head, std::size_t n) {
  return n >= 3 && head[0] == 'P' && (head[1] == 'F' || head[1] == 'f') && std::isspace(head[2]);
}

}  // namespace probe
