#include "probe/io/exr_io.h"

#include "probe/core/error.h"
#include "io/exr_core_reader.h"
#include "io/exr_core_writer.h"
#include "io/exr_strip.h"
#include "core/parallel.h"

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfCompressionAttribute.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfDoubleAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfRgbaYca.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <ImfVersion.h>
#include <Imath/half.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <mutex>
#include <cmath>
#include <cstring>
#include <sstream>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace probe {
namespace {

const char* compression_name(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION: return "none";
    case Imf::RLE_COMPRESSION: return "rle";
    case Imf::ZIPS_COMPRESSION: return "zips";
    case Imf::ZIP_COMPRESSION: return "zip";
    case Imf::PIZ_COMPRESSION: return "piz";
    case Imf::PXR24_COMPRESSION: return "pxr24";
    case Imf::B44_COMPRESSION: return "b44";
    case Imf::B44A_COMPRESSION: return "b44a";
    case Imf::DWAA_COMPRESSION: return "dwaa";
    case Imf::DWAB_COMPRESSION: return "dwab";
    default: return "unknown";
  }
}

Imf::Compression parse_compression(const std::string& name) {
  static const std::pair<const char*, Imf::Compression> kNames[] = {
      {"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION},
      {"zips", Imf::ZIPS_COMPRESSION}, {"zip", Imf::ZIP_COMPRESSION},
      {"piz", Imf::PIZ_COMPRESSION}, {"pxr24", Imf::PXR24_COMPRESSION},
      {"b44", Imf::B44_COMPRESSION}, {"b44a", Imf::B44A_COMPRESSION},
      {"dwaa", Imf::DWAA_COMPRESSION}, {"dwab", Imf::DWAB_COMPRESSION}};
  for (const auto& [n, c] : kNames)
    if (name == n) return c;
  throw UsageError("unknown EXR compression '" + name +
                   "' (none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab)");
}

// Rows per compressed block, so strips can hold whole blocks (the scanlines per
// chunk of each compression in the OpenEXR file-layout documentation).
int lines_per_block(Imf::Compression c) {
  switch (c) {
    case Imf::ZIP_COMPRESSION: case Imf::PXR24_COMPRESSION: return 16;
    case Imf::PIZ_COMPRESSION: case Imf::B44_COMPRESSION: case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION: return 32;
    case Imf::DWAB_COMPRESSION: return 256;
    default: return 1;
  }
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Copies the attributes our tools understand into meta.
void read_attributes(const Imf::Header& h, ImageMeta* meta) {
  if (const auto* a = h.findTypedAttribute<Imf::EnvmapAttribute>("envmap"))
    meta->layout = a->value() == Imf::ENVMAP_CUBE ? "cube" : "latlong";
  if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("probe:layout"))
    meta->layout = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::FloatAttribute>("probe:orientation"))
    meta->orientation_deg = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::FloatAttribute>("probe:nitsPerUnit"))
    meta->nits_per_unit = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("probe:colorspace"))
    meta->colorspace = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("probe:lights"))
    meta->lights_json = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::FloatAttribute>("whiteLuminance"))
    meta->white_luminance = a->value();
  if (const auto* a = h.findTypedAttribute<Imf::ChromaticitiesAttribute>("chromaticities")) {
    const Imf::Chromaticities& c = a->value();
    Chromaticities ch;
    ch.red = {c.red.x, c.red.y};
    ch.green = {c.green.x, c.green.y};
    ch.blue = {c.blue.x, c.blue.y};
    ch.white = {c.white.x, c.white.y};
    meta->chromaticities = ch;
  }
  if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("capDate"))
    meta->extra["capDate"] = a->value();
  for (const char* name : {"utcOffset", "latitude", "longitude", "altitude"})
    if (const auto* a = h.findTypedAttribute<Imf::FloatAttribute>(name))
      meta->extra[name] = format_number(a->value());
  meta->compression = compression_name(h.compression());
}

