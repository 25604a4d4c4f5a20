#include "io/exr_core_reader.h"
#include "io/exr_core_common.h"
#include "io/exr_strip.h"

#include "probe/core/error.h"

#include "core/parallel.h"

#include <ImfThreading.h>
#include <Imath/half.h>
#include <libdeflate.h>
#include <openexr_decode.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace probe {
namespace {

const exr_attr_chlist_entry_t* find_channel(const exr_attr_chlist_t* list, const char* name) {
  for (int i = 0; i < list->num_channels; ++i)
    if (std::strcmp(list->entries[i].name.str, name) == 0) return &list->entries[i];
  return nullptr;
}

bool has_rgb(const exr_attr_chlist_t* list) {
  return find_channel(list, "R") && find_channel(list, "G") && find_channel(list, "B");
}

// Why: OpenEXR's ZIP codec stores byte deltas, t[0] = b[0] and t[i] = b[i] − b[i−1] + 128
// (mod 256) (OpenEXR ImfZip.cpp / OpenEXRCore internal_zip.c). Undoing it is a running byte sum,
// b[i] = b[i−1] + t[i] − 128, done here in place.
void undo_zip_predictor(std::uint8_t* p, std::size_t n) {
  if (n < 2) return;
  std::size_t i = 1;
#ifdef __SSE2__
  // 16 bytes at a time: a prefix sum inside the register (log-step shifts), plus a carry that
  // holds b[i−1] broadcast to every lane. SSE2 only, so no -mssse3 / -mavx is assumed.
  const __m128i bias = _mm_set1_epi8(static_cast<char>(-128));
  __m128i carry = _mm_set1_epi8(static_cast<char>(p[0]));
  for (; i + 16 <= n; i += 16) {
    __m128i d = _mm_add_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i)), bias);
    d = _mm_add_epi8(d, _mm_slli_si128(d, 1));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 2));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 4));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 8));
    // The block's total delta (its last prefix byte) to all lanes; it does not depend on the
    // carry, so the loop-carried chain is a single add.
    __m128i total = _mm_srli_si128(d, 15);
    total = _mm_unpacklo_epi8(total, total);
    total = _mm_shufflelo_epi16(total, 0);
    total = _mm_shuffle_epi32(total, 0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + i), _mm_add_epi8(d, carry));
    carry = _mm_add_epi8(carry, total);
  }
#endif
  std::uint8_t prev = p[i - 1];
  for (; i < n; ++i) {
    prev = static_cast<std::uint8_t>(prev + p[i] - 128);
    p[i] = prev;
  }
}

// Why: before the predictor, OpenEXR's ZIP splits the bytes into two halves, even-indexed bytes
// first, then odd-indexed ones (first half has (n + 1) / 2 bytes). This puts them back:
// out[2k] = in[k], out[2k + 1] = in[half + k]. Decoding undoes the predictor first, then this,
// the reverse of the encoder's order.
void interleave_halves(const std::uint8_t* in, std::uint8_t* out, std::size_t n) {
  const std::size_t half = (n + 1) / 2;
  const std::uint8_t* lo = in;
  const std::uint8_t* hi = in + half;
  std::size_t k = 0;
#ifdef __SSE2__
  for (; 2 * k + 32 <= n; k += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(lo + k));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(hi + k));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm_unpacklo_epi8(a, b));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k + 16), _mm_unpackhi_epi8(a, b));
  }
#endif
  for (; 2 * k < n; ++k) {
    out[2 * k] = lo[k];
    if (2 * k + 1 < n) out[2 * k + 1] = hi[k];
  }
}

