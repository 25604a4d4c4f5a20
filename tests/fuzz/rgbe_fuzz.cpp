// Fuzzes the Radiance RGBE reader (open_rgbe): header lines, resolution string and the three
// scanline encodings, every row read.
#include "fuzz_input.h"
#include "probe/io/rgbe.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static probe::fuzz::InputFile file(".hdr");
  const std::string& path = file.write(data, size);
  probe::fuzz::expect_only_probe_errors([&] {
    auto src = probe::open_rgbe(path);
    probe::fuzz::drain(*src);
  });
  return 0;
}
