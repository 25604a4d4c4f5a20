// The fast path for ZIP / ZIPS scanline EXR: OpenEXR's core C API reads the chunks, libdeflate
// inflates them on several threads. It gives the same floats, bit for bit, as ExrSource.
// Setting PROBE_EXR_CORE=0 in the environment turns it off (escape hatch: the C++ path is used).
#pragma once

#include "probe/io/codec.h"

#include <openexr.h>

#include <memory>
#include <string>
#include <vector>

namespace probe {

class ExrCoreReader final : public RowSource {
 public:
  // A reader for part `part` of the EXR file at path (part < 0: the first part with R, G, B or
  // Y channels, as open_exr chooses), or nullptr when this path does not apply: PROBE_EXR_CORE
  // is "0", or the part is not a scanline image with ZIP or ZIPS compression whose channels are
  // all unsubsampled and whose chosen channels (R, G, B, or Y without RY, BY) are half or float. Also nullptr
  // when the core library cannot parse the header; the caller then uses the C++ path, which
  // reports the problem. meta (what the C++ header reader found) is copied verbatim, so both
  // paths describe a file the same way. Never throws for a file it cannot handle.
  static std::unique_ptr<ExrCoreReader> open(const std::string& path, int part,
                                             const ImageMeta& meta);
  ~ExrCoreReader() override;
  ExrCoreReader(const ExrCoreReader&) = delete;
  ExrCoreReader& operator=(const ExrCoreReader&) = delete;

  // Decodes the chunks covering the next n rows on up to Imf::globalThreadCount() threads
  // (set_exr_threads; at least one). Rows of a chunk outside the request are decoded and
  // dropped, so strips that are a multiple of the chunk height waste nothing.
  void read_rows(int n, float* r, float* g, float* b) override;
  int preferred_strip() const override { return strip_; }

 private:
  // Where an output channel lies within one scanline of an inflated chunk.
  struct Plane {
    std::size_t offset = 0;  // bytes from the start of the scanline
    bool half = true;        // else float
  };
  struct Worker;

  ExrCoreReader(std::string path, exr_context_t ctx, int part);
  bool configure(const ImageMeta& meta);
  // Decodes chunk `chunk` (0 = top of the data window) into the rows of r, g, b that the
  // current request [next_row_, next_row_ + n) covers. Returns false with worker.error set.
  bool decode_chunk(Worker& worker, int chunk, int n, float* const planes[3]);

  std::string path_;
  exr_context_t ctx_ = nullptr;
  int part_ = 0;
  int min_y_ = 0;              // data window top (pixels)
  int lines_per_chunk_ = 16;
  std::size_t line_bytes_ = 0;  // bytes of one scanline, all channels
  Plane planes_[3];
  int plane_count_ = 3;         // 1 for luminance (Y) files
  int strip_ = 128;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace probe
