// Private to libprobe: the strip-parallel loop of whole-image passes (colour conversion,
// previews, sky rendering, source extraction).
#pragma once

#include <functional>

namespace probe {

// Calls fn(y0, y1) for consecutive row ranges of 64 rows covering [0, height), on up to
// `threads` threads (0: one per core), handed out dynamically so that uneven rows do not leave
// threads idle. The first exception thrown by fn is rethrown after all threads finish.
void for_each_strip(int height, int threads, const std::function<void(int y0, int y1)>& fn);

// The number of threads for_each_strip uses for `threads` (0: one per core).
int worker_count(int threads);

}  // namespace probe
