#include "colour/ocio_support.h"

#include "probe/colour/colorspace.h"
#include "probe/core/error.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace probe {
namespace {

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

OCIO::ConstConfigRcPtr load_config() {
  const std::string path = ocio_config_path();
  if (!file_exists(path))
    throw IoError(kExitNoInput, path, "OpenColorIO config not found (check $OCIO)");
  try {
    return OCIO::Config::CreateFromFile(path.c_str());
  } catch (const OCIO::Exception& e) {
    throw DataError(path, std::string("bad OpenColorIO config: ") + e.what());
  }
}

std::string joined_names(const OCIO::Config& config) {
  std::string names;
  for (int i = 0; i < config.getNumColorSpaces(); ++i)
    names += std::string(i ? ", " : "") + config.getColorSpaceNameByIndex(i);
  return names;
}

}  // namespace

OCIO::ConstConfigRcPtr ocio_config() {
  static const OCIO::ConstConfigRcPtr config = load_config();
  return config;
}

OCIO::ConstColorSpaceRcPtr find_colorspace(const OCIO::Config& config, const std::string& name) {
  if (auto cs = config.getColorSpace(name.c_str())) return cs;
  throw UsageError("unknown colour space \"" + name + "\"; the OCIO config " + ocio_config_path() +
                   " has: " + joined_names(config));
}

void throw_config_error(const char* what) {
  throw DataError(ocio_config_path(), std::string("OpenColorIO: ") + what);
}


}  // namespace probe
