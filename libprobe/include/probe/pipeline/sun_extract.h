// probe-sun-extract's pipeline: read the probe once while its range analysis and luminance map
// run on the strips, find the sources, cut them, and write the cut map and its lights.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/io/map_write.h"
#include "probe/photometry/range.h"
#include "probe/pipeline/report.h"
#include "probe/probe.h"
#include "probe/sun/extract.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace probe {

struct SunExtractJob {
  std::string input, output, lights_out;  // "" = not written, "-" = standard output
  // --qa-tsv: probe-range --tsv's header and row of the input, from this read ("" = none). When
  // the input cannot be read, the row says so ("error") and is still written.
  std::string qa_tsv;
  ProbeOptions probe;
  ExtractOptions extract;
  int plateau_pixels = 4;
  MapWriteOptions write;
  std::vector<std::string> command_line;  // for the lights' history
};

struct SunExtractResult {
  Probe probe;  // its image is the cut map
  RangeResult range;
  ExtractResult extract;
  LightsDocument doc;
  MapWrite write;
};

// Checks the job (UsageError), creates the outputs (73 before any work), runs, commits.
SunExtractResult run_sun_extract(const SunExtractJob& job, const Diagnostics& diag);

// The --json report and the text summary.
ReportJson sun_extract_json(const SunExtractJob& job, const SunExtractResult& r);
void print_sun_extract(std::ostream& os, const SunExtractResult& r);

}  // namespace probe
