#include "tool.h"

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/core/number_format.h"
#include "probe/io/image_io.h"
#include "probe/core/limits.h"
#include "probe/version.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <new>
#include <utility>

namespace probe::cli {
namespace {

std::string g_name = "probe";
bool g_quiet = false;
bool g_verbose = false;
std::vector<std::string> g_args;
std::function<void()> g_before_diagnostic;

void before_diagnostic() {
  if (g_before_diagnostic) g_before_diagnostic();
}

// One diagnostic line in one write: with `make -j` several tools share one stderr, and a line
// written in pieces interleaves with the others' (a log line "probe-x" … ": error: …").
void emit(const std::string& line) {
  std::cerr.write(line.data(), static_cast<std::streamsize>(line.size()));
  std::cerr.flush();
}

}  // namespace

void set_before_diagnostic(std::function<void()> hook) { g_before_diagnostic = std::move(hook); }

void set_tool_name(const std::string& name) { g_name = name; }
void set_verbosity(bool quiet, bool verbose) {
  g_quiet = quiet;
  g_verbose = verbose;
}
void warn(const std::string& m) {
  if (g_quiet) return;
  before_diagnostic();
  emit(g_name + ": warning: " + m + "\n");
}
void note(const std::string& m) {
  if (!g_verbose) return;
  before_diagnostic();
  emit(g_name + ": " + m + "\n");
}
void info(const std::string& m) {
  if (g_quiet) return;
  before_diagnostic();
  emit(g_name + ": " + m + "\n");
}

ProbeOptions CommonOptions::probe_options(LightsFrom lights_from, const std::optional<std::string>& lights_file) const {
  ProbeOptions p;
  p.read = read_options();
  p.layout = layout;
  p.orientation_deg = orientation_deg;
  p.colorspace = colorspace;
  p.nits_per_unit = nits_per_unit;
  p.calibrate_lux = calibrate_lux;
  p.lights_from = lights_from;
  p.lights_file = lights_file;
  return p;
}

ReadOptions CommonOptions::read_options() const {
  ReadOptions r;
  r.subimage = subimage;
  r.allow_ldr = allow_ldr;
  r.nan = nan == "zero" ? NanPolicy::kZero : NanPolicy::kError;
  return r;
}

bool CommonOptions::show_progress() const {
  if (no_progress) return false;
  return progress || (!quiet && ::isatty(STDERR_FILENO));
}

void add_layout_option(CLI::App& app, CommonOptions& o) {
  app.add_option("--layout", o.layout,
                 "Input layout: latlong, mirrorball, angular, cube-vcross, cube-hcross, "
                 "cube-strip, equal-area (default: from metadata or aspect ratio)");
}

void add_orientation_option(CLI::App& app, CommonOptions& o) {
  app.add_option("--orientation", o.orientation_deg,
                 "Compass azimuth (degrees clockwise from north) the map centre faces "
                 "(default: file metadata, else 0)");
}

void add_colorspace_option(CLI::App& app, CommonOptions& o) {
  app.add_option("--colorspace", o.colorspace,
                 "OpenColorIO name of the input colour space (default: file metadata, else lin_rec709)");
}

void add_photometry_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--nits-per-unit", o.nits_per_unit, "cd/m² per unit of pixel luminance");
  app.add_option("--calibrate-lux", o.calibrate_lux,
                 "Scale so the upper hemisphere's horizontal illuminance is this many lux");
}

void add_read_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--subimage", o.subimage, "EXR part / subimage to read (default: first RGB one)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--allow-ldr", o.allow_ldr, "Accept 8/16-bit images (decoded from sRGB)");
  app.add_option("--nan", o.nan, "NaN/Inf pixels: error (exit 65) or zero")
      ->check(CLI::IsMember({"error", "zero"}))
      ->capture_default_str();
}

void add_report_options(CLI::App& app, CommonOptions& o) {
  app.add_flag("--json", o.json, "Machine-readable results on stdout, one JSON object per line");
  app.add_flag("-q,--quiet", o.quiet, "No warnings, notes or progress on stderr");
  app.add_flag("-v,--verbose", o.verbose, "More notes on stderr");
  app.get_option("--quiet")->excludes("--verbose");
}

void add_progress_options(CLI::App& app, CommonOptions& o) {
  auto* p = app.add_flag("--progress", o.progress, "Show progress even when stderr is not a terminal");
  auto* np = app.add_flag("--no-progress", o.no_progress, "Never show progress");
  p->excludes(np);
}