class ExrSource final : public RowSource {
 public:
  ExrSource(const std::string& path, int part) : path_(path) {
    file_ = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
    part_ = choose_part(part);
    input_ = std::make_unique<Imf::InputPart>(*file_, part_);
    const Imf::Header& h = input_->header();
    const std::string type = h.hasType() ? h.type() : Imf::SCANLINEIMAGE;
    if (type != Imf::SCANLINEIMAGE && type != Imf::TILEDIMAGE)
      throw DataError(path_, "EXR part " + std::to_string(part_) + " is " + type +
                                 ", not a flat image");
    dw_ = h.dataWindow();
    width_ = dw_.max.x - dw_.min.x + 1;
    height_ = dw_.max.y - dw_.min.y + 1;
    if (width_ <= 0 || height_ <= 0)
      throw DataError(path_, "empty EXR data window");
    // Why: the limits of the RGBE and PFM readers. A 1 KB file whose data window claimed 117
    // million columns made every caller allocate 1.4 GB a row before any data was read.
    constexpr int kMaxDimension = 1 << 20;
    if (width_ > kMaxDimension || height_ > kMaxDimension ||
        std::int64_t{width_} * height_ > (std::int64_t{1} << 31))
      throw DataError(path_, "EXR data window of " + std::to_string(width_) + " x " + std::to_string(height_) +
                                 " pixels is too large (at most 1048576 a side and 2^31 pixels)");
    pick_channels(h);
    read_attributes(h, &meta_);
    meta_.format = "openexr";
    const Imath::Box2i disp = h.displayWindow();
    if (disp != dw_)
      meta_.extra["exr:dataWindowDiffers"] = "1";
    strip_ = exr_strip_rows(lines_per_block(h.compression()), width_);
  }

  int preferred_strip() const override { return strip_; }

  void read_rows(int n, float* r, float* g, float* b) override {
    const int y0 = dw_.min.y + next_row_;
    if (yc_) {
      read_luma_chroma(y0, n, r, g, b);
      next_row_ += n;
      return;
    }
    Imf::FrameBuffer fb;
    const Imath::V2i origin(dw_.min.x, y0);
    float* planes[3] = {r, g, b};
    for (int c = 0; c < channel_count_; ++c)
      fb.insert(channels_[c], Imf::Slice::Make(Imf::FLOAT, planes[c], origin, width_, n,
                                               sizeof(float), sizeof(float) * width_));
    input_->setFrameBuffer(fb);
    try {
      input_->readPixels(y0, y0 + n - 1);
    } catch (const std::exception& e) {
      throw DataError(path_, "corrupt or truncated EXR data in rows " +
                                 std::to_string(next_row_) + "-" +
                                 std::to_string(next_row_ + n - 1) + ": " + e.what());
    }
    if (full_chroma_) {
      // Why: OpenEXR's YCA to RGB (ImfRgbaYca.cpp YCAtoRGBA): R = (RY + 1) Y, B = (BY + 1) Y,
      // G = (Y − R yw.x − B yw.z) / yw.y, with yw the file's RGB-to-Y weights.
      const std::size_t count = static_cast<std::size_t>(width_) * n;
      for (std::size_t i = 0; i < count; ++i) {
        const float y = r[i], red = (g[i] + 1.0f) * y, blue = (b[i] + 1.0f) * y;
        r[i] = red;
        g[i] = (y - red * yw_.x - blue * yw_.z) / yw_.y;
        b[i] = blue;
      }
    }
    if (channel_count_ == 1) {
      std::memcpy(g, r, sizeof(float) * width_ * n);
      std::memcpy(b, r, sizeof(float) * width_ * n);
    }
    next_row_ += n;
  }

 private:
  // Why OpenEXR's RgbaInputFile: it rebuilds the subsampled chroma with its own filter and
  // converts Y, RY, BY to R, G, B with the file's chromaticities, as the writer meant
  // (ImfRgbaYca.h); its samples are half, which is what RgbaOutputFile writes.
  void read_luma_chroma(int y0, int n, float* r, float* g, float* b) {
    const std::size_t w = static_cast<std::size_t>(width_);
    yc_buffer_.resize(w * static_cast<std::size_t>(n));
    Imf::Rgba* base = yc_buffer_.data() - dw_.min.x - static_cast<std::ptrdiff_t>(y0) * width_;
    try {
      yc_->setFrameBuffer(base, 1, w);
      yc_->readPixels(y0, y0 + n - 1);
    } catch (const std::exception& e) {
      throw DataError(path_, "corrupt or truncated EXR data in rows " + std::to_string(next_row_) + "-" +
                                 std::to_string(next_row_ + n - 1) + ": " + e.what());
    }
    for (std::size_t i = 0; i < yc_buffer_.size(); ++i) {
      r[i] = yc_buffer_[i].r;
      g[i] = yc_buffer_[i].g;
      b[i] = yc_buffer_[i].b;
    }
  }

