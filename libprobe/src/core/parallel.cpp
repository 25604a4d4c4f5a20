#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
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

int run_team(int threads, int wanted, const std::function<void(int t)>& fn) {
  const int team = std::max(1, std::min(worker_count(threads), wanted));
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto member = [&](int t) {
    try {
      fn(t);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> helpers;
  helpers.reserve(static_cast<std::size_t>(team));  // then only thread creation can throw
  for (int t = 1; t < team; ++t) {
    try {
      helpers.emplace_back(member, t);
    } catch (const std::system_error&) {
      break;  // no thread to spare: the members we have do all the work
    }
  }
  member(0);
  for (auto& h : helpers) h.join();
  if (failure) std::rethrow_exception(failure);
  return 1 + static_cast<int>(helpers.size());
}

void parallel_for(int count, int chunk, int threads, const std::function<void(int begin, int end)>& fn) {
  if (count <= 0) return;
  chunk = std::max(1, chunk);
  const int chunks = (count + chunk - 1) / chunk;
  std::atomic<int> next{0};
  run_team(threads, chunks, [&](int) {
    for (int c = next++; c < chunks; c = next++) {
      try {
        const int begin = c * chunk;
        fn(begin, std::min(count, begin + chunk));
      } catch (...) {
        next = chunks;  // stop handing out work; run_team rethrows the first failure
        throw;
      }
    }
  });
}

void parallel_row_strips(int height, int threads, const std::function<void(int y0, int y1)>& fn) {
  parallel_for(height, kStripRows, threads, fn);
}

}  // namespace probe
