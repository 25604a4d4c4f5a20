// Test helper (not installed): writes one EXR probe in every form OpenEXR 3.1 can give it, for
// the library run (tests/cli/library_run.sh): every compression, tiled, mip-mapped, multi-part,
// luminance/chroma (Y, RY, BY) and luminance-only (Y).
//   exr_variants IN.exr OUT_PREFIX
// writes OUT_PREFIX-<variant>.exr and prints each file's name. Attributes of IN (envmap,
// chromaticities, probe:*) are kept, so layouts and photometry read back the same.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfTiledOutputFile.h>
#include <Imath/half.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace {

struct Planes {
  int w = 0, h = 0;
  std::vector<float> rgb[3];
  Imf::Header attributes;  // IN's header, for its attributes
};

Planes read(const char* path) {
  Imf::InputFile in(path);
  Planes p;
  p.attributes = in.header();
  const Imath::Box2i dw = in.header().dataWindow();
  p.w = dw.max.x - dw.min.x + 1;
  p.h = dw.max.y - dw.min.y + 1;
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    p.rgb[c].assign(static_cast<std::size_t>(p.w) * p.h, 0.0f);
    fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, p.rgb[c].data(), dw, sizeof(float), sizeof(float) * p.w));
  }
  in.setFrameBuffer(fb);
  in.readPixels(dw.min.y, dw.max.y);
  return p;
}

// A header of IN's size and attributes, without its structure (channels, compression, tiles).
Imf::Header header_like(const Planes& p, Imf::Compression compression) {
  Imf::Header h(p.w, p.h);
  static const char* kStructural[] = {"channels", "compression", "dataWindow", "displayWindow", "lineOrder",
                                      "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth",
                                      "tiles", "type", "name", "chunkCount", "version"};
  for (auto it = p.attributes.begin(); it != p.attributes.end(); ++it) {
    const std::string n = it.name();
    if (std::find(std::begin(kStructural), std::end(kStructural), n) == std::end(kStructural))
      h.insert(n, it.attribute());
  }
  h.compression() = compression;
  return h;
}

// Why the clamp: half cannot hold more than 65504, and a DCC writing half clips there too (a
// clipped sun), rather than writing Inf, which the tools refuse (exit 65).
std::vector<Imath::half> to_half(const std::vector<float>& v) {
  std::vector<Imath::half> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = std::clamp(v[i], -65504.0f, 65504.0f);
  return out;
}

struct Buffers {
  std::vector<Imath::half> half[3];
  Imf::FrameBuffer fb;
};

void fill(const Planes& p, bool half, Buffers* b) {
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    if (half) {
      b->half[c] = to_half(p.rgb[c]);
      b->fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(b->half[c].data()), sizeof(Imath::half),
                                        sizeof(Imath::half) * p.w));
    } else {
      b->fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(p.rgb[c].data())),
                                        sizeof(float), sizeof(float) * p.w));
    }
  }
}

void add_rgb(Imf::Header* h, bool half) {
  for (const char* n : {"R", "G", "B"}) h->channels().insert(n, Imf::Channel(half ? Imf::HALF : Imf::FLOAT));
}

void scanline(const Planes& p, const std::string& path, Imf::Compression c, bool half) {
  Imf::Header h = header_like(p, c);
  add_rgb(&h, half);
  Buffers b;
  fill(p, half, &b);
  Imf::OutputFile out(path.c_str(), h);
  out.setFrameBuffer(b.fb);
  out.writePixels(p.h);
}

// Tiled, one level or mip-mapped; lower levels are box-filtered by 2 (their content does not
// matter to the tools, which read the top level).
void tiled(const Planes& p, const std::string& path, Imf::Compression c, Imf::LevelMode mode) {
  Imf::Header h = header_like(p, c);
  add_rgb(&h, true);
  h.setTileDescription(Imf::TileDescription(32, 32, mode, Imf::ROUND_DOWN));
  Imf::TiledOutputFile out(path.c_str(), h);
  Planes level = p;
  for (int l = 0; l < out.numLevels(); ++l) {
    Buffers b;
    fill(level, true, &b);
    // Slices are addressed from the level's data window origin (0, 0).
    out.setFrameBuffer(b.fb);
    out.writeTiles(0, out.numXTiles(l) - 1, 0, out.numYTiles(l) - 1, l);
    const int w2 = std::max(1, level.w / 2), h2 = std::max(1, level.h / 2);
    Planes next;
    next.w = w2;
    next.h = h2;
    for (int k = 0; k < 3; ++k) {
      next.rgb[k].assign(static_cast<std::size_t>(w2) * h2, 0.0f);
      for (int y = 0; y < h2; ++y)
        for (int x = 0; x < w2; ++x) {
          float s = 0.0f;
          int n = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const int xx = std::min(level.w - 1, 2 * x + dx), yy = std::min(level.h - 1, 2 * y + dy);
              s += level.rgb[k][static_cast<std::size_t>(yy) * level.w + xx];
              ++n;
            }
          next.rgb[k][static_cast<std::size_t>(y) * w2 + x] = s / n;
        }
    }
    level = std::move(next);
  }
}

