#include "io/exr_core_writer.h"
#include "io/exr_core_common.h"

#include "probe/core/error.h"

#include "core/parallel.h"

#include <ImfThreading.h>
#include <Imath/half.h>
#include <libdeflate.h>
#include <openexr.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace probe {
namespace {

// libdeflate levels, by measurement on bench/make_probe skies against OpenEXR 3.1's C++ writer
// (zlib), CPU seconds to write and file size:
// - half, 16384x8192: OpenEXR 9.6 s, 87.6 MB; level 1 3.3 s, 90.1 MB (+3 %); 3 4.6 s, 83.9 MB
//   (-4 %); 4 5.6 s, 82.3 MB (-6 %); 5 8.1 s, 81.9 MB. Why 3: the fastest level whose files
//   are clearly smaller than OpenEXR's (at 8k level 2 is only 0.4 % smaller).
// - float, 8192x4096: OpenEXR 3.1 s, 23.7 MB; level 3 1.6 s, 25.1 MB (+6 %); 4 1.7 s, 24.4 MB
//   (+3 %); 6 3.7 s, 23.2 MB (-2 %). Why 4: float's noisy low mantissa bytes need the deeper
//   match search to stay near OpenEXR's size, and no level is both smaller and faster.
constexpr int kHalfDeflateLevel = 3;
constexpr int kMaxThreads = 8;
constexpr int kFloatDeflateLevel = 4;

// The channels in the file's order: EXR sorts channel names, so B, G, R (planes 2, 1, 0).
constexpr int kFilePlanes[3] = {2, 1, 0};
constexpr const char* kFileNames[3] = {"B", "G", "R"};

// Why: ZIP's predictor (OpenEXR ImfZip.cpp, OpenEXRCore internal_zip.c) replaces each byte but
// the first by t[i] − t[i−1] + 128 (mod 256). Done in place from the end, so each step still
// reads the unmodified predecessor.
void zip_predict(std::uint8_t* p, std::size_t n) {
  std::size_t i = n;
#ifdef __SSE2__
  const __m128i bias = _mm_set1_epi8(static_cast<char>(-128));
  while (i >= 17) {  // bytes [i − 16, i) from [i − 17, i − 1): all of them still original
    i -= 16;
    const __m128i cur = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
    const __m128i prev = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i - 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i),
                     _mm_add_epi8(_mm_sub_epi8(cur, prev), bias));
  }
#endif
  for (; i > 1; --i) p[i - 1] = static_cast<std::uint8_t>(p[i - 1] - p[i - 2] + 128);
}

#ifdef __SSE2__
// Four floats to halves in 32-bit lanes, exactly as imath_float_to_half rounds them, for the
// common case of four normal halves (|f| in [2^-14, 65520)); false when any lane is outside
// (zero, subnormal, overflow, Inf, NaN), for the scalar code to handle.
// Why it matches: for normal results imath_float_to_half computes
// ((u − 0x38000000) + 0xfff + bit13) >> 13 on the magnitude bits u, i.e. round to nearest even
// on the 13 bits dropped after rebiasing the exponent (127 − 15 = 112 = 0x38000000 >> 23).
inline bool halves_4(__m128i v, __m128i* out) {
  const __m128i magnitude = _mm_and_si128(v, _mm_set1_epi32(0x7fffffff));
  // Signed compares are safe: magnitudes are below 2^31.
  const __m128i normal = _mm_and_si128(_mm_cmpgt_epi32(magnitude, _mm_set1_epi32(0x387fffff)),
                                       _mm_cmplt_epi32(magnitude, _mm_set1_epi32(0x477ff000)));
  if (_mm_movemask_ps(_mm_castsi128_ps(normal)) != 0xf) return false;
  const __m128i t = _mm_sub_epi32(magnitude, _mm_set1_epi32(0x38000000));
  const __m128i odd = _mm_and_si128(_mm_srli_epi32(t, 13), _mm_set1_epi32(1));
  const __m128i h = _mm_srli_epi32(_mm_add_epi32(_mm_add_epi32(t, _mm_set1_epi32(0xfff)), odd), 13);
  const __m128i sign = _mm_and_si128(_mm_srli_epi32(v, 16), _mm_set1_epi32(0x8000));
  *out = _mm_or_si128(h, sign);
  return true;
}

