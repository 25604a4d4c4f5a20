// A probe as every tool opens it, and the one rule for what its image and lights document say
// (probe/probe.h).
#include "probe/probe.h"

#include "probe/core/error.h"
#include "probe/core/number_format.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace probe {
namespace {

// Why 1e-5: probe:nitsPerUnit is a 32-bit float attribute (7 digits); another calibration of the
// map differs far more.
constexpr double kSameNits = 1e-5;

Layout resolve_layout(const Probe& p, const ProbeOptions& o) {
  const int w = p.stream->width(), h = p.stream->height();
  std::optional<std::string> hint = p.meta.layout;
  if (!hint && p.lights && !p.lights->probe.layout.empty()) hint = p.lights->probe.layout;
  std::optional<LayoutKind> kind;
  if (o.layout) {
    kind = parse_layout(*o.layout);
  } else {
    kind = detect_layout(w, h, hint);
    if (!kind)
      throw DataError(p.path, "cannot tell the layout of a " + std::to_string(w) + "x" + std::to_string(h) +
                                  " image; give --layout");
  }
  try {
    return Layout(*kind, w, h);
  } catch (const DataError& e) {
    throw DataError(p.path, e.what());
  }
}

// The document must describe this map: same size, and the same layout when it names one.
void check_same_probe(const Probe& p) {
  const LightsProbe& d = p.lights->probe;
  const std::string lay(layout_name(p.layout->kind()));
  if (d.width != p.width() || d.height != p.height() || (!d.layout.empty() && d.layout != lay))
    throw DataError(p.lights_name, "the lights describe a " + d.layout + " " + std::to_string(d.width) + "x" +
                                       std::to_string(d.height) + " probe, but \"" + p.path + "\" is " + lay + " " +
                                       std::to_string(p.width()) + "x" + std::to_string(p.height()) +
                                       ": the lights of another probe");
  if (!(d.nits_per_unit > 0.0)) throw DataError(p.lights_name, "probe.nits_per_unit must be positive");
}

void resolve_orientation(Probe* p, const ProbeOptions& o) {
  if (o.orientation_deg) {
    if (!std::isfinite(*o.orientation_deg)) throw UsageError("--orientation must be a finite number of degrees");
    p->orientation_deg = *o.orientation_deg;
    p->orientation_from = "option";
  } else if (p->meta.orientation_deg) {
    p->orientation_deg = *p->meta.orientation_deg;
    p->orientation_from = "file";
  } else if (p->lights) {
    p->orientation_deg = p->lights->probe.orientation_deg;
    p->orientation_from = "lights";
  } else {
    p->orientation_deg = 0.0;
    p->orientation_from = "default";
  }
}

}  // namespace

Probe open_probe(const std::string& path, const ProbeOptions& o) {
  Probe p;
  p.path = path;
  if (o.lights_from != LightsFrom::kNone && o.lights_file) {
    if (path == "-" && *o.lights_file == "-")
      throw UsageError("the map and --lights cannot both come from standard input");
    p.lights = read_lights(*o.lights_file);  // before the map: a bad document fails fast
    p.lights_name = *o.lights_file;
  }
  p.stream = open_image(path, o.read);
  p.progress = o.progress;
  if (p.progress) {
    const std::size_t slash = path.find_last_of('/');
    p.progress_label = !o.progress_label.empty() ? o.progress_label
                       : path == "-"             ? std::string("reading stdin")
                                                 : "reading " + path.substr(slash == std::string::npos ? 0 : slash + 1);
  }
  p.meta = p.stream->meta();
  if (!p.lights && o.lights_from == LightsFrom::kFileOrMap && !p.meta.lights_json.empty()) {
    p.lights_name = path + " (probe:lights)";
    p.lights = parse_lights(p.meta.lights_json, p.lights_name);
  }
  p.layout = std::make_unique<Layout>(resolve_layout(p, o));
  if (p.lights) check_same_probe(p);
  p.weights = probe_luminance_weights(p.meta, o.colorspace, &p.weights_source);
  resolve_orientation(&p, o);
  return p;
}