void add_probe_input_options(CLI::App& app, CommonOptions& o, bool photometry, ProbeInput orientation) {
  add_layout_option(app, o);
  if (orientation == ProbeInput::kWithOrientation) add_orientation_option(app, o);
  add_colorspace_option(app, o);
  if (photometry) add_photometry_options(app, o);
  add_read_options(app, o);
  add_threads_option(app, o.threads);
  add_report_options(app, o);
}

CLI::Option* add_threads_option(CLI::App& app, int& threads) {
  return app.add_option("--threads", threads, "Worker threads (default 0: one per core)")
      ->check(CLI::Range(0, kMaxThreads));
}

const std::vector<std::string>& command_line() { return g_args; }

namespace {

// Interrupted (Ctrl-C, make's SIGTERM, a closed terminal or pipe): remove the unfinished outputs'
// temporaries, then die of the same signal, so that make and the shell see what happened.
void on_fatal_signal(int sig) {
  unlink_pending_outputs();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_signal_cleanup() {
  // SIGPIPE too: `probe-convert IN -o - | head` dies of it with its output buffered in $TMPDIR.
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) {
    struct sigaction old {};
    // A signal the caller ignores (nohup, a background job's SIGINT) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = on_fatal_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

// Why: CLI11 converts "nan", "inf" and "1e999" into doubles, and CLI::Range lets NaN through
// (every comparison with it is false); a NaN option becomes NaN pixels or null JSON far away.
// Options are typed by CLI11 ("FLOAT", "UINT", then ":" and their validators' descriptions).
void refuse_non_finite(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& text) -> std::string {
        double v = 0.0;
        if (CLI::detail::lexical_cast(text, v) && !std::isfinite(v)) return "must be a finite number, not " + text;
        return {};
      },
      "");
  const CLI::Validator unsigned_value(
      [](std::string& text) -> std::string {
        if (text.find('-') != std::string::npos) return "must not be negative: " + text;
        return {};
      },
      "");
  for (CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    if (type.rfind("FLOAT", 0) == 0) opt->check(finite);
    else if (type.rfind("UINT", 0) == 0) opt->check(unsigned_value);
  }
}

// Flushes standard output; false when a write to it failed, now or earlier (errno then says why,
// or is 0 when the failure was at an earlier flush).
bool flush_stdout() {
  errno = 0;
  std::cout.flush();
  return std::cout.good() && std::fflush(stdout) == 0 && !std::ferror(stdout);
}

// The exit status once standard output is flushed: 74 if it failed (a check that failed, 1, is
// reported as the output lost too; an earlier error keeps its own status).
int finish(int status) {
  if (flush_stdout()) return status;
  const int err = errno;  // 0 when an earlier flush (std::endl) failed and the cause is gone
  emit(g_name + ": error: \"-\": cannot write standard output" +
       (err != 0 ? std::string(": ") + std::strerror(err) : std::string()) + "\n");
  return status == kExitOk || status == kExitCheckFailed ? kExitIo : status;
}

int parse_and_run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  refuse_non_finite(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::CallForVersion& e) {
    app.exit(e);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    // Why: CLI11 returns its own codes (105, 106, ...); scripts only know sysexits(3)'s.
    emit(app.get_name() + ": error: " + e.what() + "\nRun with --help for more information.\n");
    return kExitUsage;
  }
  install_signal_cleanup();
  try {
    return body();
  } catch (const Error& e) {
    emit(g_name + ": error: " + e.what() + "\n");
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    emit(g_name + ": error: out of memory\n");
    return kExitInternal;
  } catch (const std::exception& e) {
    emit(g_name + ": internal error: " + e.what() + "\n");
    return kExitInternal;
  }
}

}  // namespace

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  // Why without --progress / --no-progress: they change nothing a tool writes, and the command
  // line goes into the outputs' history, which must be the same bytes with or without them.
  g_args.clear();
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--progress") != 0 && std::strcmp(argv[i], "--no-progress") != 0) g_args.push_back(argv[i]);
  app.set_version_flag("--version", std::string(app.get_name()) + " " + kVersion);
  set_tool_name(app.get_name());
  return finish(parse_and_run(app, argc, argv, body));
}

const Diagnostics& diagnostics() {
  static const Diagnostics d{warn, note, info,
                             [](const std::string& m) {
                               before_diagnostic();
                               emit(g_name + ": error: " + m + "\n");
                             }};
  return d;
}

std::ostream& report_stream(bool stdout_taken) { return stdout_taken ? std::cerr : std::cout; }

}  // namespace probe::cli
