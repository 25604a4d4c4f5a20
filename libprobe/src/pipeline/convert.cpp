// probe-convert's pipeline (probe/pipeline/convert.h).
#include "probe/pipeline/convert.h"

#include "probe/colour/colorspace.h"
#include "probe/colour/preview.h"
#include "probe/core/error.h"
#include "probe/core/limits.h"
#include "probe/core/number_format.h"
#include "probe/core/resample.h"
#include "probe/photometry/photometry.h"

#include <cmath>
#include <ostream>

namespace probe {
namespace {

// Wraps an angle into (−180°, 180°].
double wrap_deg(double a) {
  a = std::fmod(a, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

// Output size: --width W (height from the layout's aspect), else the input's angular resolution.
void output_size(const ConvertJob& o, const Layout& in, LayoutKind to, int* w, int* h) {
  int latlong_width = 0;
  switch (in.kind()) {
    case LayoutKind::kLatLong: latlong_width = in.width(); break;
    case LayoutKind::kMirrorBall: case LayoutKind::kAngular: case LayoutKind::kEqualArea:
      latlong_width = 2 * in.width();
      break;
    default: latlong_width = 4 * in.face_size(); break;
  }
  default_size(to, latlong_width, w, h);
  if (o.width) {
    if (*o.width < 1) throw UsageError("--width must be positive");
    const double aspect = static_cast<double>(*h) / *w;
    *w = *o.width;
    *h = static_cast<int>(std::lround(*o.width * aspect));
  }
}

}  // namespace

ConvertResult run_convert(const ConvertJob& o, const Diagnostics& diag) {
  if (!std::isfinite(o.rotate_deg) || !std::isfinite(o.preview_exposure))
    throw UsageError("--rotate-deg and --preview-exposure must be finite numbers");
  if (o.output != "-" && same_file(o.input, o.output) && !o.in_place)
    throw UsageError("output is the input file; add --in-place to overwrite it", o.output);
  const std::string out_ext = o.output == "-" ? "exr" : extension_of(o.output);
  const bool preview = out_ext == "png" || out_ext == "jpg" || out_ext == "jpeg";
  if (preview && (o.colorspace_out || o.float_out))
    throw UsageError("a preview is display-referred: --colorspace-out and --float do not apply", o.output);
  AtomicOutput out(o.output);  // fails now (73) rather than after the work

  ConvertResult r{open_probe(o.input, o.probe), {}, {}, {}, 0, 0, 0};
  Probe& p = r.probe;
  const PhotometryPass before = read_probe_measured(&p);
  Image& img = p.image;
  report_census(o.input, p.stream->census(), img.meta, diag);
  const Layout& in_layout = *p.layout;
  const double orientation = p.orientation_deg;
  const auto& weights = p.weights;
  settle_nits(&p, o.probe, before.horizontal_up(), diag);
  const NitsChoice& nits = p.nits;

  const std::string colorspace_in =
      o.probe.colorspace ? *o.probe.colorspace : img.meta.colorspace.value_or("lin_rec709");
  const LayoutKind to = o.to ? parse_layout(*o.to) : in_layout.kind();
  r.to = to;
  int& ow = r.width;
  int& oh = r.height;
  if (!o.to && !o.width) {
    ow = in_layout.width();
    oh = in_layout.height();
  } else {
    output_size(o, in_layout, to, &ow, &oh);
    check_output_size(ow, oh, "--width");
  }
  Layout out_layout = [&] {
    try {
      return Layout(to, ow, oh);
    } catch (const DataError& e) {
      throw UsageError(std::string("--width: ") + e.what());
    }
  }();
  Image result;
  const bool same_geometry = to == in_layout.kind() && ow == img.width() && oh == img.height();
  if (same_geometry && o.rotate_deg == 0.0) {
    result = std::move(img);
  } else {
    ResampleOptions ro;
    ro.rotation = rotation_about_up(o.rotate_deg);
    ro.threads = o.threads;
    result = resample(img, in_layout, out_layout, ro);
  }
  result.meta.layout = std::string(layout_name(to));
  result.meta.orientation_deg = wrap_deg(orientation + o.rotate_deg);
  result.meta.nits_per_unit = nits.nits_per_unit;
  const PhotometryPass after = measure(result, out_layout, weights);
  r.orientation_out_deg = *result.meta.orientation_deg;

  std::vector<std::string> notes;
  if (preview) {
    PreviewOptions po;
    po.exposure_ev = o.preview_exposure;
    po.auto_exposure = o.preview_auto;
    po.colorspace = colorspace_in;
    out.write([&](const std::string& temp) { write_preview(temp, result, po); });
  } else {
    if (o.colorspace_out) {
      convert_colorspace(result, colorspace_in, *o.colorspace_out);
      result.meta.colorspace = *o.colorspace_out;
      result.meta.chromaticities = chromaticities_of(*o.colorspace_out);
    }
    WriteOptions wo;
    wo.half = !o.float_out;
    wo.compression = o.compression;
    notes = write_image(out, result, wo);
  }
  out.commit();
  for (const auto& n : notes) diag.note("\"" + o.output + "\": " + n);

  const double k = nits.nits_per_unit;
  r.horizontal_lux_in = before.horizontal_up() * k;
  r.horizontal_lux_out = after.horizontal_up() * k;
  r.energy_ratio = before.luminance_integral() > 0 ? after.luminance_integral() / before.luminance_integral() : 1.0;
  return r;
}

ReportJson convert_json(const ConvertJob& o, const ConvertResult& r) {
  ReportJson j;
  j["input"] = o.input;
  j["output"] = o.output;
  j["input_layout"] = std::string(layout_name(r.probe.layout->kind()));
  j["input_width"] = r.probe.layout->width();
  j["input_height"] = r.probe.layout->height();
  j["output_layout"] = std::string(layout_name(r.to));
  j["output_width"] = r.width;
  j["output_height"] = r.height;
  j["orientation_deg"] = r.orientation_out_deg;
  j["nits_per_unit"] = r.probe.nits_per_unit();
  j["nits_rule"] = r.probe.nits.rule;
  j["luminance_weights_source"] = r.probe.weights_source;
  j["horizontal_illuminance_lux_in"] = r.horizontal_lux_in;
  j["horizontal_illuminance_lux_out"] = r.horizontal_lux_out;
  j["energy_ratio_out_in"] = r.energy_ratio;
  return j;
}

void print_convert(std::ostream& os, const ConvertJob& o, const ConvertResult& r) {
  const Layout& in = *r.probe.layout;
  const double change = (r.horizontal_lux_in > 0 ? r.horizontal_lux_out / r.horizontal_lux_in - 1.0 : 0.0) * 100.0;
  os << o.input << " (" << layout_name(in.kind()) << " " << in.width() << "x" << in.height() << ") -> " << o.output << " ("
     << layout_name(r.to) << " " << r.width << "x" << r.height << ")\n"
     << "  horizontal illuminance " << format_sig(r.horizontal_lux_in, 6) << " lx in, "
     << format_sig(r.horizontal_lux_out, 6) << " lx out (" << (change >= 0 ? "+" : "") << format_sig(change, 3) << " %)\n"
     << "  nits per unit " << format_sig(r.probe.nits_per_unit(), 6) << " (" << r.probe.nits.rule << "), orientation "
     << format_sig(r.orientation_out_deg, 6) << " deg\n";
}

}  // namespace probe
