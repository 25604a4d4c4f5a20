// Loads libprobe-oiio.so on first use (see oiio_plugin.h for the search order).
#include "probe/oiio_plugin.h"

#include "probe/error.h"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace probe {
namespace {

constexpr const char* kEntrySymbol = "probe_format_plugin_entry";

std::string parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::string executable_path() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  return n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
}

// PROBE_PLUGINDIR below the install prefix ("/lib/x86_64-linux-gnu/probe-tools"): the part after
// the longest directory prefix it shares with PROBE_DATADIR (both are ${prefix}/...).
std::string plugindir_below_prefix() {
  const std::string lib = PROBE_PLUGINDIR;
  const std::string data = PROBE_DATADIR;
  std::size_t common = 0;
  for (std::size_t i = 0; i < lib.size() && i < data.size() && lib[i] == data[i]; ++i)
    if (lib[i] == '/') common = i;
  return lib.substr(common);
}

// Why the build tree first for a build-tree executable: a developer's tests must not pick up an
// installed (older, ABI-incompatible) plugin from the Debian package.
std::vector<std::string> plugin_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("PROBE_PLUGIN_DIR"); env && *env) dirs.emplace_back(env);
  const std::string exe = executable_path();
  const std::string build_root = parent_dir(parent_dir(PROBE_BUILD_PLUGINDIR));
  const bool in_build_tree = !exe.empty() && starts_with(exe, build_root + "/");
  if (in_build_tree) dirs.emplace_back(PROBE_BUILD_PLUGINDIR);
  // <prefix>/bin/probe-x → <prefix>/lib/<multiarch>/probe-tools (a relocated installation).
  if (!exe.empty()) dirs.push_back(parent_dir(parent_dir(exe)) + plugindir_below_prefix());
  dirs.emplace_back(PROBE_PLUGINDIR);
  if (!in_build_tree) dirs.emplace_back(PROBE_BUILD_PLUGINDIR);
  std::vector<std::string> unique;
  for (const auto& d : dirs)
    if (std::find(unique.begin(), unique.end(), d) == unique.end()) unique.push_back(d);
  return unique;
}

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
  for (const auto& dir : plugin_dirs()) {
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
