// The one policy for where data files and the plugin are looked for (data_paths.h).
#include "core/data_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>

namespace probe::data_paths {
namespace {

std::string parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string without_trailing_slashes(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

// The part of `dir` below the longest directory prefix it shares with `other` (both configured
// as ${prefix}/...): "/usr/share/probe-tools" against "/usr/lib/x86_64-linux-gnu/probe-tools"
// gives "/share/probe-tools".
std::string below_common_prefix(const std::string& dir, const std::string& other) {
  std::size_t common = 0;
  for (std::size_t i = 0; i < dir.size() && i < other.size() && dir[i] == other[i]; ++i)
    if (dir[i] == '/') common = i;
  return dir.substr(common);
}

void push_unique(std::vector<std::string>* v, const std::string& s) {
  if (!s.empty() && std::find(v->begin(), v->end(), s) == v->end()) v->push_back(s);
}

std::optional<std::string> env(const char* name) {
  const char* v = std::getenv(name);
  if (v && *v) return std::string(v);
  return std::nullopt;
}

std::string executable_path() {
  char buf[PATH_MAX + 1];
  const ssize_t n = ::readlink("/proc/self/exe", buf, PATH_MAX);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

std::string resolved(const std::string& path) {
  char buf[PATH_MAX + 1];
  return ::realpath(path.c_str(), buf) ? std::string(buf) : path;
}

}  // namespace

bool inside(const std::string& path, const std::string& dir) {
  const std::string d = without_trailing_slashes(dir);
  if (d.empty() || path.size() <= d.size()) return false;
  if (d == "/") return path[0] == '/' && path.size() > 1;
  return path.compare(0, d.size(), d) == 0 && path[d.size()] == '/';
}

DataPaths decide(const PathInputs& in) {
  DataPaths out;
  out.in_build_tree = !in.executable.empty() && inside(in.executable, in.build_root);
  const std::string ocio_rel = "/ocio/config.ocio", gazetteer_rel = "/gazetteer/gazetteer.tsv.gz";
  if (in.env_plugin_dir) push_unique(&out.plugin_dirs, *in.env_plugin_dir);
  if (out.in_build_tree) {
    // Why only the trees: a developer's build must not pick up an installed (older, possibly
    // ABI-incompatible) plugin or stale data from the Debian package.
    push_unique(&out.ocio_config, in.source_datadir + ocio_rel);
    push_unique(&out.gazetteer, in.source_datadir + gazetteer_rel);
    push_unique(&out.plugin_dirs, in.build_plugindir);
  } else {
    // <prefix>/bin/probe-x → <prefix>/share/probe-tools and <prefix>/lib/<multiarch>/probe-tools.
    const std::string bin = parent_dir(in.executable);
    if (!in.executable.empty() && in.executable[0] == '/' && base_name(bin) == "bin") {
      std::string prefix = parent_dir(bin);
      if (prefix == "/") prefix.clear();
      const std::string data = prefix + below_common_prefix(in.datadir, in.plugindir);
      push_unique(&out.ocio_config, data + ocio_rel);
      push_unique(&out.gazetteer, data + gazetteer_rel);
      push_unique(&out.plugin_dirs, prefix + below_common_prefix(in.plugindir, in.datadir));
    }
    push_unique(&out.ocio_config, in.datadir + ocio_rel);
    push_unique(&out.gazetteer, in.datadir + gazetteer_rel);
    push_unique(&out.plugin_dirs, in.plugindir);
  }
  // Why the overrides replace the list for files: $OCIO and $PROBE_GAZETTEER name a file the user
  // wants; falling back silently to another one would hide their mistake.
  if (in.env_ocio) out.ocio_config = {*in.env_ocio};
  if (in.env_gazetteer) out.gazetteer = {*in.env_gazetteer};
  return out;
}

PathInputs process_inputs() {
  PathInputs in;
  in.executable = executable_path();
  in.build_root = resolved(PROBE_BUILD_ROOT);
  in.source_datadir = PROBE_SOURCE_DATADIR;
  in.build_plugindir = PROBE_BUILD_PLUGINDIR;
  in.datadir = PROBE_DATADIR;
  in.plugindir = PROBE_PLUGINDIR;
  in.env_ocio = env("OCIO");
  in.env_gazetteer = env("PROBE_GAZETTEER");
  in.env_plugin_dir = env("PROBE_PLUGIN_DIR");
  return in;
}

DataPaths current() { return decide(process_inputs()); }

std::string first_existing_file(const std::vector<std::string>& paths) {
  for (const auto& p : paths) {
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return p;
  }
  return paths.empty() ? std::string() : paths.back();
}

}  // namespace probe::data_paths