// Little-endian halves (EXR's byte order, and this host's: see open()) to floats.
// Why the table: it is what Imath::half → float uses, so both paths agree bit for bit, NaN
// payloads included. (An SSE2 bit-twiddling version measured no faster: this loop waits on
// memory, not on arithmetic.)
void half_row_to_float(const std::uint8_t* src, float* dst, int width) {
  for (int x = 0; x < width; ++x) {
    std::uint16_t h;
    std::memcpy(&h, src + 2 * static_cast<std::size_t>(x), sizeof h);
    dst[x] = imath_half_to_float_table[h].f;
  }
}

}  // namespace

// One decoding thread's state, kept across read_rows calls so buffers are allocated once.
struct ExrCoreReader::Worker {
  // Why {} and not EXR_DECODE_PIPELINE_INITIALIZER: the same zero-initialisation, but the macro's
  // { 0 } draws clang's -Wmissing-field-initializers.
  exr_decode_pipeline_t pipe{};
  bool pipe_ready = false;
  exr_const_context_t ctx = nullptr;
  libdeflate_decompressor* inflater = nullptr;
  std::vector<std::uint8_t> scratch;  // inflated bytes, before predictor and interleave
  std::string error;                  // why the last chunk failed
  int error_row = -1;                 // first row of that chunk (0 = top of the image)
  std::uint8_t unused_output[4] = {};  // see decode_chunk: needed to pick read routines

  Worker() : inflater(libdeflate_alloc_decompressor()) {}
  ~Worker() {
    if (pipe_ready) exr_decoding_destroy(ctx, &pipe);
    if (inflater) libdeflate_free_decompressor(inflater);
  }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // The pipeline's decompress step, replacing OpenEXR's zlib-based one with libdeflate.
  static exr_result_t decompress(exr_decode_pipeline_t* pipe) {
    auto* self = static_cast<Worker*>(pipe->decoding_user_data);
    const std::size_t packed = pipe->chunk.packed_size;
    const std::size_t unpacked = pipe->chunk.unpacked_size;
    // Why: OpenEXR writers store a chunk raw when deflate would not shrink it, and readers
    // recognise that by packed size == unpacked size (OpenEXRCore decoding.c decompress_data,
    // ImfZipCompressor). The pipeline then aliases unpacked_buffer to packed_buffer.
    if (packed == unpacked) {
      if (pipe->unpacked_buffer != pipe->packed_buffer)
        std::memcpy(pipe->unpacked_buffer, pipe->packed_buffer, unpacked);
      return EXR_ERR_SUCCESS;
    }
    if (!self->inflater) {
      self->error = "cannot allocate a libdeflate decompressor";
      return EXR_ERR_OUT_OF_MEMORY;
    }
    // Why the catch: this runs inside OpenEXR's C code, which an exception must not cross.
    try {
      if (self->scratch.size() < unpacked) self->scratch.resize(unpacked);
    } catch (const std::bad_alloc&) {
      self->error = "out of memory for a " + std::to_string(unpacked) + "-byte block";
      return EXR_ERR_OUT_OF_MEMORY;
    }
    // No actual-size pointer: libdeflate then fails unless the stream inflates to exactly
    // `unpacked` bytes, so a short or overlong chunk is caught here. The zlib wrapper's Adler-32
    // catches flipped bits.
    const libdeflate_result res = libdeflate_zlib_decompress(
        self->inflater, pipe->packed_buffer, packed, self->scratch.data(), unpacked, nullptr);
    if (res != LIBDEFLATE_SUCCESS) {
      self->error = res == LIBDEFLATE_SHORT_OUTPUT
                        ? "ZIP data ends before the block is full"
                        : res == LIBDEFLATE_INSUFFICIENT_SPACE
                              ? "ZIP data is corrupt (it runs past the block's size)"
                              : "ZIP data is not a valid zlib stream";
      return EXR_ERR_CORRUPT_CHUNK;
    }
    undo_zip_predictor(self->scratch.data(), unpacked);
    interleave_halves(self->scratch.data(), static_cast<std::uint8_t*>(pipe->unpacked_buffer),
                      unpacked);
    return EXR_ERR_SUCCESS;
  }
};

