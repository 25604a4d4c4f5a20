// probe-range's pipeline: dynamic range, illuminance and capture defects of each probe in one
// streaming read (the sources, for the sun : sky ratio, from a luminance map built on the way),
// with the paper's verdicts and QA requirements; one report row per probe as it is done.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/photometry/range.h"
#include "probe/probe.h"
#include "probe/sun/extract.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace probe {

struct RangeJob {
  std::vector<std::string> inputs;
  ProbeOptions probe;
  bool json = false, tsv = false;   // one JSON object or TSV row a probe; else a table
  std::optional<double> require_dr;
  std::optional<std::string> require;  // "sunny" or "partly-cloudy"
  double sunny_dr = 1e6;
  double partly_cloudy_dr = 1e5;
  int plateau_pixels = 4;
  bool no_sources = false;
  int threads = 0;
};

// Analyses every input, writing its report to `out` as it goes (a file that cannot be read is
// reported and counted, and the next one analysed). Returns the exit status: 0, 1 when a probe
// falls short of the requirement, or the first unreadable file's.
int run_probe_range(const RangeJob& job, std::ostream& out, const Diagnostics& diag);

// probe-range --tsv's lines, for a tool that analyses a probe in its own read
// (probe-sun-extract --qa-tsv): the header; the row of `path` from its settled probe, its
// analysis and, when not null, its source search (else the sun : sky cell is "-"), with the
// default thresholds; and the row of a file that could not be read. Each ends in a newline.
std::string range_tsv_header();
std::string range_tsv_line(const std::string& path, const Probe& probe, const RangeResult& range,
                           const ExtractResult* sources);
std::string range_tsv_error_line(const std::string& path, const std::string& message);

}  // namespace probe
