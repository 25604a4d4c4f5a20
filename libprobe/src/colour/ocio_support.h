// Private to libprobe: the process's OCIO config, colour-space lookup with the errors tools
// report.
#pragma once

#include "core/parallel.h"

#include <OpenColorIO/OpenColorIO.h>

#include <functional>
#include <string>

namespace probe {

namespace OCIO = OCIO_NAMESPACE;

// Loaded once from ocio_config_path(); throws IoError(66) / DataError(65) naming the file.
OCIO::ConstConfigRcPtr ocio_config();

// The colour space called name (or an alias or role); UsageError listing the names if none.
OCIO::ConstColorSpaceRcPtr find_colorspace(const OCIO::Config& config, const std::string& name);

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
