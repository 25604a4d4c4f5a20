#include "ocio_support.h"

#include "probe/colorspace.h"
#include "probe/error.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace probe {
namespace {

constexpr int kStripRows = 64;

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

void for_each_strip(int height, int threads, const std::function<void(int y0, int y1)>& fn) {
  const int strips = (height + kStripRows - 1) / kStripRows;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, strips);
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    for (int s = next++; s < strips; s = next++) {
      try {
        const int y0 = s * kStripRows;
        fn(y0, std::min(height, y0 + kStripRows));
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = strips;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace probe
