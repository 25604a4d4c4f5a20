// The Radiance RGBE writer (rgbe.h): header, then one scanline a row, run-length encoded as
// Radiance's fwritecolrs does.
#include "io/rgbe_internal.h"

#include "probe/core/error.h"
#include "probe/core/number_format.h"
#include "probe/io/rgbe.h"
#include "probe/version.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace probe {
namespace {

using namespace rgbe_detail;

// Encodes row y of img as one scanline (planes: scratch of 4 × width bytes).
void encode_row(const Image& img, int y, std::vector<std::uint8_t>& planes,
                std::vector<std::uint8_t>& out) {
  const int w = img.width();
  const std::size_t row = std::size_t(y) * w;
  const float* r = img.plane(0) + row;
  const float* g = img.plane(1) + row;
  const float* b = img.plane(2) + row;
  out.clear();
  if (w < kMinRleWidth || w > kMaxRleWidth) {
    out.resize(4 * std::size_t(w));
    for (int x = 0; x < w; ++x) float_to_rgbe(r[x], g[x], b[x], &out[4 * std::size_t(x)]);
    return;
  }
  std::uint8_t px[4];
  for (int x = 0; x < w; ++x) {
    float_to_rgbe(r[x], g[x], b[x], px);
    for (int c = 0; c < 4; ++c) planes[c * std::size_t(w) + x] = px[c];
  }
  out.insert(out.end(), {2, 2, static_cast<std::uint8_t>(w >> 8),
                         static_cast<std::uint8_t>(w & 0xff)});
  for (int c = 0; c < 4; ++c) encode_channel(planes.data() + c * std::size_t(w), w, out);
}

// Header values are single lines.
std::string one_line(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

std::string make_header(const Image& img) {
  const ImageMeta& m = img.meta;
  std::string h = "#?RADIANCE\nSOFTWARE=probe-tools " + std::string(kVersion) + "\n";
  // Why: the pixels are written as they are, so an EXPOSURE the source declared still holds.
  if (m.radiance_exposure && *m.radiance_exposure != 1.0)
    h += "EXPOSURE=" + format_shortest(*m.radiance_exposure) + "\n";
  if (const auto& c = m.chromaticities) {
    h += "PRIMARIES=";
    for (const auto& xy : {c->red, c->green, c->blue, c->white})
      h += " " + format_shortest(xy[0]) + " " + format_shortest(xy[1]);
    h += "\n";
  }
  if (m.layout) h += "PROBE_LAYOUT=" + one_line(*m.layout) + "\n";
  if (m.orientation_deg) h += "PROBE_ORIENTATION=" + format_shortest(*m.orientation_deg) + "\n";
  if (m.nits_per_unit) h += "PROBE_NITS_PER_UNIT=" + format_shortest(*m.nits_per_unit) + "\n";
  if (m.colorspace) h += "PROBE_COLORSPACE=" + one_line(*m.colorspace) + "\n";
  if (!m.lights_json.empty()) h += "PROBE_LIGHTS=" + one_line(m.lights_json) + "\n";
  for (const auto& [key, value] : m.extra) {
    const bool header_safe = key.find_first_of("= \t\r\n") == std::string::npos;
    if (is_carried_key(key) && header_safe) h += key + "=" + one_line(value) + "\n";
  }
  h += "FORMAT=32-bit_rle_rgbe\n\n";
  h += "-Y " + std::to_string(img.height()) + " +X " + std::to_string(img.width()) + "\n";
  return h;
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

void write_or_throw(std::FILE* f, const void* data, std::size_t n, const std::string& path) {
  if (n > 0 && std::fwrite(data, 1, n, f) != n)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

}  // namespace

void write_rgbe(const std::string& path, const Image& img) {
  if (img.width() <= 0 || img.height() <= 0)
    throw Error(kExitInternal, path, "cannot write an empty image as RGBE");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw IoError(kExitCantCreate, path, std::strerror(errno));
  const std::string header = make_header(img);
  write_or_throw(f.get(), header.data(), header.size(), path);
  std::vector<std::uint8_t> planes(4 * std::size_t(img.width()));
  std::vector<std::uint8_t> scanline;
  for (int y = 0; y < img.height(); ++y) {
    encode_row(img, y, planes, scanline);
    write_or_throw(f.get(), scanline.data(), scanline.size(), path);
  }
  const bool failed = std::ferror(f.get()) != 0;
  if (std::fclose(f.release()) != 0 || failed)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

}  // namespace probe