// Sixteen floats to halves, their low bytes to lo[0, 16) and high bytes to hi[0, 16); false
// (nothing written) when one of them is not a normal half.
inline bool halves_split_16(const float* src, std::uint8_t* lo, std::uint8_t* hi) {
  __m128i h[4];
  for (int i = 0; i < 4; ++i)
    if (!halves_4(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 4 * i)), &h[i])) return false;
  // 32-bit lanes to 16-bit: sign-extend the low half so the signed saturating pack is exact.
  auto narrow = [](__m128i a, __m128i b) {
    return _mm_packs_epi32(_mm_srai_epi32(_mm_slli_epi32(a, 16), 16),
                           _mm_srai_epi32(_mm_slli_epi32(b, 16), 16));
  };
  const __m128i h01 = narrow(h[0], h[1]), h23 = narrow(h[2], h[3]);
  const __m128i low_bytes = _mm_set1_epi16(0x00ff);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lo),
                   _mm_packus_epi16(_mm_and_si128(h01, low_bytes), _mm_and_si128(h23, low_bytes)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(hi),
                   _mm_packus_epi16(_mm_srli_epi16(h01, 8), _mm_srli_epi16(h23, 8)));
  return true;
}
#endif

// The encoder's state on one thread: a compressor and the chunk being prepared.
struct Encoder {
  libdeflate_compressor* deflater = nullptr;
  std::vector<std::uint8_t> split;  // the chunk's bytes, split into halves, then predicted
  explicit Encoder(int level) : deflater(libdeflate_alloc_compressor(level)) {}
  ~Encoder() {
    if (deflater) libdeflate_free_compressor(deflater);
  }
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;
};

// One compressed chunk waiting for its turn to be written.
struct Slot {
  std::vector<std::uint8_t> bytes;
  std::size_t size = 0;
  bool ready = false;
};

class ChunkWriter {
 public:
  ChunkWriter(const std::string& path, const Image& img, bool half, int lines_per_chunk)
      : path_(path), img_(img), half_(half), lines_(lines_per_chunk),
        width_(static_cast<std::size_t>(img.width())),
        sample_bytes_(half ? 2 : 4),
        line_bytes_(3 * width_ * sample_bytes_),
        chunks_((img.height() + lines_per_chunk - 1) / lines_per_chunk) {}

  // Compresses and writes every chunk; throws IoError, its message from why(result) when a
  // write fails.
  void run(exr_context_t ctx, int part, int level, int threads,
           std::function<std::string(exr_result_t)> why);

 private:
  int chunk_lines(int c) const { return std::min(lines_, img_.height() - c * lines_); }
  // The uncompressed size of chunk c: lines × (B, G, R) × width samples.
  std::size_t chunk_bytes(int c) const { return line_bytes_ * static_cast<std::size_t>(chunk_lines(c)); }
  void encode(Encoder& enc, int c, Slot& slot) const;
  void pack_split(int c, std::uint8_t* out) const;
  void pack_raw(int c, std::uint8_t* out) const;
  void work(Encoder& enc);       // never throws: a failure is kept in failure_
  void work_loop(Encoder& enc);

  const std::string& path_;
  const Image& img_;
  bool half_;
  int lines_;
  std::size_t width_;
  std::size_t sample_bytes_;
  std::size_t line_bytes_;
  int chunks_;

  exr_context_t ctx_ = nullptr;
  int part_ = 0;
  std::function<std::string(exr_result_t)> why_;
  std::vector<Slot> slots_;
  std::mutex mutex_;
  std::condition_variable changed_;
  int next_claim_ = 0;
  int next_write_ = 0;
  bool writing_ = false;
  bool failed_ = false;
  std::exception_ptr failure_;
};