// Two parts: a depth pass (Z only) first, as renderers write it, then the beauty (RGB).
void multipart(const Planes& p, const std::string& path) {
  Imf::Header depth = header_like(p, Imf::ZIP_COMPRESSION);
  depth.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  depth.setName("depth");
  depth.setType(Imf::SCANLINEIMAGE);
  Imf::Header beauty = header_like(p, Imf::PIZ_COMPRESSION);
  add_rgb(&beauty, true);
  beauty.setName("beauty");
  beauty.setType(Imf::SCANLINEIMAGE);
  const Imf::Header headers[2] = {depth, beauty};
  Imf::MultiPartOutputFile out(path.c_str(), headers, 2);
  std::vector<float> z(static_cast<std::size_t>(p.w) * p.h, 10.0f);
  Imf::FrameBuffer zfb;
  zfb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float), sizeof(float) * p.w));
  Imf::OutputPart zpart(out, 0);
  zpart.setFrameBuffer(zfb);
  zpart.writePixels(p.h);
  Buffers b;
  fill(p, true, &b);
  Imf::OutputPart rgb(out, 1);
  rgb.setFrameBuffer(b.fb);
  rgb.writePixels(p.h);
}

// Luminance/chroma (WRITE_YC: Y, RY, BY with chroma subsampled 2×2) or luminance only (WRITE_Y),
// through OpenEXR's own RGB → YCA conversion.
void luma(const Planes& p, const std::string& path, Imf::RgbaChannels channels, Imf::Compression c) {
  Imf::Header h = header_like(p, c);
  std::vector<Imf::Rgba> px(static_cast<std::size_t>(p.w) * p.h);
  for (std::size_t i = 0; i < px.size(); ++i) {
    auto clamp = [](float v) { return Imath::half(std::clamp(v, 0.0f, 65504.0f)); };
    px[i] = Imf::Rgba(clamp(p.rgb[0][i]), clamp(p.rgb[1][i]), clamp(p.rgb[2][i]), Imath::half(1.0f));
  }
  Imf::RgbaOutputFile out(path.c_str(), h, channels);
  out.setFrameBuffer(px.data(), 1, static_cast<std::size_t>(p.w));
  out.writePixels(p.h);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: exr_variants IN.exr OUT_PREFIX\n");
    return 64;
  }
  try {
    const Planes p = read(argv[1]);
    const std::string pre = argv[2];
    auto done = [](const std::string& f) { std::printf("%s\n", f.c_str()); };
    const std::pair<const char*, Imf::Compression> kAll[] = {
        {"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
        {"zip", Imf::ZIP_COMPRESSION},  {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
        {"b44", Imf::B44_COMPRESSION},  {"b44a", Imf::B44A_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION},
        {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto& [name, c] : kAll) {
      scanline(p, pre + "-" + name + ".exr", c, true);
      done(pre + "-" + name + ".exr");
    }
    // Float, where the compression treats it differently: pxr24 rounds it, b44 stores it raw.
    scanline(p, pre + "-pxr24-float.exr", Imf::PXR24_COMPRESSION, false);
    done(pre + "-pxr24-float.exr");
    scanline(p, pre + "-b44-float.exr", Imf::B44_COMPRESSION, false);
    done(pre + "-b44-float.exr");
    tiled(p, pre + "-tiled-dwab.exr", Imf::DWAB_COMPRESSION, Imf::ONE_LEVEL);
    done(pre + "-tiled-dwab.exr");
    tiled(p, pre + "-mip-zip.exr", Imf::ZIP_COMPRESSION, Imf::MIPMAP_LEVELS);
    done(pre + "-mip-zip.exr");
    tiled(p, pre + "-mip-b44a.exr", Imf::B44A_COMPRESSION, Imf::MIPMAP_LEVELS);
    done(pre + "-mip-b44a.exr");
    multipart(p, pre + "-multipart.exr");
    done(pre + "-multipart.exr");
    luma(p, pre + "-yc-dwab.exr", Imf::WRITE_YC, Imf::DWAB_COMPRESSION);
    done(pre + "-yc-dwab.exr");
    luma(p, pre + "-yc-piz.exr", Imf::WRITE_YC, Imf::PIZ_COMPRESSION);
    done(pre + "-yc-piz.exr");
    luma(p, pre + "-y-zip.exr", Imf::WRITE_Y, Imf::ZIP_COMPRESSION);
    done(pre + "-y-zip.exr");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exr_variants: %s: %s\n", argv[1], e.what());
    return 65;
  }
  return 0;
}
