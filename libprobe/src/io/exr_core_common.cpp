// The core API's shared error reporting and switch (exr_core_common.h).
#include "io/exr_core_common.h"

#include <cstdlib>
#include <cstring>

namespace probe::exr_core {
namespace {

thread_local std::string t_error;

}  // namespace

void record_error(exr_const_context_t, exr_result_t code, const char* msg) {
  t_error = std::string(exr_get_error_code_as_string(code)) + ": " + (msg ? msg : "");
}

void clear_error() { t_error.clear(); }

std::string message(exr_result_t rv) { return t_error.empty() ? exr_get_default_error_message(rv) : t_error; }

bool disabled_by_env() {
  const char* v = std::getenv("PROBE_EXR_CORE");
  return v != nullptr && std::strcmp(v, "0") == 0;
}

}  // namespace probe::exr_core
