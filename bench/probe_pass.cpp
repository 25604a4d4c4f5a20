// Benchmark driver: opens a probe with libprobe's readers and makes one streaming photometry
// pass over it (what probe-range does), printing wall time and peak RSS. Not a test.
#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/io/image_io.h"
#include "probe/photometry/photometry.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: probe_pass FILE\n");
    return 64;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    probe::set_exr_threads(0);
    auto src = probe::open_image(argv[1], probe::ReadOptions{});
    const probe::Layout layout(probe::LayoutKind::kLatLong, src->width(), src->height());
    probe::PhotometryPass pass(layout, {0.2126729, 0.7151522, 0.0721750});
    const int w = src->width();
    probe::for_each_strip(*src, [&](int y0, int n, const float* r, const float* g, const float* b) {
      pass.add_rows(y0, n, r, g, b);
    });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("%s\t%dx%d\t%.3f s\t%ld MB\tE_h=%.6g\n", argv[1], w, src->height(), s,
                ru.ru_maxrss / 1024, pass.horizontal_up() * 179.0);
  } catch (const probe::Error& e) {
    std::fprintf(stderr, "probe_pass: %s\n", e.what());
    return e.exit_code();
  }
  return 0;
}