void read_probe(Probe* p, const StripFn& also) {
  if (p->read) throw std::logic_error("read_probe: \"" + p->path + "\" was read already");
  Image img = Image::uninitialized(p->stream->width(), p->stream->height());
  img.meta = p->meta;
  const std::size_t w = static_cast<std::size_t>(p->stream->width());
  stream_probe(p, [&](int y0, int n, const float* r, const float* g, const float* b) {
    const std::size_t off = static_cast<std::size_t>(y0) * w, count = static_cast<std::size_t>(n) * w;
    std::memcpy(img.plane(0) + off, r, count * sizeof(float));
    std::memcpy(img.plane(1) + off, g, count * sizeof(float));
    std::memcpy(img.plane(2) + off, b, count * sizeof(float));
    if (also) also(y0, n, r, g, b);
  });
  p->image = std::move(img);
  p->read = true;
}

PhotometryPass read_probe_measured(Probe* p) {
  PhotometryPass pass(*p->layout, p->weights);
  read_probe(p, [&](int y0, int n, const float* r, const float* g, const float* b) { pass.add_rows(y0, n, r, g, b); });
  return pass;
}

void stream_probe(Probe* p, const StripFn& fn) {
  if (!p->progress) {
    for_each_strip(*p->stream, fn);
    return;
  }
  ProgressCounter rows(p->progress, p->progress_label, "rows", p->stream->height());
  rows.advance(p->stream->next_row());
  for_each_strip(*p->stream, [&](int y0, int n, const float* r, const float* g, const float* b) {
    fn(y0, n, r, g, b);
    rows.advance(n);
  });
}

void settle_nits(Probe* p, const ProbeOptions& o, double horizontal_units, const Diagnostics& diag) {
  NitsChoice c;
  try {
    c = choose_nits(p->meta, o.nits_per_unit, o.calibrate_lux, horizontal_units);
  } catch (const DataError& e) {
    throw DataError(p->path, e.what());
  }
  if (p->lights) {
    LightsDocument& doc = *p->lights;
    // The options and our own attribute decide; below them the document beats the file's hints.
    const bool decided = c.rule == "option" || c.rule == "calibrate-lux" || c.rule == "file-probe:nitsPerUnit";
    if (!decided) {
      c.nits_per_unit = doc.probe.nits_per_unit;
      c.rule = "lights-document";
    } else if (std::fabs(doc.probe.nits_per_unit / c.nits_per_unit - 1.0) > kSameNits) {
      // The lights keep their lux: their pixel-unit irradiance is re-expressed in the map's units.
      const double scale = doc.probe.nits_per_unit / c.nits_per_unit;
      diag.warn("\"" + p->lights_name + "\": nits per unit " + format_sig(doc.probe.nits_per_unit, 6) +
                " differs from the probe's " + format_sig(c.nits_per_unit, 6) + " (" + c.rule +
                "): lights rescaled to the probe's units");
      for (Light& l : doc.lights)
        for (double& v : l.rgb_irradiance) v *= scale;
      doc.probe.nits_per_unit = c.nits_per_unit;
      doc.probe.nits_rule = c.rule;
    }
  }
  p->nits = c;
}

void stamp(const Probe& p, ImageMeta* out) {
  out->layout = std::string(layout_name(p.layout->kind()));
  out->orientation_deg = p.orientation_deg;
  out->nits_per_unit = p.nits.nits_per_unit;
}

void report_census(const std::string& path, const PixelCensus& c, const ImageMeta& meta, const Diagnostics& diag) {
  if (c.negative > 0)
    diag.warn("\"" + path + "\": " + std::to_string(c.negative) + " negative channel values set to 0, the first at pixel (" +
              std::to_string(c.first_negative_x) + ", " + std::to_string(c.first_negative_y) + ")");
  if (c.nan + c.inf > 0)
    diag.warn("\"" + path + "\": " + std::to_string(c.nan + c.inf) +
              " NaN/Inf channel values set to 0 (--nan zero), the first at pixel (" + std::to_string(c.first_bad_x) +
              ", " + std::to_string(c.first_bad_y) + ")");
  if (meta.alpha_ignored) diag.warn("\"" + path + "\": alpha channel ignored");
}

LightsProbe lights_probe_block(const Probe& p, const std::string& file) {
  LightsProbe b;
  if (p.lights) b = p.lights->probe;  // keeps the keys we do not model
  b.file = file;
  b.layout = std::string(layout_name(p.layout->kind()));
  b.width = p.width();
  b.height = p.height();
  b.nits_per_unit = p.nits.nits_per_unit;
  b.nits_rule = p.nits.rule;
  b.orientation_deg = p.orientation_deg;
  return b;
}

}  // namespace probe
