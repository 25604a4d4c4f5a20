// Writing a tool's output map: patched when the input is an EXR file whose compression gives
// back exactly what it was given and the output is EXR (only the chunks holding changed rows are
// re-encoded; every other chunk and attribute is copied), or the input is a top-down RGBE file
// and the output RGBE (only the changed rows' scanlines are encoded, the others copied);
// otherwise written whole, an EXR with the input's compression when it is exact, else zip. One
// decision for every tool that edits a map.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/core/image.h"
#include "probe/io/image_io.h"

#include <optional>
#include <string>
#include <vector>

namespace probe {

struct MapWriteOptions {
  bool float_out = false;                  // --float
  std::optional<std::string> compression;  // --compression
  // False when the map holds values half cannot (a baked sun's disk): a whole write is float.
  // (A patch keeps the input's channels; write_exr_patched declines values they cannot hold.)
  bool half_holds_values = true;
};

// How the map was written, for reports: mode "patched", "whole" (reason says why not patched)
// or "none" (no output); compression is the one written ("" for non-EXR outputs).
struct MapWrite {
  std::string mode = "none", reason, compression;
};

// Writes img into out (target: the user's name for it, "-" for standard output). source: the
// input's path ("-" for standard input). changed_rows: the rows that differ from the input.
// what: the notes' wording for what was re-encoded ("cut pixels", "the disk").
MapWrite write_map(AtomicOutput& out, const std::string& target, const std::string& source, const Image& img,
                   const std::vector<int>& changed_rows, const MapWriteOptions& options, const std::string& what,
                   const Diagnostics& diag);

}  // namespace probe
