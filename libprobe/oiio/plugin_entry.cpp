// libprobe-oiio.so's one exported symbol: the FormatPlugin over the OIIO readers and writers.
#include "oiio_formats.h"

#include "probe/io/oiio_plugin.h"

namespace probe {
namespace {

class OiioPlugin final : public FormatPlugin {
 public:
  std::unique_ptr<RowSource> open(const std::string& path, int subimage) override {
    return open_oiio_source(path, subimage);
  }
  void write(const std::string& path, const Image& img, const WriteOptions& opt) override {
    write_oiio_float(path, img, opt);
  }
  void write_8bit(const std::string& path, int width, int height,
                  const std::uint8_t* rgb) override {
    write_oiio_8bit(path, width, height, rgb);
  }
};

}  // namespace
}  // namespace probe

// Why the attribute: the module is built with hidden visibility (libprobe/oiio/CMakeLists.txt).
extern "C" __attribute__((visibility("default"))) probe::FormatPlugin* probe_format_plugin_entry() {
  static probe::OiioPlugin plugin;
  return &plugin;
}
