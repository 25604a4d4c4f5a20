// The Radiance RGBE writers (rgbe.h): header, then one scanline a row, run-length encoded as
// Radiance's fwritecolrs does; whole (rows encoded on every core), or patched (the source's
// scanlines copied, only the changed rows encoded).
#include "io/rgbe_internal.h"

#include "probe/core/error.h"
#include "probe/core/number_format.h"
#include "probe/io/rgbe.h"
#include "probe/version.h"

#include "core/parallel.h"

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
using File = std::unique_ptr<std::FILE, FileCloser>;

File create(const std::string& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) throw IoError(kExitCantCreate, path, std::strerror(errno));
  return f;
}

void write_or_throw(std::FILE* f, const void* data, std::size_t n, const std::string& path) {
  if (n > 0 && std::fwrite(data, 1, n, f) != n)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

void close_or_throw(File f, const std::string& path) {
  const bool failed = std::ferror(f.get()) != 0;
  if (std::fclose(f.release()) != 0 || failed)
    throw IoError(kExitIo, path, std::string("write failed: ") + std::strerror(errno));
}

void check_size(const Image& img, const std::string& path) {
  if (img.width() <= 0 || img.height() <= 0)
    throw Error(kExitInternal, path, "cannot write an empty image as RGBE");
}

}  // namespace

void write_rgbe(const std::string& path, const Image& img) {
  check_size(img, path);
  File f = create(path);
  const std::string header = make_header(img);
  write_or_throw(f.get(), header.data(), header.size(), path);
  const int w = img.width(), h = img.height();
  // Why rounds: each round's rows are encoded on every core (the encoding, not the writing, is
  // most of the time: probe-convert of a 16k map to .hdr took 0.69× the wall time of the one-thread
  // writer), then written in order; ~2^20 pixels a round (~4 MB of scanlines) keeps the buffers
  // small whatever the size. Tasks of ~2^16 pixels hand the rows out evenly.
  constexpr std::size_t kRoundPixels = std::size_t{1} << 20;
  constexpr std::size_t kTaskPixels = std::size_t{1} << 16;
  const int round = static_cast<int>(std::clamp<std::size_t>(kRoundPixels / w, 1, h));
  const int task = static_cast<int>(std::max<std::size_t>(1, kTaskPixels / w));
  const bool small = img.pixel_count() < kRoundPixels / 4;  // a thread costs more than it saves
  const int threads = small ? 1 : rgbe_threads();
  std::vector<std::vector<std::uint8_t>> scanlines(static_cast<std::size_t>(round));
  for (int y0 = 0; y0 < h; y0 += round) {
    const int n = std::min(round, h - y0);
    parallel_for(n, task, threads, [&](int begin, int end) {
      std::vector<std::uint8_t> planes(4 * std::size_t(w));
      for (int i = begin; i < end; ++i) encode_row(img, y0 + i, planes, scanlines[i]);
    });
    for (int i = 0; i < n; ++i) write_or_throw(f.get(), scanlines[i].data(), scanlines[i].size(), path);
  }
  close_or_throw(std::move(f), path);
}

bool write_rgbe_patched(const std::string& path, const std::string& source, const Image& img,
                        const std::vector<int>& changed_rows, std::string* why_not) {
  auto refuse = [&](const std::string& why) {
    if (why_not) *why_not = why;
    return false;
  };
  check_size(img, path);
  const int w = img.width(), h = img.height();
  // Why give up rather than throw on the source: it was read whole before (open_rgbe), so one
  // that no longer reads the same has changed since; the caller then writes the whole image.
  std::unique_ptr<FileDescriptor> fd;
  std::unique_ptr<ChunkReader> in;
  try {
    fd = std::make_unique<FileDescriptor>(open_for_reading(source));
    in = std::make_unique<ChunkReader>(fd->get(), source);
    ImageMeta meta;
    const Resolution res = read_header(*in, meta, source);
    if (res.bottom_up) return refuse("the input's scanlines are stored bottom-up (+Y)");
    if (res.width != w || res.height != h) return refuse("the input's size differs from the image's");
  } catch (const Error& e) {
    return refuse(std::string("the input no longer reads: ") + e.what());
  }
  std::vector<char> changed(static_cast<std::size_t>(h), 0);
  for (int y : changed_rows)
    if (y >= 0 && y < h) changed[y] = 1;

  File f = create(path);
  auto give_up = [&](int y, const std::string& problem) {
    f.reset();
    std::remove(path.c_str());  // having written nothing
    return refuse("the input's row " + std::to_string(y) + " no longer reads: " + problem);
  };
  const std::string header = make_header(img);
  write_or_throw(f.get(), header.data(), header.size(), path);
  // Why spans: the unchanged scanlines go out as they lie in the reader's window, ~8 MiB a
  // write, found by walking their run-length records (not decoding them).
  std::size_t pending = 0;  // bytes at in->data(): whole unchanged scanlines, not yet written
  auto flush = [&] {
    write_or_throw(f.get(), in->data(), pending, path);
    in->consume(pending);
    pending = 0;
  };
  const std::size_t sane = 8 * std::size_t(w) + 16;  // enough for any sane scanline
  std::vector<std::uint8_t> planes(4 * std::size_t(w) + kSlack), scanline;
  for (int y = 0; y < h; ++y) {
    if (in->avail() - pending < sane && !in->at_eof()) {
      flush();
      in->fill(sane);
    }
    ScanOutcome o;
    for (;;) {
      o = scanline_extent(in->data() + pending, in->avail() - pending, w, planes.data());
      if (o.status == ScanStatus::kOk) break;
      if (o.status == ScanStatus::kBad) return give_up(y, o.problem);
      if (in->at_eof()) return give_up(y, "the file ends inside it");
      flush();
      in->fill(std::max(2 * in->avail(), sane));
    }
    if (!changed[y]) {
      pending += o.used;
      continue;
    }
    flush();
    in->consume(o.used);
    encode_row(img, y, planes, scanline);
    write_or_throw(f.get(), scanline.data(), scanline.size(), path);
  }
  flush();
  close_or_throw(std::move(f), path);
  return true;
}

}  // namespace probe