  static bool has_rgb(const Imf::ChannelList& ch) {
    return ch.findChannel("R") && ch.findChannel("G") && ch.findChannel("B");
  }

  int choose_part(int requested) const {
    const int parts = file_->parts();
    if (requested >= 0) {
      if (requested >= parts)
        throw UsageError("--subimage " + std::to_string(requested) + " is out of range: the file has " +
                             std::to_string(parts) + " part(s)",
                         path_);
      return requested;
    }
    for (int p = 0; p < parts; ++p) {
      const Imf::ChannelList& ch = file_->header(p).channels();
      if (has_rgb(ch) || ch.findChannel("Y")) return p;
    }
    throw DataError(path_, "no part has R, G, B or Y channels");
  }

  void pick_channels(const Imf::Header& h) {
    const Imf::ChannelList& ch = h.channels();
    int count = 0;
    for (auto it = ch.begin(); it != ch.end(); ++it) ++count;
    if (has_rgb(ch)) {
      channels_[0] = "R";
      channels_[1] = "G";
      channels_[2] = "B";
      channel_count_ = 3;
      meta_.source_channels = ch.findChannel("A") ? 4 : 3;
      meta_.alpha_ignored = ch.findChannel("A") != nullptr;
    } else if (ch.findChannel("Y")) {
      if (ch.findChannel("RY") || ch.findChannel("BY")) {
        if (!ch.findChannel("RY") || !ch.findChannel("BY"))
          throw DataError(path_, "luminance/chroma EXR with only one of RY, BY");
        const Imf::Channel* ry = ch.findChannel("RY");
        if (ry->xSampling == 1 && ry->ySampling == 1 && ch.findChannel("BY")->xSampling == 1 &&
            ch.findChannel("BY")->ySampling == 1) {
          // Full-resolution chroma: read as three planes and converted in read_rows.
          channels_[0] = "Y";
          channels_[1] = "RY";
          channels_[2] = "BY";
          channel_count_ = 3;
          full_chroma_ = true;
          const auto* c = h.findTypedAttribute<Imf::ChromaticitiesAttribute>("chromaticities");
          yw_ = Imf::RgbaYca::computeYw(c ? c->value() : Imf::Chromaticities());
          meta_.source_channels = ch.findChannel("A") ? 4 : 3;
          meta_.alpha_ignored = ch.findChannel("A") != nullptr;
          meta_.pixel_type = ch.findChannel("Y")->type == Imf::HALF ? "half" : "float";
          if (count > meta_.source_channels)
            meta_.extra["exr:otherChannels"] = std::to_string(count - meta_.source_channels);
          return;
        }
        // Subsampled chroma: RgbaInputFile rebuilds it, for the first part only (OpenEXR 3.1
        // has no part argument for it).
        if (part_ != 0)
          throw DataError(path_, "luminance/chroma (Y, RY, BY) part " + std::to_string(part_) +
                                     ": only a first part is read as luminance/chroma");
        yc_ = std::make_unique<Imf::RgbaInputFile>(path_.c_str());
        meta_.source_channels = ch.findChannel("A") ? 4 : 3;
        meta_.alpha_ignored = ch.findChannel("A") != nullptr;
        meta_.pixel_type = "half";
        if (count > meta_.source_channels)
          meta_.extra["exr:otherChannels"] = std::to_string(count - meta_.source_channels);
        return;
      }
      channels_[0] = "Y";
      channel_count_ = 1;
      meta_.source_channels = 1;
    } else {
      throw DataError(path_, "part " + std::to_string(part_) + " has no R, G, B or Y channels");
    }
    for (int c = 0; c < channel_count_; ++c) {
      const Imf::Channel* sub = ch.findChannel(channels_[c].c_str());
      if (sub->xSampling != 1 || sub->ySampling != 1)
        throw DataError(path_, "channel " + channels_[c] + " is subsampled (x " + std::to_string(sub->xSampling) +
                                   ", y " + std::to_string(sub->ySampling) + "): not supported");
    }
    const Imf::Channel* first = ch.findChannel(channels_[0].c_str());
    meta_.pixel_type = first->type == Imf::HALF ? "half" : first->type == Imf::FLOAT ? "float" : "uint";
    if (count > meta_.source_channels)
      meta_.extra["exr:otherChannels"] = std::to_string(count - meta_.source_channels);
  }

