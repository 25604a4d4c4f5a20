// Where the library's pipelines send what a user should read on stderr: the library never prints,
// it hands warnings, notes (shown with -v) and information (shown unless -q) to a sink the tool
// provides. A default-constructed sink drops everything (unit tests, quiet callers).
#pragma once

#include <functional>
#include <string>

namespace probe {

struct Diagnostics {
  std::function<void(const std::string&)> warn_fn, note_fn, info_fn;

  void warn(const std::string& m) const { if (warn_fn) warn_fn(m); }
  void note(const std::string& m) const { if (note_fn) note_fn(m); }
  void info(const std::string& m) const { if (info_fn) info_fn(m); }
};

}  // namespace probe
