// What the tools accept, and why: the bounds that turn a hostile or mistaken input (a header
// declaring 10¹⁰ pixels, a million lights, JSON nested 70,000 deep) into a clear refusal that
// names the limit, instead of an exhausted machine or a crash. Each man page states them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace probe {

// Pixels of one image, read or made.
// Why 2²⁸ (268,435,456): the largest probes in use are 16k lat-long maps (16384×8192 = 2²⁷);
// twice that leaves room for any cube or mirror-ball layout of them. One RGB float image of 2²⁸
// pixels is 3 GiB, and every tool holds at least one image and its luminance or sampling tables.
inline constexpr std::int64_t kMaxPixels = std::int64_t{1} << 28;

// A text input read whole (a lights document or probe:lights attribute, a BRDF table), in bytes.
// Why 64 MiB: a lights document holds under 1 kB per light (so kMaxLights of them fit ten times
// over); a BRDF table of 10×90×180 samples is about 5 MB as text.
inline constexpr std::size_t kMaxTextBytes = std::size_t{64} << 20;

// Nesting levels of a JSON document.
// Why 64: our documents nest 4 deep, and unknown keys kept for other tools get 60 more; copying
// a JSON value is recursive (a stack frame per level), so 70,000 levels overflowed the stack.
inline constexpr int kMaxJsonDepth = 64;

// Lights in one lights document.
// Why 10,000: an extraction finds a sun and a few bright sources per probe; a renderer samples
// every light at every shading point, and a million lights took probe-compensate a minute and
// gigabytes of memory.
inline constexpr std::size_t kMaxLights = 10000;

// Worker threads (--threads).
// Why 1024: more than any machine this runs on has cores; each thread reserves a stack and
// per-thread buffers, so 10⁵ of them exhaust memory before doing any work.
inline constexpr int kMaxThreads = 1024;

// Empty when a width × height image is within kMaxPixels, else why not, naming both numbers:
// "a 65536x65536 image (4294967296 pixels) is more than the limit of 268435456 pixels".
// Sizes of zero or below are left to the caller's own checks.
std::string pixel_limit_problem(std::int64_t width, std::int64_t height);

// UsageError naming `option` when a width × height output image is beyond kMaxPixels.
void check_output_size(std::int64_t width, std::int64_t height, const std::string& option);

}  // namespace probe
