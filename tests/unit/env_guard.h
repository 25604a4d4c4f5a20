// Sets an environment variable (PROBE_EXR_CORE by default) for one scope and restores it after
// (tests run one at a time in a process).
#pragma once

#include <cstdlib>
#include <string>

namespace probe::testing {

class EnvGuard {
 public:
  // value nullptr: unset for the scope.
  explicit EnvGuard(const char* value, const char* name = "PROBE_EXR_CORE") : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~EnvGuard() {
    if (had_)
      ::setenv(name_.c_str(), old_.c_str(), 1);
    else
      ::unsetenv(name_.c_str());
  }
  EnvGuard(const EnvGuard&) = delete;
  EnvGuard& operator=(const EnvGuard&) = delete;

 private:
  std::string name_, old_;
  bool had_ = false;
};

}  // namespace probe::testing
