// write_exr_patched (exr_io.h): OpenEXR's core API copies unchanged chunks compressed and
// re-encodes the few a tool changed.
#include "probe/core/error.h"
#include "probe/io/exr_io.h"

#include <Imath/half.h>
#include <openexr.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

namespace probe {
namespace {

void ignore_core_error(exr_const_context_t, exr_result_t, const char*) {}

// The names parse_compression (exr_io.cpp) and ImageMeta::compression use.
const char* compression_name(exr_compression_t c) {
  switch (c) {
    case EXR_COMPRESSION_NONE: return "none";
    case EXR_COMPRESSION_RLE: return "rle";
    case EXR_COMPRESSION_ZIPS: return "zips";
    case EXR_COMPRESSION_ZIP: return "zip";
    case EXR_COMPRESSION_PIZ: return "piz";
    case EXR_COMPRESSION_PXR24: return "pxr24";
    case EXR_COMPRESSION_B44: return "b44";
    case EXR_COMPRESSION_B44A: return "b44a";
    case EXR_COMPRESSION_DWAA: return "dwaa";
    case EXR_COMPRESSION_DWAB: return "dwab";
    default: return "unknown";
  }
}

struct Context {
  exr_context_t ctx = nullptr;
  ~Context() {
    if (ctx) exr_finish(&ctx);
  }
};

struct ChannelBuffer {
  std::string name;
  int bytes = 4;
  exr_pixel_type_t type = EXR_PIXEL_FLOAT;
  std::vector<std::uint8_t> data;  // lines × width × bytes
};

// Writes img's R, G, B rows [y0, y0 + lines) (image rows, 0 = top) into the channel buffers.
bool patch_rgb(const Image& img, int row0, int lines, std::vector<ChannelBuffer>& buffers) {
  const int w = img.width();
  for (auto& b : buffers) {
    const int plane = b.name == "R" ? 0 : b.name == "G" ? 1 : b.name == "B" ? 2 : -1;
    if (plane < 0) continue;
    for (int l = 0; l < lines; ++l) {
      const float* src = img.plane(plane) + static_cast<std::size_t>(row0 + l) * w;
      std::uint8_t* dst = b.data.data() + static_cast<std::size_t>(l) * w * b.bytes;
      if (b.type == EXR_PIXEL_FLOAT) {
        std::memcpy(dst, src, static_cast<std::size_t>(w) * sizeof(float));
        continue;
      }
      for (int i = 0; i < w; ++i) {
        if (!(std::fabs(src[i]) <= 65504.0f) && std::isfinite(src[i])) return false;
        const Imath::half h(src[i]);
        const std::uint16_t bits = h.bits();
        std::memcpy(dst + 2 * i, &bits, 2);
      }
    }
  }
  return true;
}

}  // namespace

bool write_exr_patched(const std::string& path, const std::string& source, const Image& img,
                       const std::vector<int>& changed_rows, std::string* why_not) {
  auto refuse = [&](const std::string& why) {
    if (why_not) *why_not = why;
    return false;
  };
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = ignore_core_error;
  Context in;
  if (exr_start_read(&in.ctx, source.c_str(), &init) != EXR_ERR_SUCCESS)
    return refuse("OpenEXR's core library cannot read the input's header");
  int parts = 0;
  exr_storage_t storage;
  exr_compression_t compression;
  exr_attr_box2i_t dw;
  const exr_attr_chlist_t* list = nullptr;
  int lines_per_chunk = 0;
  if (exr_get_count(in.ctx, &parts) != EXR_ERR_SUCCESS || parts < 1)
    return refuse("OpenEXR's core library cannot read the input's header");
  if (parts != 1) return refuse("the input has " + std::to_string(parts) + " parts");
  if (exr_get_storage(in.ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
    return refuse("the input is tiled, not scanline");
  if (exr_get_data_window(in.ctx, 0, &dw) != EXR_ERR_SUCCESS ||
      exr_get_compression(in.ctx, 0, &compression) != EXR_ERR_SUCCESS ||
      exr_get_channels(in.ctx, 0, &list) != EXR_ERR_SUCCESS || !list ||
      exr_get_scanlines_per_chunk(in.ctx, 0, &lines_per_chunk) != EXR_ERR_SUCCESS || lines_per_chunk <= 0)
    return refuse("OpenEXR's core library cannot read the input's header");
  const int width = dw.max.x - dw.min.x + 1, height = dw.max.y - dw.min.y + 1;
  if (width != img.width() || height != img.height()) return refuse("the input's size differs from the image's");
  int rgb = 0;
  for (int c = 0; c < list->num_channels; ++c) {
    const std::string name(list->entries[c].name.str, static_cast<std::size_t>(list->entries[c].name.length));
    rgb += name == "R" || name == "G" || name == "B";
  }
  if (rgb != 3) return refuse("the input has no R, G, B channels (luminance Y, or Y, RY, BY)");
  for (int c = 0; c < list->num_channels; ++c) {
    const auto& e = list->entries[c];
    if (e.x_sampling != 1 || e.y_sampling != 1) return refuse("the input has subsampled channels");
    const std::string name(e.name.str, static_cast<std::size_t>(e.name.length));
    if (name == "R" || name == "G" || name == "B") {
      if (e.pixel_type != EXR_PIXEL_HALF && e.pixel_type != EXR_PIXEL_FLOAT)
        return refuse("the input's " + name + " channel is not half or float");
      // Why: a lossy codec re-encoding a decoded chunk changes pixels the tool did not touch
      // (a second generation of loss) and rounds the new ones, so the file would no longer hold
      // the values the tool computed (a cut's energy balance among them).
      const char* cname = compression_name(compression);
      if (!exr_compression_exact(cname, e.pixel_type == EXR_PIXEL_HALF ? "half" : "float"))
        return refuse(std::string("the input's ") + cname + " compression is lossy for its " +
                      (e.pixel_type == EXR_PIXEL_HALF ? "half" : "float") +
                      " channels: re-encoding chunks would change pixels");
      // Why: with OpenEXR 3.1's core library, a b44 chunk with float channels decoded and
      // re-encoded read back with other samples (measured: exr_patch_test), so its b44 codec is
      // not trusted here.
      if (compression == EXR_COMPRESSION_B44 || compression == EXR_COMPRESSION_B44A)
        return refuse(std::string("the input's ") + cname + " chunks are not re-encoded by OpenEXR's core library");
    }
  }
  std::set<int> chunks;  // chunk indices to re-encode
  for (int y : changed_rows)
    if (y >= 0 && y < height) chunks.insert(y / lines_per_chunk);

  Context out;
  exr_context_initializer_t winit = EXR_DEFAULT_CONTEXT_INITIALIZER;
  winit.error_handler_fn = ignore_core_error;
  auto fail = [&](const char* what) -> bool { throw IoError(kExitIo, path, std::string("writing EXR: ") + what); };
  if (exr_start_write(&out.ctx, path.c_str(), EXR_WRITE_FILE_DIRECTLY, &winit) != EXR_ERR_SUCCESS)
    throw IoError(kExitCantCreate, path, "cannot create the EXR file");
  int part = 0;
  if (exr_add_part(out.ctx, "", EXR_STORAGE_SCANLINE, &part) != EXR_ERR_SUCCESS) return fail("part");
  // Ours first: exr_copy_unset_attributes copies only what is not set yet.
  const ImageMeta& m = img.meta;
  if (m.layout && exr_attr_set_string(out.ctx, part, "probe:layout", m.layout->c_str()) != EXR_ERR_SUCCESS)
    return fail("probe:layout");
  if (m.orientation_deg &&
      exr_attr_set_float(out.ctx, part, "probe:orientation", static_cast<float>(*m.orientation_deg)) != EXR_ERR_SUCCESS)
    return fail("probe:orientation");
  if (m.nits_per_unit &&
      exr_attr_set_float(out.ctx, part, "probe:nitsPerUnit", static_cast<float>(*m.nits_per_unit)) != EXR_ERR_SUCCESS)
    return fail("probe:nitsPerUnit");
  if (!m.lights_json.empty() &&
      exr_attr_set_string(out.ctx, part, "probe:lights", m.lights_json.c_str()) != EXR_ERR_SUCCESS)
    return fail("probe:lights");
  if (exr_copy_unset_attributes(out.ctx, part, in.ctx, 0) != EXR_ERR_SUCCESS) return fail("attributes");
  if (exr_write_header(out.ctx) != EXR_ERR_SUCCESS) return fail("header");

  // Why give up rather than throw: the input was read whole before (open_exr), so a chunk the
  // core library cannot read or decode here is its limitation, not bad data; the caller then
  // writes the whole image.
  auto give_up = [&](const std::string& why) {
    exr_finish(&out.ctx);
    std::remove(path.c_str());  // "having written nothing"
    return refuse("OpenEXR's core library: " + why);
  };
  std::vector<std::uint8_t> packed;
  const int chunk_count = (height + lines_per_chunk - 1) / lines_per_chunk;
  for (int k = 0; k < chunk_count; ++k) {
    const int y = dw.min.y + k * lines_per_chunk;
    exr_chunk_info_t ci;
    if (exr_read_scanline_chunk_info(in.ctx, 0, y, &ci) != EXR_ERR_SUCCESS)
      return give_up("cannot read the chunk table at chunk " + std::to_string(k));
    if (!chunks.count(k)) {
      packed.resize(ci.packed_size);
      if (exr_read_chunk(in.ctx, 0, &ci, packed.data()) != EXR_ERR_SUCCESS)
        return give_up("cannot read chunk " + std::to_string(k));
      if (exr_write_scanline_chunk(out.ctx, part, y, packed.data(), ci.packed_size) != EXR_ERR_SUCCESS)
        return fail("chunk");
      continue;
    }
    // A changed chunk: decode every channel in its own type, patch R, G, B, encode.
    // {}: EXR_DECODE_PIPELINE_INITIALIZER's zero-initialisation without its { 0 } (clang warns).
    exr_decode_pipeline_t dec{};
    if (exr_decoding_initialize(in.ctx, 0, &ci, &dec) != EXR_ERR_SUCCESS)
      return give_up("cannot decode chunk " + std::to_string(k));
    std::vector<ChannelBuffer> buffers(dec.channel_count);
    for (int c = 0; c < dec.channel_count; ++c) {
      auto& ch = dec.channels[c];
      auto& b = buffers[c];
      b.name = ch.channel_name;
      b.bytes = ch.bytes_per_element;
      b.type = static_cast<exr_pixel_type_t>(ch.data_type);
      b.data.assign(static_cast<std::size_t>(ch.width) * ch.height * b.bytes, 0);
      ch.decode_to_ptr = b.data.data();
      ch.user_bytes_per_element = ch.bytes_per_element;
      ch.user_data_type = ch.data_type;
      ch.user_pixel_stride = b.bytes;
      ch.user_line_stride = ch.width * b.bytes;
    }
    exr_result_t rv = exr_decoding_choose_default_routines(in.ctx, 0, &dec);
    if (rv == EXR_ERR_SUCCESS) rv = exr_decoding_run(in.ctx, 0, &dec);
    exr_decoding_destroy(in.ctx, &dec);
    if (rv != EXR_ERR_SUCCESS) return give_up("cannot decode chunk " + std::to_string(k));
    if (!patch_rgb(img, y - dw.min.y, ci.height, buffers))
      return give_up("a new value exceeds the half range of the input's channels");
    exr_chunk_info_t wci;
    exr_encode_pipeline_t enc{};  // zero-initialised, as EXR_ENCODE_PIPELINE_INITIALIZER
    if (exr_write_scanline_chunk_info(out.ctx, part, y, &wci) != EXR_ERR_SUCCESS ||
        exr_encoding_initialize(out.ctx, part, &wci, &enc) != EXR_ERR_SUCCESS)
      return fail("chunk encoder");
    for (int c = 0; c < enc.channel_count; ++c) {
      auto& ch = enc.channels[c];
      const auto it = std::find_if(buffers.begin(), buffers.end(),
                                   [&](const ChannelBuffer& b) { return b.name == ch.channel_name; });
      if (it == buffers.end()) {
        exr_encoding_destroy(out.ctx, &enc);
        return fail("channel list");
      }
      ch.encode_from_ptr = it->data.data();
      ch.user_bytes_per_element = ch.bytes_per_element;
      ch.user_data_type = ch.data_type;
      ch.user_pixel_stride = it->bytes;
      ch.user_line_stride = ch.width * it->bytes;
    }
    rv = exr_encoding_choose_default_routines(out.ctx, part, &enc);
    if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(out.ctx, part, &enc);
    exr_encoding_destroy(out.ctx, &enc);
    if (rv != EXR_ERR_SUCCESS) return fail("encoding a chunk");
  }
  if (exr_finish(&out.ctx) != EXR_ERR_SUCCESS) throw IoError(kExitIo, path, "cannot finish the EXR file");
  return true;
}

}  // namespace probe