// Chunk c's samples, file order (per line B, G, R), already split the way ZIP wants: a sample's
// even-indexed bytes (little-endian) go to the first half, its odd-indexed ones to the second.
// Why fused: one pass over the chunk instead of pack, then split. A half's bytes are (lo, hi),
// so the k-th sample gives byte k of each half; a float's are (b0, b1, b2, b3), so the k-th
// gives bytes 2k, 2k + 1 of each: (b0, b2) and (b1, b3).
void ChunkWriter::pack_split(int c, std::uint8_t* out) const {
  const int lines = chunk_lines(c);
  const std::size_t n = chunk_bytes(c);
  std::uint8_t* lo = out;
  std::uint8_t* hi = out + n / 2;  // n is even: every sample has 2 or 4 bytes
  std::size_t k = 0;                // bytes written to each half so far
  for (int l = 0; l < lines; ++l) {
    const std::size_t row = static_cast<std::size_t>(c * lines_ + l);
    for (int p : kFilePlanes) {
      const float* src = img_.plane(p) + row * width_;
      if (half_) {
        // Why imath_float_to_half: it is what Imath::half(float) compiles to here (no F16C),
        // so both writers round identically (nearest even), NaN payloads included.
        auto one = [&](std::size_t x) {
          const std::uint16_t h = imath_float_to_half(src[x]);
          lo[k + x] = static_cast<std::uint8_t>(h);
          hi[k + x] = static_cast<std::uint8_t>(h >> 8);
        };
        std::size_t x = 0;
#ifdef __SSE2__
        for (; x + 16 <= width_; x += 16)
          if (!halves_split_16(src + x, lo + k + x, hi + k + x))
            for (std::size_t i = x; i < x + 16; ++i) one(i);
#endif
        for (; x < width_; ++x) one(x);
        k += width_;
      } else {
        std::size_t x = 0;
#ifdef __SSE2__
        const __m128i low_bytes = _mm_set1_epi16(0x00ff);
        for (; x + 8 <= width_; x += 8) {
          const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + x));
          const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + x + 4));
          // 16-bit lanes (b0 | b1 << 8), (b2 | b3 << 8): low bytes are b0, b2; high are b1, b3.
          const __m128i even = _mm_packus_epi16(_mm_and_si128(a, low_bytes), _mm_and_si128(b, low_bytes));
          const __m128i odd = _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8));
          _mm_storeu_si128(reinterpret_cast<__m128i*>(lo + k + 2 * x), even);
          _mm_storeu_si128(reinterpret_cast<__m128i*>(hi + k + 2 * x), odd);
        }
#endif
        for (; x < width_; ++x) {
          std::uint32_t v;
          std::memcpy(&v, src + x, sizeof v);
          lo[k + 2 * x] = static_cast<std::uint8_t>(v);
          lo[k + 2 * x + 1] = static_cast<std::uint8_t>(v >> 16);
          hi[k + 2 * x] = static_cast<std::uint8_t>(v >> 8);
          hi[k + 2 * x + 1] = static_cast<std::uint8_t>(v >> 24);
        }
        k += 2 * width_;
      }
    }
  }
}

// Chunk c's samples as stored without compression: little-endian, per line B, G, R.
void ChunkWriter::pack_raw(int c, std::uint8_t* out) const {
  const int lines = chunk_lines(c);
  for (int l = 0; l < lines; ++l) {
    const std::size_t row = static_cast<std::size_t>(c * lines_ + l);
    for (int p : kFilePlanes) {
      const float* src = img_.plane(p) + row * width_;
      if (half_) {
        for (std::size_t x = 0; x < width_; ++x) {
          const std::uint16_t h = imath_float_to_half(src[x]);
          out[2 * x] = static_cast<std::uint8_t>(h);
          out[2 * x + 1] = static_cast<std::uint8_t>(h >> 8);
        }
      } else {
        std::memcpy(out, src, width_ * sizeof(float));
      }
      out += width_ * sample_bytes_;
    }
  }
}

