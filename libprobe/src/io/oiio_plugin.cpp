// Loads libprobe-oiio.so on first use (see oiio_plugin.h for the search order).
#include "probe/io/oiio_plugin.h"

#include "core/data_paths.h"
#include "probe/core/error.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <string>

namespace probe {
namespace {

constexpr const char* kEntrySymbol = "probe_format_plugin_entry";

// The plugin in dir, or nullptr with why in *failure.
FormatPlugin* try_load(const std::string& dir, std::string* failure) {
  const std::string file = dir + "/" + kFormatPluginFile;
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    *failure = dir + ": not found";
    return nullptr;
  }
  // Why RTLD_LOCAL: the module's symbols (its own copy of libprobe) must not become visible to
  // libraries loaded later; RTLD_NOW reports a missing OIIO here rather than mid-run.
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    *failure = dir + ": " + ::dlerror();
    return nullptr;
  }
  using Entry = FormatPlugin* (*)();
  auto entry = reinterpret_cast<Entry>(::dlsym(handle, kEntrySymbol));
  if (!entry) {
    *failure = file + ": no " + kEntrySymbol;
    ::dlclose(handle);
    return nullptr;
  }
  return entry();  // never dlclose'd: the plugin lives as long as the process
}

FormatPlugin& load_plugin() {
  std::string tried;
  for (const auto& dir : data_paths::current().plugin_dirs) {
    std::string failure;
    if (FormatPlugin* plugin = try_load(dir, &failure)) return *plugin;
    tried += (tried.empty() ? "" : "; ") + failure;
  }
  throw IoError(kExitInternal, "",
                std::string("cannot load the OpenImageIO plugin ") + kFormatPluginFile +
                    " (tried " + tried + "); set PROBE_PLUGIN_DIR to the directory holding it");
}

}  // namespace

FormatPlugin& format_plugin() {
  // Why a function-local static rather than std::call_once: the same once-only, thread-safe
  // initialisation, and a failed load (an exception) simply leaves it to be tried again.
  static FormatPlugin& plugin = load_plugin();
  return plugin;
}

}  // namespace probe
