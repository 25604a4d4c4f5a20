// Fuzzes the portable float map reader (open_pfm): header, byte order, truncated data.
#include "fuzz_input.h"
#include "probe/io/pfm.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static probe::fuzz::InputFile file(".pfm");
  const std::string& path = file.write(data, size);
  probe::fuzz::expect_only_probe_errors([&] {
    auto src = probe::open_pfm(path);
    probe::fuzz::drain(*src);
  });
  return 0;
}