ExrCoreReader::ExrCoreReader(std::string path, exr_context_t ctx, int part)
    : path_(std::move(path)), ctx_(ctx), part_(part) {}

ExrCoreReader::~ExrCoreReader() {
  workers_.clear();  // pipelines refer to the context: destroy them first
  if (ctx_) exr_finish(&ctx_);
}

std::unique_ptr<ExrCoreReader> ExrCoreReader::open(const std::string& path, int part,
                                                   const ImageMeta& meta) {
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  // Why: the unpacking below reads EXR's little-endian samples in place.
  return nullptr;
#endif
  if (exr_core::disabled_by_env()) return nullptr;
  // Cheap test first, from the header the C++ path has already read.
  if (meta.compression != "zip" && meta.compression != "zips") return nullptr;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = &exr_core::record_error;
  // Why no chunk reconstruction: a damaged offset table should be a DataError, not a scan of
  // the file for blocks that look plausible.
  init.flags = EXR_CONTEXT_FLAG_SILENT_HEADER_PARSE | EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
  exr_context_t ctx = nullptr;
  if (exr_start_read(&ctx, path.c_str(), &init) != EXR_ERR_SUCCESS) return nullptr;
  int parts = 0;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS) parts = 0;
  if (part < 0) {
    // Same rule as ExrSource: the first part with R, G, B or Y.
    for (int p = 0; p < parts && part < 0; ++p) {
      const exr_attr_chlist_t* list = nullptr;
      if (exr_get_channels(ctx, p, &list) == EXR_ERR_SUCCESS && list &&
          (has_rgb(list) || find_channel(list, "Y")))
        part = p;
    }
  }
  std::unique_ptr<ExrCoreReader> reader(new ExrCoreReader(path, ctx, part));
  if (part < 0 || part >= parts || !reader->configure(meta)) return nullptr;
  return reader;
}

bool ExrCoreReader::configure(const ImageMeta& meta) {
  exr_storage_t storage;
  exr_compression_t compression;
  exr_attr_box2i_t dw;
  const exr_attr_chlist_t* list = nullptr;
  if (exr_get_storage(ctx_, part_, &storage) != EXR_ERR_SUCCESS ||
      storage != EXR_STORAGE_SCANLINE)
    return false;
  if (exr_get_compression(ctx_, part_, &compression) != EXR_ERR_SUCCESS ||
      (compression != EXR_COMPRESSION_ZIP && compression != EXR_COMPRESSION_ZIPS))
    return false;
  if (exr_get_data_window(ctx_, part_, &dw) != EXR_ERR_SUCCESS) return false;
  if (exr_get_scanlines_per_chunk(ctx_, part_, &lines_per_chunk_) != EXR_ERR_SUCCESS ||
      lines_per_chunk_ < 1)
    return false;
  if (exr_get_channels(ctx_, part_, &list) != EXR_ERR_SUCCESS || !list) return false;
  const std::int64_t w = static_cast<std::int64_t>(dw.max.x) - dw.min.x + 1;
  const std::int64_t h = static_cast<std::int64_t>(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || h <= 0 || w > INT32_MAX || h > INT32_MAX) return false;
  width_ = static_cast<int>(w);
  height_ = static_cast<int>(h);
  min_y_ = dw.min.y;

  // The scanline layout of an inflated chunk: for each line, each channel in the file's
  // (alphabetical) order, width samples of 2 (half) or 4 (float, uint) bytes.
  const char* wanted[3] = {"R", "G", "B"};
  // Luminance/chroma (Y, RY, BY) needs OpenEXR's conversion to RGB: left to the C++ path.
  if (!has_rgb(list) && (find_channel(list, "RY") || find_channel(list, "BY"))) return false;
  plane_count_ = has_rgb(list) ? 3 : 1;
  if (plane_count_ == 1) wanted[0] = "Y";
  bool found[3] = {false, false, false};
  std::size_t offset = 0;
  for (int i = 0; i < list->num_channels; ++i) {
    const exr_attr_chlist_entry_t& c = list->entries[i];
    // Subsampled channels change the layout line by line: left to the C++ path.
    if (c.x_sampling != 1 || c.y_sampling != 1) return false;
    const std::size_t bytes = c.pixel_type == EXR_PIXEL_HALF ? 2 : 4;
    for (int k = 0; k < plane_count_; ++k) {
      if (std::strcmp(c.name.str, wanted[k]) != 0) continue;
      if (c.pixel_type != EXR_PIXEL_HALF && c.pixel_type != EXR_PIXEL_FLOAT) return false;
      planes_[k].offset = offset;
      planes_[k].half = c.pixel_type == EXR_PIXEL_HALF;
      found[k] = true;
    }
    offset += bytes * static_cast<std::size_t>(width_);
  }
  for (int k = 0; k < plane_count_; ++k)
    if (!found[k]) return false;
  line_bytes_ = offset;

  meta_ = meta;
  strip_ = exr_strip_rows(lines_per_chunk_, width_);  // the same rule as ExrSource

  // Why: set_exr_threads (the tools' --threads) governs both EXR paths; 0 means serial.
  const int threads = std::max(1, Imf::globalThreadCount());
  for (int t = 0; t < threads; ++t) workers_.push_back(std::make_unique<Worker>());
  for (const auto& wk : workers_)
    if (!wk->inflater) return false;

  // Why: the first chunk lookup loads the offset table; doing it here, on one thread, keeps
  // that out of the threaded section and rejects a file whose table cannot be read.
  exr_chunk_info_t cinfo;
  return exr_read_scanline_chunk_info(ctx_, part_, min_y_, &cinfo) == EXR_ERR_SUCCESS;
}

