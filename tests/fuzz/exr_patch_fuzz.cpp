// Fuzzes write_exr_patched with the fuzzed file as its source: our header checks, the chunk
// table walk, copying chunks compressed, and decoding, patching and re-encoding changed ones.
#include "fuzz_input.h"
#include "probe/io/exr_io.h"
#include "probe/core/image.h"

#include <openexr.h>

namespace {

void quiet(exr_const_context_t, exr_result_t, const char*) {}

// The source's data window size through the core API, so the image has the size the patcher
// expects (any other size is refused before any chunk is touched).
bool source_size(const std::string& path, int* w, int* h) {
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = quiet;
  exr_context_t ctx = nullptr;
  if (exr_start_read(&ctx, path.c_str(), &init) != EXR_ERR_SUCCESS) return false;
  exr_attr_box2i_t dw;
  const bool ok = exr_get_data_window(ctx, 0, &dw) == EXR_ERR_SUCCESS;
  exr_finish(&ctx);
  if (!ok) return false;
  const std::int64_t ww = std::int64_t{dw.max.x} - dw.min.x + 1;
  const std::int64_t hh = std::int64_t{dw.max.y} - dw.min.y + 1;
  // Why the bound: the image is held whole; patching is what is fuzzed, not allocation.
  if (ww <= 0 || hh <= 0 || ww * hh > probe::fuzz::kMaxDecodedPixels / 16) return false;
  *w = static_cast<int>(ww);
  *h = static_cast<int>(hh);
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static probe::fuzz::InputFile source(".exr");
  static probe::fuzz::InputFile output(".out.exr");
  const std::string& path = source.write(data, size);
  int w = 0, h = 0;
  if (!source_size(path, &w, &h)) return 0;
  probe::Image img(w, h);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.at(c, x, y) = 0.25f * static_cast<float>((x + 3 * y + c) % 7);
  // An odd-sized input also patches a value no half holds (the patcher must refuse it cleanly).
  if (size % 2) img.at(0, w - 1, h - 1) = 1e6f;
  img.meta.layout = "latlong";
  std::vector<int> rows;
  for (int y = 0; y < h; y += 3) rows.push_back(y);
  rows.push_back(-1);  // out of range: ignored
  rows.push_back(h);
  probe::fuzz::expect_only_probe_errors([&] { probe::write_exr_patched(output.path(), path, img, rows); });
  std::remove(output.path().c_str());
  return 0;
}
