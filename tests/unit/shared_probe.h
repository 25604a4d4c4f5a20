// Paths of the test probes: the CC0 sample vendored in examples/probes, which is always there,
// and the real probes in PROBE_SHARED_DIR/probes (tests/CMakeLists.txt), which are not vendored (a
// package build has none), so a test that needs one skips itself, saying which file it missed.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace probe::testing {

// examples/probes/rooitou_park_1k.hdr (the same bytes as the real probe of that name).
inline std::string sample_probe() { return std::string(PROBE_EXAMPLE_PROBES) + "/rooitou_park_1k.hdr"; }

// name: a file of PROBE_SHARED_DIR/probes (MANIFEST.tsv there says what each one is).
inline std::string shared_probe(const std::string& name) {
  return std::string(PROBE_SHARED_DIR) + "/probes/" + name;
}

}  // namespace probe::testing

// Skips the calling test (GTEST_SKIP returns from the test body) when a shared probe is missing.
#define PROBE_SKIP_WITHOUT(path)                                                     \
  do {                                                                               \
    if (!std::filesystem::exists(path)) {                                            \
      GTEST_SKIP() << (path) << " not found (the real probes are not vendored)";     \
    }                                                                                \
  } while (0)