  std::string path_;
  std::unique_ptr<Imf::MultiPartInputFile> file_;
  std::unique_ptr<Imf::InputPart> input_;
  std::unique_ptr<Imf::RgbaInputFile> yc_;  // luminance/chroma files with subsampled chroma
  bool full_chroma_ = false;                 // luminance/chroma at full resolution
  Imath::V3f yw_;                            // its RGB-to-Y weights
  std::vector<Imf::Rgba> yc_buffer_;
  int part_ = 0;
  Imath::Box2i dw_;
  std::string channels_[3];
  int channel_count_ = 0;
  int strip_ = 64;
};

// Largest finite magnitude in the image, to decide whether half can hold it. Why threads and
// SSE2: this pass reads the whole image before any writing starts; at 16k it is 1.6 GB.
float max_abs(const Image& img) {
  std::mutex mutex;
  float m = 0.0f;
  const std::size_t w = static_cast<std::size_t>(img.width());
  parallel_row_strips(img.height(), std::max(1, Imf::globalThreadCount()), [&](int y0, int y1) {
    float local = 0.0f;
    for (int c = 0; c < 3; ++c) {
      const float* p = img.plane(c) + static_cast<std::size_t>(y0) * w;
      const std::size_t n = static_cast<std::size_t>(y1 - y0) * w;
      std::size_t i = 0;
#ifdef __SSE2__
      const __m128 magnitude = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
      const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity());
      __m128 v = _mm_setzero_ps();
      for (; i + 4 <= n; i += 4) {
        const __m128 a = _mm_and_ps(_mm_loadu_ps(p + i), magnitude);
        v = _mm_max_ps(v, _mm_and_ps(a, _mm_cmplt_ps(a, inf)));  // NaN, Inf → 0
      }
      float lanes[4];
      _mm_storeu_ps(lanes, v);
      for (float l : lanes) local = std::max(local, l);
#endif
      for (; i < n; ++i)
        if (std::isfinite(p[i])) local = std::max(local, std::fabs(p[i]));
    }
    std::lock_guard<std::mutex> lock(mutex);
    m = std::max(m, local);
  });
  return m;
}

void add_attributes(const ImageMeta& meta, Imf::Header* h) {
  if (meta.layout) {
    h->insert("probe:layout", Imf::StringAttribute(*meta.layout));
    if (*meta.layout == "latlong") Imf::addEnvmap(*h, Imf::ENVMAP_LATLONG);
    if (*meta.layout == "cube-strip") Imf::addEnvmap(*h, Imf::ENVMAP_CUBE);
  }
  if (meta.orientation_deg)
    h->insert("probe:orientation", Imf::FloatAttribute(static_cast<float>(*meta.orientation_deg)));
  if (meta.nits_per_unit)
    h->insert("probe:nitsPerUnit", Imf::FloatAttribute(static_cast<float>(*meta.nits_per_unit)));
  if (meta.colorspace) h->insert("probe:colorspace", Imf::StringAttribute(*meta.colorspace));
  if (!meta.lights_json.empty()) h->insert("probe:lights", Imf::StringAttribute(meta.lights_json));
  if (meta.chromaticities) {
    const Chromaticities& c = *meta.chromaticities;
    Imf::addChromaticities(
        *h, Imf::Chromaticities(Imath::V2f(c.red[0], c.red[1]), Imath::V2f(c.green[0], c.green[1]),
                                Imath::V2f(c.blue[0], c.blue[1]), Imath::V2f(c.white[0], c.white[1])));
  }
  for (const auto& [name, value] : meta.extra) {
    if (name == "capDate") {
      h->insert(name, Imf::StringAttribute(value));
    } else if (name == "utcOffset" || name == "latitude" || name == "longitude" || name == "altitude") {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (end != value.c_str()) h->insert(name, Imf::FloatAttribute(static_cast<float>(v)));
    }
  }
}

}  // namespace

bool exr_compression_exact(const std::string& compression, const std::string& pixel_type) {
  if (compression == "none" || compression == "rle" || compression == "zips" || compression == "zip" ||
      compression == "piz")
    return true;
  if (compression == "pxr24") return pixel_type == "half";
  if (compression == "b44" || compression == "b44a") return pixel_type == "float";
  return false;
}