void ChunkWriter::encode(Encoder& enc, int c, Slot& slot) const {
  const std::size_t n = chunk_bytes(c);
  if (enc.split.size() < n) enc.split.resize(n);
  if (slot.bytes.size() < n) slot.bytes.resize(n);
  pack_split(c, enc.split.data());
  zip_predict(enc.split.data(), n);
  // Why n − 1 bytes of room: OpenEXR keeps a chunk compressed only when that makes it smaller
  // (ImfOutputFile, OpenEXRCore's encoder), and readers take packed size == unpacked size to
  // mean raw samples. libdeflate returns 0 when the output does not fit.
  const std::size_t packed =
      n > 1 ? libdeflate_zlib_compress(enc.deflater, enc.split.data(), n, slot.bytes.data(), n - 1) : 0;
  if (packed > 0) {
    slot.size = packed;
  } else {
    pack_raw(c, slot.bytes.data());
    slot.size = n;
  }
}

// One thread's loop: write the chunks that are next in file order when nobody else is writing,
// otherwise claim and compress the next chunk if the window has room, otherwise wait. The
// window (slots_.size() chunks beyond the last written one) bounds memory.
void ChunkWriter::work(Encoder& enc) {
  try {  // a failure must reach the others, or they would wait for its chunk forever
    work_loop(enc);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);  // work_loop's lock is released by the unwinding
    if (!failed_) {
      failed_ = true;
      failure_ = std::current_exception();
    }
    changed_.notify_all();
  }
}

