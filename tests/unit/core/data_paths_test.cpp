#include "core/data_paths.h"  // private header: the policy behind three public paths

#include "probe/colour/colorspace.h"
#include "probe/capture/place.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

namespace {

using probe::data_paths::DataPaths;
using probe::data_paths::PathInputs;
using probe::data_paths::decide;
using probe::data_paths::inside;

// A Debian-like configuration built in /src/probe-tools/obj.
PathInputs debian_like(const std::string& exe) {
  PathInputs in;
  in.executable = exe;
  in.build_root = "/src/probe-tools/obj";
  in.source_datadir = "/src/probe-tools/data";
  in.build_plugindir = "/src/probe-tools/obj/libprobe/oiio";
  in.datadir = "/usr/share/probe-tools";
  in.plugindir = "/usr/lib/x86_64-linux-gnu/probe-tools";
  return in;
}

// No candidate of an installed tool may lie in the source or build tree.
void expect_no_tree_path(const DataPaths& d, const PathInputs& in) {
  for (const auto* list : {&d.ocio_config, &d.gazetteer, &d.plugin_dirs})
    for (const auto& p : *list) {
      EXPECT_FALSE(inside(p, in.build_root)) << p;
      EXPECT_FALSE(inside(p, "/src/probe-tools")) << p;
    }
}

// Restores an environment variable when the test ends.
class ScopedEnv {
 public:
  explicit ScopedEnv(const char* name) : name_(name) {
    if (const char* v = std::getenv(name)) old_ = v;
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(DataPaths, Inside) {
  EXPECT_TRUE(inside("/a/b/c", "/a/b"));
  EXPECT_TRUE(inside("/a/b/c", "/a/b/"));
  EXPECT_FALSE(inside("/a/bc/d", "/a/b"));  // a sibling whose name starts the same
  EXPECT_FALSE(inside("/a/b", "/a/b"));
  EXPECT_FALSE(inside("/a/b/c", ""));
  EXPECT_TRUE(inside("/x", "/"));
}

TEST(DataPaths, InstalledExecutableGetsOnlyInstalledPaths) {
  // Regression: default_gazetteer_path() preferred the source tree's copy, so an installed tool
  // read a stale gazetteer when that tree existed.
  const PathInputs in = debian_like("/usr/bin/probe-sky");
  const DataPaths d = decide(in);
  EXPECT_FALSE(d.in_build_tree);
  // The relocated-installation candidate is the configured one here, so it appears once.
  EXPECT_EQ(d.ocio_config, std::vector<std::string>{"/usr/share/probe-tools/ocio/config.ocio"});
  EXPECT_EQ(d.gazetteer, std::vector<std::string>{"/usr/share/probe-tools/gazetteer/gazetteer.tsv.gz"});
  EXPECT_EQ(d.plugin_dirs, std::vector<std::string>{"/usr/lib/x86_64-linux-gnu/probe-tools"});
  expect_no_tree_path(d, in);
}

TEST(DataPaths, ExecutableOutsideAnyBinGetsConfiguredPaths) {
  for (const std::string exe : {"/tmp/probe-sky", "", "relative/bin/probe-sky"}) {
    const PathInputs in = debian_like(exe);
    const DataPaths d = decide(in);
    EXPECT_FALSE(d.in_build_tree) << exe;
    EXPECT_EQ(d.ocio_config, std::vector<std::string>{"/usr/share/probe-tools/ocio/config.ocio"}) << exe;
    EXPECT_EQ(d.plugin_dirs, std::vector<std::string>{"/usr/lib/x86_64-linux-gnu/probe-tools"}) << exe;
    expect_no_tree_path(d, in);
  }
}

TEST(DataPaths, RelocatedInstallationFirst) {
  const PathInputs in = debian_like("/opt/probe/bin/probe-range");
  const DataPaths d = decide(in);
  EXPECT_EQ(d.ocio_config, (std::vector<std::string>{"/opt/probe/share/probe-tools/ocio/config.ocio",
                                                     "/usr/share/probe-tools/ocio/config.ocio"}));
  EXPECT_EQ(d.gazetteer, (std::vector<std::string>{"/opt/probe/share/probe-tools/gazetteer/gazetteer.tsv.gz",
                                                   "/usr/share/probe-tools/gazetteer/gazetteer.tsv.gz"}));
  EXPECT_EQ(d.plugin_dirs, (std::vector<std::string>{"/opt/probe/lib/x86_64-linux-gnu/probe-tools",
                                                     "/usr/lib/x86_64-linux-gnu/probe-tools"}));
  // A /usr/local prefix shares "/usr/local/" between its two directories.
  PathInputs local = in;
  local.datadir = "/usr/local/share/probe-tools";
  local.plugindir = "/usr/local/lib/probe-tools";
  local.executable = "/home/me/bin/probe-range";
  EXPECT_EQ(decide(local).plugin_dirs,
            (std::vector<std::string>{"/home/me/lib/probe-tools", "/usr/local/lib/probe-tools"}));
  EXPECT_EQ(decide(local).gazetteer.front(), "/home/me/share/probe-tools/gazetteer/gazetteer.tsv.gz");
}

TEST(DataPaths, BuildTreeExecutableGetsOnlyTreeCopies) {
  const PathInputs in = debian_like("/src/probe-tools/obj/apps/probe-sky");
  const DataPaths d = decide(in);
  EXPECT_TRUE(d.in_build_tree);
  EXPECT_EQ(d.ocio_config, std::vector<std::string>{"/src/probe-tools/data/ocio/config.ocio"});
  EXPECT_EQ(d.gazetteer, std::vector<std::string>{"/src/probe-tools/data/gazetteer/gazetteer.tsv.gz"});
  EXPECT_EQ(d.plugin_dirs, std::vector<std::string>{"/src/probe-tools/obj/libprobe/oiio"});
}

TEST(DataPaths, SiblingBuildTreeIsNotThisBuildTree) {
  // Another engineer's build-x next to build: its executables are not inside "build".
  PathInputs in = debian_like("/src/probe-tools/obj-other/apps/probe-sky");
  const DataPaths d = decide(in);
  EXPECT_FALSE(d.in_build_tree);
  expect_no_tree_path(d, in);
}

TEST(DataPaths, EnvironmentOverridesComeFirst) {
  for (const std::string exe : {"/usr/bin/probe-sky", "/src/probe-tools/obj/apps/probe-sky"}) {
    PathInputs in = debian_like(exe);
    in.env_ocio = "/studio/config.ocio";
    in.env_gazetteer = "/studio/places.tsv";
    in.env_plugin_dir = "/studio/plugins";
    const DataPaths d = decide(in);
    // The files are used as given (a wrong value is an error, not a silent fallback) ...
    EXPECT_EQ(d.ocio_config, std::vector<std::string>{"/studio/config.ocio"}) << exe;
    EXPECT_EQ(d.gazetteer, std::vector<std::string>{"/studio/places.tsv"}) << exe;
    // ... the plugin directory is tried first, then the policy's.
    ASSERT_EQ(d.plugin_dirs.size(), 2u) << exe;
    EXPECT_EQ(d.plugin_dirs[0], "/studio/plugins");
    EXPECT_EQ(d.plugin_dirs[1], d.in_build_tree ? "/src/probe-tools/obj/libprobe/oiio"
                                                : "/usr/lib/x86_64-linux-gnu/probe-tools");
  }
}

TEST(DataPaths, FirstExistingFile) {
  using probe::data_paths::first_existing_file;
  const std::string real = std::string(PROBE_REPO_DATA) + "/ocio/config.ocio";
  EXPECT_EQ(first_existing_file({"/nonexistent/a", real}), real);
  // None exists: the last (the configured installation's), which the caller's error names.
  EXPECT_EQ(first_existing_file({"/nonexistent/a", "/nonexistent/b"}), "/nonexistent/b");
  // A directory is not a file.
  EXPECT_EQ(first_existing_file({"/", real}), real);
}

TEST(DataPaths, UnitTestsUseTheTreeCopies) {
  // This binary lives in the build tree, so the public paths are the source tree's files.
  ScopedEnv ocio("OCIO"), gazetteer("PROBE_GAZETTEER"), plugin("PROBE_PLUGIN_DIR");
  ::unsetenv("OCIO");
  ::unsetenv("PROBE_GAZETTEER");
  ::unsetenv("PROBE_PLUGIN_DIR");
  const DataPaths d = probe::data_paths::current();
  EXPECT_TRUE(d.in_build_tree);
  EXPECT_EQ(probe::ocio_config_path(), std::string(PROBE_REPO_DATA) + "/ocio/config.ocio");
  EXPECT_EQ(probe::default_gazetteer_path(), std::string(PROBE_REPO_DATA) + "/gazetteer/gazetteer.tsv.gz");
  ASSERT_EQ(d.plugin_dirs.size(), 1u);
  EXPECT_TRUE(inside(d.plugin_dirs[0], probe::data_paths::process_inputs().build_root)) << d.plugin_dirs[0];
  ::setenv("OCIO", "/somewhere/studio.ocio", 1);
  EXPECT_EQ(probe::ocio_config_path(), "/somewhere/studio.ocio");
}

}  // namespace
