// for_each_strip (probe/io/codec.h): every row once, in order, whether the next strip is read
// ahead on a second thread or, with set_strip_threads(1), on the calling thread.
#include "probe/io/codec.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>
#include <vector>

namespace probe {
namespace {

// Rows whose pixels hold their row index; records the threads that read.
class CountingSource final : public RowSource {
 public:
  CountingSource(int w, int h, int fail_at = -1) : fail_at_(fail_at) {
    width_ = w;
    height_ = h;
  }
  void read_rows(int n, float* r, float* g, float* b) override {
    readers.push_back(std::this_thread::get_id());
    if (fail_at_ >= next_row_ && fail_at_ < next_row_ + n) throw std::runtime_error("bad row");
    for (int k = 0; k < n; ++k)
      for (int x = 0; x < width_; ++x) {
        const std::size_t i = static_cast<std::size_t>(k) * width_ + x;
        r[i] = g[i] = b[i] = static_cast<float>(next_row_ + k);
      }
    next_row_ += n;
  }
  int preferred_strip() const override { return 7; }
  std::vector<std::thread::id> readers;

 private:
  int fail_at_;
};

std::vector<int> rows_seen(CountingSource& src) {
  std::vector<int> rows;
  for_each_strip(src, [&](int y0, int n, const float* r, const float* g, const float* b) {
    for (int k = 0; k < n; ++k) {
      const float v = r[static_cast<std::size_t>(k) * src.width()];
      EXPECT_EQ(v, static_cast<float>(y0 + k));
      EXPECT_EQ(g[0], r[0]);
      EXPECT_EQ(b[0], r[0]);
      rows.push_back(y0 + k);
    }
  });
  return rows;
}

TEST(ForEachStrip, DeliversEveryRowInOrderOnEitherPath) {
  std::vector<int> want(50);
  for (int y = 0; y < 50; ++y) want[y] = y;
  for (int threads : {0, 2, 1}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    set_strip_threads(threads);
    CountingSource src(3, 50);
    EXPECT_EQ(rows_seen(src), want);
    if (threads == 1) {
      for (const auto& id : src.readers) EXPECT_EQ(id, std::this_thread::get_id());
    }
  }
  set_strip_threads(0);
}

TEST(ForEachStrip, ReaderErrorsPropagateOnEitherPath) {
  for (int threads : {2, 1}) {
    set_strip_threads(threads);
    CountingSource src(3, 50, /*fail_at=*/30);
    EXPECT_THROW(rows_seen(src), std::runtime_error) << "threads " << threads;
  }
  set_strip_threads(0);
}

}  // namespace
}  // namespace probe
