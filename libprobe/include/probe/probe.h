// A probe as every tool opens it: the image (streamed or whole) with the facts the tools agree on
// — its layout, luminance weights, nits per unit and the rule that chose it, orientation — and
// the lights document that belongs to it, if any. One rule reconciles what the image and the
// document say (docs/conventions.md, "Which value wins"):
//
//   layout         --layout; the image's probe:layout / envmap attribute; the document's; the size
//   orientation    --orientation; the image's probe:orientation; the document's; 0
//   nits per unit  --nits-per-unit; --calibrate-lux; the image's probe:nitsPerUnit; the
//                  document's; the file's photometric hints (EXR whiteLuminance, Radiance
//                  EXPOSURE); 179
//   lights         --lights FILE; the map's probe:lights, when the tool takes them from the map
//
// A document that describes a map of another size or layout is refused (DataError, 65). When the
// document was measured at another nits per unit than the map's, its lights keep their lux and
// are re-expressed in the map's pixel units, with a warning.
#pragma once

#include "probe/core/diagnostics.h"
#include "probe/core/image.h"
#include "probe/core/layout.h"
#include "probe/core/progress.h"
#include "probe/io/image_io.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace probe {

// Where a tool's lights come from.
enum class LightsFrom {
  kNone,      // the tool takes no lights
  kFile,      // only --lights FILE
  kFileOrMap  // --lights FILE, else the map's probe:lights (when it carries them)
};

// What the command line says about the input probe.
struct ProbeOptions {
  ReadOptions read;
  std::optional<std::string> layout;       // --layout
  std::optional<double> orientation_deg;   // --orientation
  std::optional<std::string> colorspace;   // --colorspace
  std::optional<double> nits_per_unit;     // --nits-per-unit
  std::optional<double> calibrate_lux;     // --calibrate-lux
  LightsFrom lights_from = LightsFrom::kNone;
  std::optional<std::string> lights_file;  // --lights
  Progress progress;                       // rows read, reported by read_probe and stream_probe
  std::string progress_label;              // its label (default: "reading " and the file's name)
};

struct Probe {
  std::string path;
  ImageMeta meta;                       // the file's, as read
  std::unique_ptr<Layout> layout;       // always set by open_probe
  std::array<double, 3> weights{};      // RGB → luminance
  std::string weights_source;           // which rule chose them
  NitsChoice nits;                      // set by settle_nits()
  double orientation_deg = 0.0;         // compass azimuth the map centre faces
  std::string orientation_from;         // "option", "file", "lights", "default"
  std::optional<LightsDocument> lights;
  std::string lights_name;              // the document's name in messages: its path, or "MAP (probe:lights)"
  // The open image: its rows are read once, by read_probe() or the caller's own pass; it stays
  // open for its census (the pixel checks of that read).
  std::unique_ptr<CheckedSource> stream;
  Image image;                          // the pixels, once read whole
  bool read = false;                    // read_probe() has run
  Progress progress;                    // from ProbeOptions
  std::string progress_label;

  double nits_per_unit() const { return nits.nits_per_unit; }
  int width() const { return layout->width(); }
  int height() const { return layout->height(); }
};

// Opens path and resolves layout, weights, orientation and the lights (a document given as a
// file is read before the image, so a bad one fails first). The nits per unit waits for
// settle_nits(): --calibrate-lux needs a pass over the pixels.
Probe open_probe(const std::string& path, const ProbeOptions& options);

// Reads the whole image into probe->image; each strip is also handed to `also`, if given, as it
// arrives (one pass for the reading and an analysis). A second call is a logic error.
using StripFn = std::function<void(int y0, int n, const float* r, const float* g, const float* b)>;
void read_probe(Probe* probe, const StripFn& also = {});
// read_probe() with the photometry of the image (measure()'s, bit for bit: the pass sums row by
// row) taken in the same pass rather than a second one over the image in memory.
PhotometryPass read_probe_measured(Probe* probe);
// Streams the remaining rows through fn (for_each_strip) without keeping them. Both report the
// rows read to probe->progress.
void stream_probe(Probe* probe, const StripFn& fn);

// Chooses the nits per unit by the rule above (horizontal_units: the upper hemisphere's
// horizontal illuminance in pixel units, for --calibrate-lux), then reconciles the lights with it.
void settle_nits(Probe* probe, const ProbeOptions& options, double horizontal_units, const Diagnostics& diag);

// The probe's facts written into an output image's metadata: layout, orientation, nits per unit.
void stamp(const Probe& probe, ImageMeta* out);

// The pixel checks of a finished read (negatives set to 0, NaN set to 0) as warnings.
void report_census(const std::string& path, const PixelCensus& census, const ImageMeta& meta, const Diagnostics& diag);

// The lights document's probe block for this probe, written as `file`.
LightsProbe lights_probe_block(const Probe& probe, const std::string& file);

}  // namespace probe
