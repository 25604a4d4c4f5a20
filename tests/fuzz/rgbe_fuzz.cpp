// Fuzzes the Radiance RGBE reader (open_rgbe): header lines, resolution string and the three
// scanline encodings, every row read; and write_rgbe_patched with the fuzzed file as its
// source (the scanline walk that finds what to copy, on any bytes).
#include "fuzz_input.h"
#include "probe/core/image.h"
#include "probe/io/rgbe.h"

#include <cstdio>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static probe::fuzz::InputFile file(".hdr");
  static probe::fuzz::InputFile output(".out.hdr");
  const std::string& path = file.write(data, size);
  probe::fuzz::expect_only_probe_errors([&] {
    auto src = probe::open_rgbe(path);
    const std::int64_t w = src->width(), h = src->height();
    // Why the bound: the image is held whole; the patcher is what is fuzzed, not allocation.
    if (w > 0 && h > 0 && w * h <= probe::fuzz::kMaxDecodedPixels / 16) {
      probe::Image img(static_cast<int>(w), static_cast<int>(h));
      std::vector<int> rows;
      for (int y = 0; y < h; y += 3) rows.push_back(y);
      rows.push_back(-1);  // out of range: ignored
      std::string why;
      probe::write_rgbe_patched(output.path(), path, img, rows, &why);
      std::remove(output.path().c_str());
    }
    probe::fuzz::drain(*src);
  });
  return 0;
}