bool ExrCoreReader::decode_chunk(Worker& wk, int chunk, int n, float* const planes[3]) {
  const int chunk_row = chunk * lines_per_chunk_;  // rows from the top of the data window
  wk.error.clear();
  exr_core::clear_error();
  auto fail = [&](const std::string& why) {
    wk.error = why;
    wk.error_row = chunk_row;
    return false;
  };
  exr_chunk_info_t cinfo;
  exr_result_t rv = exr_read_scanline_chunk_info(ctx_, part_, min_y_ + chunk_row, &cinfo);
  if (rv != EXR_ERR_SUCCESS) return fail(exr_core::message(rv));
  const int lines = std::min(lines_per_chunk_, height_ - chunk_row);
  if (cinfo.start_y != min_y_ + chunk_row || cinfo.height != lines || cinfo.width != width_ ||
      cinfo.unpacked_size != line_bytes_ * static_cast<std::size_t>(lines))
    return fail("block header does not match the image layout");

  if (!wk.pipe_ready) {
    rv = exr_decoding_initialize(ctx_, part_, &cinfo, &wk.pipe);
    if (rv != EXR_ERR_SUCCESS) return fail(exr_core::message(rv));
    wk.ctx = ctx_;
    wk.pipe_ready = true;
    // exr_decoding_choose_default_routines only installs its chunk reader when some channel
    // has an output; give the first one a dummy, then drop the unpack step it picks: we unpack
    // ourselves (below), straight into the caller's float rows.
    exr_coding_channel_info_t& c = wk.pipe.channels[0];
    c.decode_to_ptr = wk.unused_output;
    c.user_bytes_per_element = c.bytes_per_element;
    c.user_data_type = c.data_type;
    c.user_pixel_stride = c.bytes_per_element;
    c.user_line_stride = c.bytes_per_element * c.width;
    rv = exr_decoding_choose_default_routines(ctx_, part_, &wk.pipe);
    if (rv != EXR_ERR_SUCCESS) return fail(exr_core::message(rv));
    wk.pipe.decompress_fn = &Worker::decompress;
    wk.pipe.unpack_and_convert_fn = nullptr;
    wk.pipe.decoding_user_data = &wk;
  } else {
    rv = exr_decoding_update(ctx_, part_, &cinfo, &wk.pipe);
    if (rv != EXR_ERR_SUCCESS) return fail(exr_core::message(rv));
  }
  rv = exr_decoding_run(ctx_, part_, &wk.pipe);
  if (rv != EXR_ERR_SUCCESS) return fail(wk.error.empty() ? exr_core::message(rv) : wk.error);
  if (!wk.pipe.unpacked_buffer) return fail("block decoded to nothing");

  const auto* data = static_cast<const std::uint8_t*>(wk.pipe.unpacked_buffer);
  const int first = std::max(chunk_row, next_row_);
  const int last = std::min(chunk_row + lines, next_row_ + n);  // exclusive
  const std::size_t w = static_cast<std::size_t>(width_);
  for (int row = first; row < last; ++row) {
    const std::uint8_t* line = data + static_cast<std::size_t>(row - chunk_row) * line_bytes_;
    for (int k = 0; k < plane_count_; ++k) {
      float* dst = planes[k] + static_cast<std::size_t>(row - next_row_) * w;
      if (planes_[k].half)
        half_row_to_float(line + planes_[k].offset, dst, width_);
      else
        std::memcpy(dst, line + planes_[k].offset, w * sizeof(float));
    }
  }
  return true;
}

