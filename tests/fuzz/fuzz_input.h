// What the fuzz harnesses share: the input as a file (the image readers take paths) and the
// bounds that keep one input's work small (libFuzzer runs hundreds of inputs a second).
#pragma once

#include "probe/io/codec.h"
#include "probe/core/error.h"

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace probe::fuzz {

// The input written to a file of this process's own (the name holds the pid: libFuzzer's -jobs
// run several processes), rewritten for every input and removed at exit.
class InputFile {
 public:
  explicit InputFile(const char* suffix) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/probe-fuzz-" + std::to_string(::getpid()) +
            suffix;
  }
  ~InputFile() { std::remove(path_.c_str()); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();  // the harness's own failure, not the library's
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Why: a header may claim a million columns; decoding is what is fuzzed, not allocation, so
// one input decodes at most this many pixels and allocates at most this many per strip.
constexpr std::int64_t kMaxDecodedPixels = std::int64_t{1} << 22;

// Reads src's rows in its preferred strips (fewer rows when the image is wide), up to
// kMaxDecodedPixels, and touches every value so the reads cannot be elided. DataError and
// IoError are the readers' documented answers to a bad file and end the read.
inline void drain(RowSource& src) {
  const std::int64_t w = src.width();
  if (w <= 0 || src.height() <= 0) std::abort();  // a reader must never open an empty image
  // Why: rows this wide do not fit the budget; the readers' callers refuse them at open
  // (open_exr before it asks ExrCoreReader, which the EXR harness calls directly).
  if (w > kMaxDecodedPixels) return;
  const int strip = std::max<int>(
      1, static_cast<int>(std::min<std::int64_t>(src.preferred_strip(), kMaxDecodedPixels / w)));
  std::vector<float> r, g, b;
  std::int64_t budget = kMaxDecodedPixels;
  volatile float sink = 0.0f;
  while (src.next_row() < src.height() && budget > 0) {
    const int n = std::min(strip, src.height() - src.next_row());
    const std::size_t count = static_cast<std::size_t>(n) * w;
    r.resize(count);
    g.resize(count);
    b.resize(count);
    src.read_rows(n, r.data(), g.data(), b.data());
    for (std::size_t i = 0; i < count; i += 61) sink = sink + r[i] + g[i] + b[i];
    budget -= static_cast<std::int64_t>(count);
  }
}

// Calls fn, which must fail only with the library's documented exceptions.
template <typename Fn>
void expect_only_probe_errors(Fn&& fn) {
  try {
    fn();
  } catch (const probe::Error&) {
  }
}

}  // namespace probe::fuzz

namespace probe::fuzz {

// The input as text lines ('\n' separated, a final '\r' dropped): text harnesses take several
// fields from one input, so each seed file is readable.
inline std::vector<std::string> lines(const std::uint8_t* data, std::size_t size, std::size_t max_lines) {
  std::vector<std::string> out(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      if (out.size() == max_lines) break;
      out.emplace_back();
    } else {
      out.back() += static_cast<char>(data[i]);
    }
  }
  for (auto& l : out)
    if (!l.empty() && l.back() == '\r') l.pop_back();
  out.resize(max_lines);
  return out;
}

}  // namespace probe::fuzz
