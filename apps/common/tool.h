// What every tool's main shares: the common options, the one place that maps libprobe's typed
// errors and CLI11's parse errors to a message on stderr and a documented exit status, and
// diagnostics (warnings, -v notes) that go to stderr only.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/core/layout.h"
#include "probe/io/image_io.h"
#include "probe/probe.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace probe::cli {

struct CommonOptions {
  std::optional<std::string> layout;
  std::optional<double> orientation_deg;
  std::optional<double> nits_per_unit;
  std::optional<double> calibrate_lux;
  std::optional<std::string> colorspace;
  int threads = 0;
  int subimage = -1;
  bool allow_ldr = false;
  std::string nan = "error";
  bool json = false;
  bool quiet = false;
  bool verbose = false;
  bool progress = false;     // --progress
  bool no_progress = false;  // --no-progress

  ReadOptions read_options() const;
  // What the options say about the input probe, for open_probe().
  ProbeOptions probe_options(LightsFrom lights_from = LightsFrom::kNone,
                             const std::optional<std::string>& lights_file = std::nullopt) const;
  // Progress bars: only on a terminal unless forced.
  bool show_progress() const;
};

// The common options, registered one by one: a tool adds those it reads, in this order (the
// order --help lists them in).
void add_layout_option(CLI::App& app, CommonOptions& o);       // --layout
void add_orientation_option(CLI::App& app, CommonOptions& o);  // --orientation
void add_colorspace_option(CLI::App& app, CommonOptions& o);   // --colorspace
void add_photometry_options(CLI::App& app, CommonOptions& o);  // --nits-per-unit --calibrate-lux
void add_read_options(CLI::App& app, CommonOptions& o);        // --subimage --allow-ldr --nan
// --threads N, 0 … kMaxThreads (probe/core/limits.h).
CLI::Option* add_threads_option(CLI::App& app, int& threads);
void add_report_options(CLI::App& app, CommonOptions& o);      // --json -q -v
void add_progress_options(CLI::App& app, CommonOptions& o);    // --progress --no-progress
// The options of a tool that reads a probe: layout, orientation (unless the tool has no use for
// it), colour space, photometry (when asked), reading, threads, reports.
enum class ProbeInput { kWithOrientation, kWithoutOrientation };
void add_probe_input_options(CLI::App& app, CommonOptions& o, bool photometry,
                             ProbeInput orientation = ProbeInput::kWithOrientation);

// Parses argv and runs body; returns the exit status (docs/conventions.md, "Exit status"). Never lets an exception out.
// Every floating-point option refuses NaN and infinities, and every unsigned one a minus sign
// (CLI11 accepts both), with a usage error (64). Standard output is flushed at the end: a write
// that failed (a full disk, a closed pipe) makes the status 74, even after --help.
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);
// The arguments run() was given (without the program name and --progress / --no-progress), for
// the outputs' history.
const std::vector<std::string>& command_line();

// Diagnostics on stderr, prefixed with the tool's name.
void set_tool_name(const std::string& name);
void set_verbosity(bool quiet, bool verbose);
void warn(const std::string& message);
void note(const std::string& message);   // shown with -v
void info(const std::string& message);   // shown unless -q

// Called before each diagnostic is printed (empty: nothing): the progress line ends itself there,
// so that a warning starts on a line of its own (progress_bar.h).
void set_before_diagnostic(std::function<void()> hook);

// The library's diagnostics sink, wired to warn, note and info.
const Diagnostics& diagnostics();

// Where a report goes: standard output, or standard error when an output took standard output.
std::ostream& report_stream(bool stdout_taken);

}  // namespace probe::cli