std::string exr_rewrite_compression(const ImageMeta& meta) {
  if (meta.format == "openexr" && exr_compression_exact(meta.compression, meta.pixel_type))
    return meta.compression;
  return "zip";
}

bool looks_like_exr(const unsigned char* head, std::size_t n) {
  return n >= 4 && head[0] == 0x76 && head[1] == 0x2f && head[2] == 0x31 && head[3] == 0x01;
}

void set_exr_threads(int threads) {
  Imf::setGlobalThreadCount(worker_count(threads));
}

std::unique_ptr<RowSource> open_exr(const std::string& path, int part) {
  try {
    auto src = std::make_unique<ExrSource>(path, part);
    // Why: ZIP / ZIPS scanline files decode ~2.5x faster through the core API and libdeflate;
    // ExrCoreReader::open gives nullptr when it does not apply or PROBE_EXR_CORE=0.
    if (auto core = ExrCoreReader::open(path, part, src->meta())) return core;
    return src;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw DataError(path, std::string("not a readable EXR file: ") + e.what());
  }
}

std::vector<std::string> write_exr(const std::string& path, const Image& img,
                                   const WriteOptions& opt) {
  std::vector<std::string> notes;
  Imf::Compression compression = parse_compression(opt.compression);
  std::string compression_used = opt.compression;
  bool half = opt.half;
  const bool dwa = compression == Imf::DWAA_COMPRESSION || compression == Imf::DWAB_COMPRESSION;
  if ((half || dwa) && max_abs(img) > 65504.0f) {
    if (half) notes.push_back("values exceed the half-float range (65504): wrote float instead of half");
    half = false;
    // Why: DWA's DCT keeps R, G, B as half even in float channels (measured: probe-sky's sun
    // in a float DWAB file read back as Inf, or clipped near 65504), so it would not survive.
    if (dwa) {
      notes.push_back("values exceed the half-float range (65504) that " + opt.compression +
                      " keeps R, G, B in: wrote zip instead");
      compression = Imf::ZIP_COMPRESSION;
      compression_used = "zip";
    }
  }
  // Why: ZIP / ZIPS (the default) take ~2x less CPU through the core API and libdeflate, on
  // all threads, for files within a few % of OpenEXR's (exr_core_writer.cpp: half 4 % smaller,
  // float 3 % larger); write_exr_core gives false when it does not apply or PROBE_EXR_CORE=0.
  if (write_exr_core(path, img, half, compression_used)) return notes;
  Imf::Header h(img.width(), img.height());
  h.compression() = compression;
  add_attributes(img.meta, &h);
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  static const char* kNames[3] = {"R", "G", "B"};
  for (const char* n : kNames) h.channels().insert(n, Imf::Channel(type));
  try {
    Imf::OutputFile out(path.c_str(), h);
    const int w = img.width();
    const int strip = std::max(64, 8 * lines_per_block(compression));
    std::vector<Imath::half> buf(half ? static_cast<std::size_t>(w) * strip * 3 : 0);
    for (int y0 = 0; y0 < img.height(); y0 += strip) {
      const int n = std::min(strip, img.height() - y0);
      Imf::FrameBuffer fb;
      const Imath::V2i origin(0, y0);
      for (int c = 0; c < 3; ++c) {
        const float* src = img.plane(c) + static_cast<std::size_t>(y0) * w;
        if (half) {
          Imath::half* dst = buf.data() + static_cast<std::size_t>(c) * w * strip;
          for (std::size_t i = 0; i < static_cast<std::size_t>(w) * n; ++i) dst[i] = src[i];
          fb.insert(kNames[c], Imf::Slice::Make(Imf::HALF, dst, origin, w, n, sizeof(Imath::half),
                                                sizeof(Imath::half) * w));
        } else {
          fb.insert(kNames[c], Imf::Slice::Make(Imf::FLOAT, src, origin, w, n, sizeof(float),
                                                sizeof(float) * w));
        }
      }
      out.setFrameBuffer(fb);
      out.writePixels(n);
    }
  } catch (const Iex::ErrnoExc& e) {
    throw IoError(kExitCantCreate, path, e.what());
  } catch (const std::exception& e) {
    throw IoError(kExitIo, path, e.what());
  }
  return notes;
}

}  // namespace probe
