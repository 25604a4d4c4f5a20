// What the OpenEXR core-API reader and writer share (private to libprobe): the core library's
// error callback (by default it prints to stderr, which libprobe never does) keeping each
// thread's last message for the exception, and the PROBE_EXR_CORE=0 switch.
#pragma once

#include <openexr.h>

#include <string>

namespace probe::exr_core {

// An exr_context_initializer_t error_handler_fn: keeps the message for this thread.
void record_error(exr_const_context_t ctx, exr_result_t code, const char* msg);
// Forgets this thread's last message (before a call whose failure is to be reported).
void clear_error();
// This thread's last message, or the library's text for rv when there is none.
std::string message(exr_result_t rv);
// True when PROBE_EXR_CORE=0: the C++ library's paths are used instead.
bool disabled_by_env();

}  // namespace probe::exr_core