void ChunkWriter::work_loop(Encoder& enc) {
  std::unique_lock<std::mutex> lock(mutex_);
  const int window = static_cast<int>(slots_.size());
  while (!failed_ && next_write_ < chunks_) {
    if (!writing_ && slots_[next_write_ % window].ready) {
      writing_ = true;
      int end = next_write_;
      while (end < chunks_ && end < next_write_ + window && slots_[end % window].ready) ++end;
      const int begin = next_write_;
      lock.unlock();
      std::string error;
      for (int c = begin; c < end && error.empty(); ++c) {
        const Slot& s = slots_[c % window];
        exr_core::clear_error();
        const exr_result_t rv = exr_write_scanline_chunk(ctx_, part_, c * lines_, s.bytes.data(), s.size);
        if (rv != EXR_ERR_SUCCESS)
          error = "writing EXR rows " + std::to_string(c * lines_) + "-" +
                  std::to_string(c * lines_ + chunk_lines(c) - 1) + ": " + why_(rv);
      }
      lock.lock();
      for (int c = begin; c < end; ++c) slots_[c % window].ready = false;
      next_write_ = end;
      writing_ = false;
      if (!error.empty() && !failed_) {
        failed_ = true;
        failure_ = std::make_exception_ptr(IoError(kExitIo, path_, error));
      }
      changed_.notify_all();
      continue;
    }
    if (next_claim_ < chunks_ && next_claim_ < next_write_ + window) {
      const int c = next_claim_++;
      Slot& slot = slots_[c % window];
      lock.unlock();
      std::exception_ptr error;
      try {  // the slot is marked failed, not left claimed, whatever encode throws
        encode(enc, c, slot);
      } catch (const std::bad_alloc&) {
        error = std::make_exception_ptr(
            IoError(kExitIo, path_, "out of memory compressing EXR rows " + std::to_string(c * lines_)));
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      if (error && !failed_) {
        failed_ = true;
        failure_ = error;
      }
      slot.ready = !error;
      changed_.notify_all();
      continue;
    }
    changed_.wait(lock);
  }
}

void ChunkWriter::run(exr_context_t ctx, int part, int level, int threads,
                      std::function<std::string(exr_result_t)> why) {
  ctx_ = ctx;
  part_ = part;
  why_ = std::move(why);
  // Why at most 8 threads: deflate on 8 cores outruns any disk, and the memory (window and
  // encoders, ~3 MB a chunk at 16k float) stays bounded on a many-core host.
  threads = std::max(1, std::min({threads, chunks_, kMaxThreads}));
  // Why this window: two chunks in flight per thread keep every thread busy while one writes.
  slots_.resize(static_cast<std::size_t>(2 * threads + 2));
  std::vector<std::unique_ptr<Encoder>> encoders;
  for (int t = 0; t < threads; ++t) {
    encoders.push_back(std::make_unique<Encoder>(level));
    if (!encoders.back()->deflater)
      throw IoError(kExitIo, path_, "cannot allocate a libdeflate compressor");
  }
  // Fewer members than threads (no thread to spare) still write every chunk: each claims the
  // next one.
  run_team(threads, threads, [this, &encoders](int t) { work(*encoders[t]); });
  if (failure_) std::rethrow_exception(failure_);
}

// The file the core library writes through (its write_fn), opened and closed by us. Why not the
// library's own file handling: with EXR_WRITE_FILE_DIRECTLY it unlinks the path when a write
// fails, which must never happen to a path we were given (it could be a device, or a file the
// caller means to keep), and it does not tell us errno.
struct FileSink {
  int fd = -1;
  int error = 0;  // errno of the first failed write
  ~FileSink() {
    if (fd >= 0) ::close(fd);
  }

  // pwrite semantics, as the core library expects; only one thread writes at a time here.
  static std::int64_t write(exr_const_context_t, void* user, const void* buffer, std::uint64_t size,
                            std::uint64_t offset, exr_stream_error_func_ptr_t) {
    auto* self = static_cast<FileSink*>(user);
    const auto* p = static_cast<const char*>(buffer);
    std::uint64_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(self->fd, p + done, size - done, static_cast<off_t>(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (!self->error) self->error = n < 0 ? errno : EIO;
        return -1;
      }
      done += static_cast<std::uint64_t>(n);
    }
    return static_cast<std::int64_t>(size);
  }
};

// Owns the core write context; exr_finish on every path so its memory is freed.
struct WriteContext {
  exr_context_t ctx = nullptr;
  ~WriteContext() {
    if (ctx) exr_finish(&ctx);
  }
};

// The attributes write_exr's C++ path (exr_io.cpp add_attributes) sets from meta, with the same
// names and types, so both writers describe an image identically.
void set_attributes(exr_context_t ctx, int part, const ImageMeta& meta, const std::string& path) {
  auto check = [&](exr_result_t rv, const char* what) {
    if (rv != EXR_ERR_SUCCESS)
      throw IoError(kExitIo, path, std::string("setting EXR attribute ") + what + ": " + exr_core::message(rv));
  };
  if (meta.layout) {
    check(exr_attr_set_string(ctx, part, "probe:layout", meta.layout->c_str()), "probe:layout");
    if (*meta.layout == "latlong") check(exr_attr_set_envmap(ctx, part, "envmap", EXR_ENVMAP_LATLONG), "envmap");
    if (*meta.layout == "cube-strip") check(exr_attr_set_envmap(ctx, part, "envmap", EXR_ENVMAP_CUBE), "envmap");
  }
  if (meta.orientation_deg)
    check(exr_attr_set_float(ctx, part, "probe:orientation", static_cast<float>(*meta.orientation_deg)),
          "probe:orientation");
  if (meta.nits_per_unit)
    check(exr_attr_set_float(ctx, part, "probe:nitsPerUnit", static_cast<float>(*meta.nits_per_unit)),
          "probe:nitsPerUnit");
  if (meta.colorspace)
    check(exr_attr_set_string(ctx, part, "probe:colorspace", meta.colorspace->c_str()), "probe:colorspace");
  if (!meta.lights_json.empty())
    check(exr_attr_set_string(ctx, part, "probe:lights", meta.lights_json.c_str()), "probe:lights");
  if (meta.chromaticities) {
    const Chromaticities& c = *meta.chromaticities;
    const exr_attr_chromaticities_t chroma = {
        static_cast<float>(c.red[0]),   static_cast<float>(c.red[1]),
        static_cast<float>(c.green[0]), static_cast<float>(c.green[1]),
        static_cast<float>(c.blue[0]),  static_cast<float>(c.blue[1]),
        static_cast<float>(c.white[0]), static_cast<float>(c.white[1])};
    check(exr_attr_set_chromaticities(ctx, part, "chromaticities", &chroma), "chromaticities");
  }
  for (const auto& [name, value] : meta.extra) {
    if (name == "capDate") {
      check(exr_attr_set_string(ctx, part, "capDate", value.c_str()), "capDate");
    } else if (name == "utcOffset" || name == "latitude" || name == "longitude" || name == "altitude") {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (end != value.c_str())
        check(exr_attr_set_float(ctx, part, name.c_str(), static_cast<float>(v)), name.c_str());
    }
  }
}

}  // namespace

