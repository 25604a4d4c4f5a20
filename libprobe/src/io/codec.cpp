#include "probe/io/codec.h"

#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <vector>

namespace probe {
namespace {

std::atomic<int> g_strip_threads{0};  // set_strip_threads

}  // namespace

void set_strip_threads(int threads) { g_strip_threads.store(std::max(threads, 0)); }

Image read_all(RowSource& src) {
  Image img = Image::uninitialized(src.width(), src.height());
  img.meta = src.meta();
  const std::size_t w = static_cast<std::size_t>(src.width());
  while (src.next_row() < src.height()) {
    const int y = src.next_row();
    int n = src.preferred_strip();
    if (n < 1) n = 1;
    if (y + n > src.height()) n = src.height() - y;
    src.read_rows(n, img.plane(0) + y * w, img.plane(1) + y * w, img.plane(2) + y * w);
  }
  return img;
}

void for_each_strip(RowSource& src,
                    const std::function<void(int, int, const float*, const float*, const float*)>& fn) {
  const std::size_t w = static_cast<std::size_t>(src.width());
  const int strip = std::max(1, src.preferred_strip());
  struct Buffer {
    std::vector<float> r, g, b;
    int y0 = 0, n = 0;
  };
  Buffer buf[2];
  for (Buffer& b : buf) b.r.resize(w * strip), b.g.resize(w * strip), b.b.resize(w * strip);
  auto fill = [&src, strip](Buffer& b) {
    b.y0 = src.next_row();
    b.n = std::min(strip, src.height() - b.y0);
    if (b.n > 0) src.read_rows(b.n, b.r.data(), b.g.data(), b.b.data());
  };
  fill(buf[0]);
  int cur = 0;
  while (buf[cur].n > 0) {
    Buffer& next = buf[1 - cur];
    const bool more = src.next_row() < src.height();
    if (!more) next.n = 0;
    // Member 1 reads the next strip while member 0 hands this one to fn; with no second thread
    // to be had, the read follows. fn's failure is the one reported when both fail.
    std::exception_ptr fn_failure, fill_failure;
    // Why not with --threads 1: a batch runs one tool a core (make -j), where a read-ahead
    // thread only contends with the other jobs, and is spawned again for every strip.
    const bool ahead = more && worker_count(g_strip_threads.load(std::memory_order_relaxed)) >= 2;
    const int team = run_team(2, ahead ? 2 : 1, [&](int t) {
      try {
        if (t == 1) {
          fill(next);
        } else {
          fn(buf[cur].y0, buf[cur].n, buf[cur].r.data(), buf[cur].g.data(), buf[cur].b.data());
        }
      } catch (...) {
        (t == 1 ? fill_failure : fn_failure) = std::current_exception();
      }
    });
    if (fn_failure) std::rethrow_exception(fn_failure);
    if (more && team < 2) fill(next);
    if (fill_failure) std::rethrow_exception(fill_failure);
    cur = 1 - cur;
  }
}

}  // namespace probe
