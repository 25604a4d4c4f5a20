// Benchmark input generator: a W×(W/2) lat-long sky (gradient, 1 % pixel noise so compressors
// see camera-like data, a 0.53° sun) written with libprobe's writers. Not a test.
#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/io/image_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: make_probe WIDTH COMPRESSION|hdr OUT\n");
    return 64;
  }
  const int w = std::atoi(argv[1]), h = w / 2;
  const std::string comp = argv[2];
  probe::Image img(w, h);
  std::uint32_t state = 12345u;
  for (int y = 0; y < h; ++y) {
    const double e = M_PI / 2 - M_PI * (y + 0.5) / h;
    for (int x = 0; x < w; ++x) {
      state = state * 1664525u + 1013904223u;
      const double noise = 1.0 + 0.01 * ((state >> 8) / 16777216.0 - 0.5);
      const double sky = e > 0 ? 1.0 + 2.0 * std::sin(e) : 0.3;
      img.at(0, x, y) = static_cast<float>(sky * 0.7 * noise);
      img.at(1, x, y) = static_cast<float>(sky * 0.85 * noise);
      img.at(2, x, y) = static_cast<float>(sky * 1.0 * noise);
    }
  }
  const int sun_r = std::max(1, static_cast<int>(std::lround(0.265 / 360.0 * w)));
  for (int dy = -sun_r; dy <= sun_r; ++dy)
    for (int dx = -sun_r; dx <= sun_r; ++dx)
      if (dx * dx + dy * dy <= sun_r * sun_r)
        for (int c = 0; c < 3; ++c) img.at(c, w / 2 + dx, h / 4 + dy) = 5.0e4f;
  img.meta.layout = "latlong";
  try {
    probe::WriteOptions opt;
    opt.compression = comp == "hdr" ? "zip" : comp;
    probe::write_image(argv[3], img, opt);
  } catch (const probe::Error& e) {
    std::fprintf(stderr, "make_probe: %s\n", e.what());
    return e.exit_code();
  }
  return 0;
}
