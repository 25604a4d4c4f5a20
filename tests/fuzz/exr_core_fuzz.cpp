// Fuzzes the ZIP/ZIPS scanline EXR path through OpenEXR's core API (ExrCoreReader): our part
// and channel choice, chunk table walk, inflation with libdeflate and the rows it scatters.
#include "io/exr_core_reader.h"
#include "fuzz_input.h"
#include "probe/io/exr_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static probe::fuzz::InputFile file(".exr");
  static const bool once = [] {
    probe::set_exr_threads(1);  // one process, one thread: reproducible findings
    return true;
  }();
  (void)once;
  const std::string& path = file.write(data, size);
  probe::fuzz::expect_only_probe_errors([&] {
    probe::ImageMeta meta;
    meta.compression = "zip";  // what open_exr's header read must have found for this path
    auto src = probe::ExrCoreReader::open(path, -1, meta);
    if (src) probe::fuzz::drain(*src);
  });
  return 0;
}
