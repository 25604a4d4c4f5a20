// Where the tools find their data (OCIO config, gazetteer) and the OpenImageIO plugin: one policy
// for all three. Invariant: an installed tool never reads from a source or build tree; the tree
// copies are used only by an executable that itself lies inside the build tree. Private header.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace probe::data_paths {

// Everything the decision depends on, so that it is a pure function (tested with made-up paths).
struct PathInputs {
  std::string executable;       // the running executable, absolute, symlinks resolved; "" unknown
  std::string build_root;       // the build tree (CMAKE_BINARY_DIR), symlinks resolved
  std::string source_datadir;   // the source tree's data/
  std::string build_plugindir;  // the build tree's libprobe/oiio
  std::string datadir;          // the configured install directory of the data (PROBE_DATADIR)
  std::string plugindir;        // the configured install directory of the plugin (PROBE_PLUGINDIR)
  // The environment overrides; nullopt when unset or empty.
  std::optional<std::string> env_ocio;        // $OCIO: the config file
  std::optional<std::string> env_gazetteer;   // $PROBE_GAZETTEER: the gazetteer file
  std::optional<std::string> env_plugin_dir;  // $PROBE_PLUGIN_DIR: a directory tried first
};

// The candidates for each resource, best first; a caller takes the first that exists (files) or
// loads (the plugin). Never empty.
struct DataPaths {
  bool in_build_tree = false;  // the executable lies inside build_root
  std::vector<std::string> ocio_config;  // config.ocio files
  std::vector<std::string> gazetteer;    // gazetteer.tsv.gz files
  std::vector<std::string> plugin_dirs;  // directories holding libprobe-oiio.so
};

// The policy, for each resource:
//   1. the environment override: for $OCIO and $PROBE_GAZETTEER the only candidate (a wrong
//      value is an error, not silently passed over); $PROBE_PLUGIN_DIR is tried first;
//   2. an executable inside build_root: the source tree's data and the build tree's plugin only;
//   3. any other executable: the installation it belongs to (<exe>/../.., plus the configured
//      directories' part below their common prefix: a relocated installation uses its own
//      files), then the configured PROBE_DATADIR / PROBE_PLUGINDIR. Never a tree copy.
DataPaths decide(const PathInputs& in);

// True when path lies strictly inside directory dir (dir "/a/b" holds "/a/b/c", not "/a/bc").
bool inside(const std::string& path, const std::string& dir);

// This process's inputs: /proc/self/exe, the compiled-in directories, the environment now.
PathInputs process_inputs();

// decide(process_inputs()).
DataPaths current();

// The first of paths that is an existing regular file, else the last of paths, the configured
// one (so that the caller's "not found" error names the file an installation should have).
std::string first_existing_file(const std::vector<std::string>& paths);

}  // namespace probe::data_paths
