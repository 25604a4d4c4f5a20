// The streaming interface every image reader implements: rows come top to bottom, a strip at a
// time, into planar float buffers, so a pass over a 16k probe never needs the whole image.
#pragma once

#include "probe/core/image.h"

#include <functional>
#include <memory>
#include <string>

namespace probe {

class RowSource {
 public:
  virtual ~RowSource() = default;
  int width() const { return width_; }
  int height() const { return height_; }
  const ImageMeta& meta() const { return meta_; }
  // Rows delivered so far; the next read_rows starts here.
  int next_row() const { return next_row_; }
  // Decodes the next n rows (n ≥ 1, next_row() + n ≤ height()) into r, g, b, each holding
  // n × width() floats, row-major. Single-channel files give r = g = b. Throws DataError on
  // corrupt or truncated data, naming the file and the row.
  virtual void read_rows(int n, float* r, float* g, float* b) = 0;
  // Rows per call that suit this decoder (EXR: a multiple of its block height).
  virtual int preferred_strip() const { return 64; }

 protected:
  int width_ = 0;
  int height_ = 0;
  int next_row_ = 0;
  ImageMeta meta_;
};

// How writers encode pixels.
struct WriteOptions {
  bool half = true;                   // EXR: half (default) or float
  std::string compression = "zip";    // EXR: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab
};

// Reads every remaining row of src into a whole image (meta copied).
Image read_all(RowSource& src);

// Streams the remaining rows of src through fn, a strip at a time, double-buffered: the next
// strip decodes on a second thread while fn works on this one. fn(y0, n, r, g, b) gets planar
// rows y0 … y0+n−1. Errors from either side propagate; the reader never outruns fn by more than
// one strip, so memory stays at two strips.
void for_each_strip(RowSource& src,
                    const std::function<void(int y0, int n, const float* r, const float* g,
                                             const float* b)>& fn);

// Threads for_each_strip may use: 1 reads each strip on the calling thread, after fn has had the
// previous one; 0 (the default: when the machine has two or more cores) or more reads ahead on
// a second thread.
void set_strip_threads(int threads);

}  // namespace probe
