#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace probe {
namespace {

constexpr int kStripRows = 64;

}  // namespace

int worker_count(int threads) {
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void for_each_strip(int height, int threads, const std::function<void(int y0, int y1)>& fn) {
  const int strips = (height + kStripRows - 1) / kStripRows;
  threads = std::max(1, std::min(worker_count(threads), strips));
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    for (int s = next++; s < strips; s = next++) {
      try {
        const int y0 = s * kStripRows;
        fn(y0, std::min(height, y0 + kStripRows));
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = strips;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace probe
