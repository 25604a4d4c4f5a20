// The streaming Radiance RGBE reader (rgbe.h): its buffered file access and the row source that
// decodes scanlines on the calling thread and may convert them to float on a second one.
#include "io/rgbe_internal.h"

#include "probe/core/error.h"
#include "probe/io/rgbe.h"

#include "core/parallel.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>

namespace probe {
namespace rgbe_detail {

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

ChunkReader::ChunkReader(int fd, const std::string& path) : fd_(fd), path_(path) {
  // Why: a small file needs no 8 MiB buffer (the size is only a hint; fill grows past it).
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && std::size_t(st.st_size) < chunk_)
    chunk_ = std::size_t(st.st_size) + 1;  // + 1 to see the end in one read
}

void ChunkReader::grow(std::size_t capacity) {
  std::unique_ptr<std::uint8_t[]> bigger(new std::uint8_t[capacity + kSlack]);
  if (end_ > 0) std::memcpy(bigger.get(), buf_.get(), end_);
  buf_ = std::move(bigger);
  capacity_ = capacity;
}

void ChunkReader::read_some() {
  const ssize_t got = ::read(fd_, buf_.get() + end_, capacity_ - end_);
  if (got < 0) {
    if (errno == EINTR) return;
    throw IoError(kExitIo, path_, std::string("read failed: ") + std::strerror(errno));
  }
  if (got == 0) eof_ = true;
  end_ += static_cast<std::size_t>(got);
}

}  // namespace rgbe_detail

namespace {

using namespace rgbe_detail;

constexpr std::size_t kMaxRoundBytes = std::size_t{16} << 20;

std::atomic<int> g_threads{0};  // set_rgbe_threads

bool may_use_second_thread() { return worker_count(rgbe_threads()) >= 2; }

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
    const int batch_rows = int(std::max<std::size_t>(1, kBatchPixels / width_));
    const auto decode = [&] {
      try {
        for (int i = 0; i < n; ++i) {
          decode_next_scanline(next_row_ + i, strip_.data() + i * row_bytes);
          if ((i + 1) % batch_rows == 0 || i + 1 == n) hand_over(i + 1, false);
        }
      } catch (...) {
        hand_over(0, true);
        throw;
      }
    };
    // Member 0 decodes, member 1 converts; when no second thread is to be had, the conversion
    // follows the decoding here.
    if (run_team(2, 2, [&](int t) { t == 0 ? decode() : convert_rows(); }) < 2)
      for (int i = 0; i < n; ++i) out.convert(i, strip_.data() + i * row_bytes);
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

}  // namespace

std::unique_ptr<RowSource> open_rgbe(const std::string& path) {
  return std::make_unique<RgbeSource>(path);
}

void set_rgbe_threads(int threads) { g_threads.store(std::max(threads, 0)); }

int rgbe_detail::rgbe_threads() { return g_threads.load(std::memory_order_relaxed); }

}  // namespace probe
