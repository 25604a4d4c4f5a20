// Benchmark helper (not a test): the memory of the environment sampling tables of a
// lat-long probe against its float RGB image. Reads the probe, builds the EnvSampler the
// renderer builds, and prints the tables' bytes (EnvSampler::memory_bytes), the same from the
// data structure's counts (EnvSampler::table_bytes: 8 bytes a pixel + 24 a row, env_sampling.h), the float image's
// bytes (3 w h floats) and the process's resident set before and after building the tables.
#include "probe/render/env_sampling.h"
#include "probe/core/error.h"
#include "probe/io/image_io.h"
#include "probe/core/layout.h"
#include "probe/photometry/photometry.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

namespace {

long rss_kb(const char* key) {  // VmRSS or VmHWM from /proc/self/status, kB
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::string k = std::string(key) + ":";
  while (std::getline(f, line))
    if (line.rfind(k, 0) == 0) return std::stol(line.substr(k.size()));
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: env_tables LATLONG_PROBE\n");
    return 64;
  }
  try {
    const probe::Image img = probe::read_image(argv[1], probe::ReadOptions{});
    const probe::Layout layout(probe::LayoutKind::kLatLong, img.width(), img.height());
    const auto weights = probe::probe_luminance_weights(img.meta, std::nullopt);
    const long before = rss_kb("VmRSS");
    const auto t0 = std::chrono::steady_clock::now();
    const probe::EnvSampler sampler(img, layout, weights);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long after = rss_kb("VmRSS");
    const double w = img.width(), h = img.height();
    const double image = 3.0 * w * h * sizeof(float);
    const double counted = static_cast<double>(probe::EnvSampler::table_bytes(img.width(), img.height(), 0));
    std::printf("probe\t%dx%d\nimage_bytes\t%.0f\ntables_bytes\t%zu\ntables_counted_bytes\t%.0f\n"
                "tables_over_image\t%.4f\nrss_before_kB\t%ld\nrss_after_kB\t%ld\nrss_growth_bytes\t%.0f\n"
                "peak_rss_kB\t%ld\nbuild_s\t%.3f\n",
                img.width(), img.height(), image, sampler.memory_bytes(), counted,
                sampler.memory_bytes() / image, before, after, (after - before) * 1024.0, rss_kb("VmHWM"), s);
  } catch (const probe::Error& e) {
    std::fprintf(stderr, "env_tables: %s\n", e.what());
    return e.exit_code();
  }
  return 0;
}