void ExrCoreReader::read_rows(int n, float* r, float* g, float* b) {
  float* const planes[3] = {r, g, b};
  const int first_chunk = next_row_ / lines_per_chunk_;
  const int last_chunk = (next_row_ + n - 1) / lines_per_chunk_;
  const int chunks = last_chunk - first_chunk + 1;
  // Chunks are handed out one at a time from a shared counter, so a slow chunk (a busy sky
  // compresses worse than a flat ground) does not leave the other threads idle.
  std::atomic<int> next_chunk{first_chunk};
  std::atomic<bool> failed{false};
  auto work = [&](Worker& wk) {
    // A claimed chunk is always decoded, and chunks are claimed top down, so every chunk above
    // a failing one is decoded too: the topmost bad chunk is the one reported.
    while (!failed) {
      const int c = next_chunk++;
      if (c > last_chunk) return;
      bool ok = false;
      try {  // a failure is kept with its row, so that the topmost one is reported
        ok = decode_chunk(wk, c, n, planes);
      } catch (const std::exception& e) {
        wk.error = e.what();
        wk.error_row = c * lines_per_chunk_;
      }
      if (!ok) {
        failed = true;
        return;
      }
    }
  };
  const int threads = std::min<int>(static_cast<int>(workers_.size()), chunks);
  for (auto& wk : workers_) wk->error_row = -1;
  // Fewer members than threads (no thread to spare) take the remaining chunks.
  run_team(threads, threads, [&](int t) { work(*workers_[t]); });

  if (failed) {
    // The topmost failure, so the message does not depend on thread timing.
    const Worker* worst = nullptr;
    for (const auto& wk : workers_)
      if (wk->error_row >= 0 && (!worst || wk->error_row < worst->error_row)) worst = wk.get();
    const int row = worst ? worst->error_row : next_row_;
    const int end = std::min(height_, row + lines_per_chunk_) - 1;
    throw DataError(path_, "corrupt or truncated EXR data at row " + std::to_string(row) +
                               " (block of rows " + std::to_string(row) + "-" +
                               std::to_string(end) + "): " + (worst ? worst->error : "unknown"));
  }
  if (plane_count_ == 1) {
    const std::size_t bytes = sizeof(float) * static_cast<std::size_t>(width_) * n;
    std::memcpy(g, r, bytes);
    std::memcpy(b, r, bytes);
  }
  next_row_ += n;
}

}  // namespace probe
