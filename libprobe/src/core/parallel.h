// Private to libprobe: its one thread mechanism. Every parallel loop and every reader's or
// writer's helper threads go through here, so --threads means the same everywhere.
#pragma once

#include <functional>

namespace probe {

// The number of threads `threads` asks for (0: one per core).
int worker_count(int threads);

// Calls fn(begin, end) for consecutive ranges of `chunk` items covering [0, count), on up to
// `threads` threads (0: one per core; the calling thread is one of them), handed out
// dynamically so that uneven ranges do not leave threads idle. Each range is handed out exactly
// once, so a result written per range does not depend on the thread count. The first exception
// thrown by fn is rethrown after all threads finish; no range starts after it.
void parallel_for(int count, int chunk, int threads, const std::function<void(int begin, int end)>& fn);

// parallel_for over the rows [0, height) of an image in strips of 64 rows: the whole-image
// passes (colour conversion, previews, sky rendering, source extraction).
void parallel_row_strips(int height, int threads, const std::function<void(int y0, int y1)>& fn);

// Runs fn(t) for t = 0 … team − 1 at the same time, t = 0 on the calling thread and the others
// on helper threads, for team = min(worker_count(threads), wanted) members; returns the team
// size once all members have returned. When the system has no thread to spare the team is
// smaller (at least the calling thread), so members must share the work out dynamically, or the
// caller must finish what a missing member would have done. The first exception a member throws
// is rethrown after all have returned; the others are not stopped by it (their shared state
// should tell them).
int run_team(int threads, int wanted, const std::function<void(int t)>& fn);

}  // namespace probe