bool write_exr_core(const std::string& path, const Image& img, bool half,
                    const std::string& compression, int deflate_level) {
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  // Why: the packing writes the host's float bytes as EXR's little-endian samples.
  return false;
#endif
  if (exr_core::disabled_by_env()) return false;
  if (compression != "zip" && compression != "zips") return false;
  const exr_compression_t ctype = compression == "zip" ? EXR_COMPRESSION_ZIP : EXR_COMPRESSION_ZIPS;
  const int lines = compression == "zip" ? 16 : 1;
  const int level = deflate_level > 0 ? std::min(deflate_level, 12)
                                      : half ? kHalfDeflateLevel : kFloatDeflateLevel;

  FileSink sink;
  sink.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (sink.fd < 0)
    throw IoError(kExitCantCreate, path, std::string("cannot create the EXR file: ") + std::strerror(errno));
  exr_core::clear_error();
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &exr_core::record_error;
  init.user_data = &sink;
  init.write_fn = &FileSink::write;
  WriteContext out;
  // The message of a failed write: errno's when the file said no, else the library's.
  auto why = [&](exr_result_t r) { return sink.error ? std::string(std::strerror(sink.error)) : exr_core::message(r); };
  exr_result_t rv = exr_start_write(&out.ctx, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &init);
  if (rv != EXR_ERR_SUCCESS) {
    out.ctx = nullptr;
    throw IoError(kExitIo, path, "cannot start the EXR file: " + exr_core::message(rv));
  }
  auto check = [&](exr_result_t r, const char* what) {
    if (r != EXR_ERR_SUCCESS) throw IoError(kExitIo, path, std::string(what) + ": " + why(r));
  };
  int part = 0;
  check(exr_add_part(out.ctx, nullptr, EXR_STORAGE_SCANLINE, &part), "adding the EXR part");
  check(exr_initialize_required_attr_simple(out.ctx, part, img.width(), img.height(), ctype),
        "setting the EXR header");
  const exr_pixel_type_t type = half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
  for (const char* name : kFileNames) {
    // Why logarithmic: Imf::Channel's default pLinear = false is stored as 0, which the core
    // API names EXR_PERCEPTUALLY_LOGARITHMIC.
    const int r = exr_add_channel(out.ctx, part, name, type, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
    check(static_cast<exr_result_t>(r), "adding an EXR channel");
  }
  set_attributes(out.ctx, part, img.meta, path);
  check(exr_write_header(out.ctx), "writing the EXR header");

  ChunkWriter writer(path, img, half, lines);
  writer.run(out.ctx, part, level, std::max(1, Imf::globalThreadCount()), why);

  exr_core::clear_error();
  rv = exr_finish(&out.ctx);  // writes the chunk offset table
  out.ctx = nullptr;
  check(rv, "finishing the EXR file");
  const int fd = sink.fd;
  sink.fd = -1;
  if (::close(fd) != 0) throw IoError(kExitIo, path, std::string("closing the EXR file: ") + std::strerror(errno));
  return true;
}

}  // namespace probe
