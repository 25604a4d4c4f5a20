// Private to libprobe: the process's OCIO config, colour-space lookup with the errors tools
// report, and the strip-parallel loop that applies OCIO processors to images.
#pragma once

#include <OpenColorIO/OpenColorIO.h>

#include <functional>
#include <string>

namespace probe {

namespace OCIO = OCIO_NAMESPACE;

// Loaded once from ocio_config_path(); throws IoError(66) / DataError(65) naming the file.
OCIO::ConstConfigRcPtr ocio_config();

// The colour space called name (or an alias or role); UsageError listing the names if none.
OCIO::ConstColorSpaceRcPtr find_colorspace(const OCIO::Config& config, const std::string& name);

// Calls fn(y0, y1) for consecutive row ranges covering [0, height), on up to `threads` threads
// (0: one per core). The first exception thrown by fn is rethrown after all threads finish.
void for_each_strip(int height, int threads, const std::function<void(int y0, int y1)>& fn);

// DataError naming the config file, for an OCIO failure that means the config is inconsistent.
[[noreturn]] void throw_config_error(const char* what);

// Runs fn, turning an OCIO::Exception into throw_config_error.
template <class Fn>
auto with_ocio_errors(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const OCIO::Exception& e) {
    throw_config_error(e.what());
  }
}

}  // namespace probe
