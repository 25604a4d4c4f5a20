// Text inputs read whole (lights documents, BRDF tables), with the checks every tool applies:
// a directory is not an input (66), and no more than kMaxTextBytes are read (probe/core/limits.h).
#pragma once

#include <string>

namespace probe {

// The whole content of path ("-" = standard input). Throws IoError 66 when it is missing,
// unreadable or a directory, IoError 74 on a read error, DataError when it is longer than
// max_bytes (naming the limit). Pipes and FIFOs are read like files.
std::string read_text_file(const std::string& path, std::size_t max_bytes);

// Throws IoError 66 when path (not "-") is a directory, or missing or unreadable: for inputs
// that are streamed rather than read whole.
void check_text_input(const std::string& path);

// Throws DataError naming path when the JSON text nests arrays and objects deeper than
// max_depth (brackets inside strings do not count); cheap, and safe for any depth, so it runs
// before a parser whose values are copied recursively.
void check_json_depth(const std::string& text, int max_depth, const std::string& path);

}  // namespace probe
