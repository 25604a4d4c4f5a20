// probe-convert: HDRShop's panoramic transformations for our layouts, energy-conserving
// resampling and rotation, colour-space conversion and previews (man/probe-convert.pod).
#include "tool.h"

#include "probe/colour/colorspace.h"
#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/photometry/photometry.h"
#include "probe/colour/preview.h"
#include "probe/core/resample.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace {

using namespace probe;

struct Options {
  cli::CommonOptions common;
  std::string input;
  std::string output;
  std::optional<std::string> to;
  std::optional<int> width;
  double rotate_deg = 0.0;
  std::optional<std::string> colorspace_out;
  double preview_exposure = 0.0;
  bool preview_auto = false;
  bool float_out = false;
  std::string compression = "zip";
  bool in_place = false;
};

// Wraps an angle into (−180°, 180°].
double wrap_deg(double a) {
  a = std::fmod(a, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

// Output size: --width W (height from the layout's aspect), else the input's angular resolution.
void output_size(const Options& o, const Layout& in, LayoutKind to, int* w, int* h) {
  int latlong_width = 0;
  switch (in.kind()) {
    case LayoutKind::kLatLong: latlong_width = in.width(); break;
    case LayoutKind::kMirrorBall: case LayoutKind::kAngular: case LayoutKind::kEqualArea: latlong_width = 2 * in.width(); break;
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

int convert(const Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  if (!std::isfinite(o.rotate_deg) || !std::isfinite(o.preview_exposure))
    throw UsageError("--rotate-deg and --preview-exposure must be finite numbers");
  if (o.output != "-" && same_file(o.input, o.output) && !o.in_place)
    throw UsageError("output is the input file; add --in-place to overwrite it", o.output);
  const std::string out_ext = o.output == "-" ? "exr" : extension_of(o.output);
  const bool preview = out_ext == "png" || out_ext == "jpg" || out_ext == "jpeg";
  if (preview && (o.colorspace_out || o.float_out))
    throw UsageError("a preview is display-referred: --colorspace-out and --float do not apply", o.output);
  AtomicOutput out(o.output);  // fails now (73) rather than after the work

  PixelCensus census;
  Image img = read_image(o.input, c.read_options(), &census);
  cli::report_census(o.input, census, img.meta);
  const Layout in_layout = c.resolve_layout(o.input, img.width(), img.height(), img.meta.layout);
  const double orientation = c.resolve_orientation(img.meta);
  std::string weights_source;
  const auto weights = probe_luminance_weights(img.meta, c.colorspace, &weights_source);
  const PhotometryPass before = measure(img, in_layout, weights);
  NitsChoice nits;
  try {
    nits = choose_nits(img.meta, c.nits_per_unit, c.calibrate_lux, before.horizontal_up());
  } catch (const DataError& e) {
    throw DataError(o.input, e.what());
  }

  const std::string colorspace_in =
      c.colorspace ? *c.colorspace : img.meta.colorspace.value_or("lin_rec709");
  const LayoutKind to = o.to ? parse_layout(*o.to) : in_layout.kind();
  int ow = 0, oh = 0;
  if (!o.to && !o.width) {
    ow = in_layout.width();
    oh = in_layout.height();
  } else {
    output_size(o, in_layout, to, &ow, &oh);
    cli::check_output_size(ow, oh, "--width");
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
    ro.threads = c.threads;
    result = resample(img, in_layout, out_layout, ro);
  }
  result.meta.layout = std::string(layout_name(to));
  result.meta.orientation_deg = wrap_deg(orientation + o.rotate_deg);
  result.meta.nits_per_unit = nits.nits_per_unit;
  const PhotometryPass after = measure(result, out_layout, weights);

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
  for (const auto& n : notes) cli::note("\"" + o.output + "\": " + n);

  const double k = nits.nits_per_unit;
  const double e_in = before.horizontal_up() * k, e_out = after.horizontal_up() * k;
  const double energy_ratio = before.luminance_integral() > 0
                                  ? after.luminance_integral() / before.luminance_integral() : 1.0;
  if (c.json) {
    nlohmann::ordered_json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["input_layout"] = std::string(layout_name(in_layout.kind()));
    j["input_width"] = in_layout.width();
    j["input_height"] = in_layout.height();
    j["output_layout"] = std::string(layout_name(to));
    j["output_width"] = ow;
    j["output_height"] = oh;
    j["orientation_deg"] = *result.meta.orientation_deg;
    j["nits_per_unit"] = k;
    j["nits_rule"] = nits.rule;
    j["luminance_weights_source"] = weights_source;
    j["horizontal_illuminance_lux_in"] = e_in;
    j["horizontal_illuminance_lux_out"] = e_out;
    j["energy_ratio_out_in"] = energy_ratio;
    std::cout << json_text(j) << "\n";
  } else {
    const double change = (e_in > 0 ? e_out / e_in - 1.0 : 0.0) * 100.0;  // per cent, signed
    std::cout << o.input << " (" << layout_name(in_layout.kind()) << " " << in_layout.width() << "x"
              << in_layout.height() << ") -> " << o.output << " (" << layout_name(to) << " " << ow << "x"
              << oh << ")\n"
              << "  horizontal illuminance " << cli::num(e_in, 6) << " lx in, " << cli::num(e_out, 6)
              << " lx out (" << (change >= 0 ? "+" : "") << cli::num(change, 3) << " %)\n"
              << "  nits per unit " << cli::num(k, 6) << " (" << nits.rule << "), orientation "
              << cli::num(*result.meta.orientation_deg, 6) << " deg\n";
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Convert a light probe between layouts, sizes, rotations and colour spaces, "
               "conserving its energy; write previews.",
               "probe-convert"};
  app.add_option("input", o.input, "Input probe (EXR, HDR, PFM, TIFF, ...; - for stdin)")->required();
  app.add_option("-o,--output", o.output, "Output file (.exr, .hdr, .pfm, .tif; .png/.jpg for a preview; - for stdout)")
      ->required();
  app.add_option("--to", o.to, "Output layout (default: the input's)");
  app.add_option("--width", o.width, "Output width in pixels (height follows the layout)");
  app.add_option("--rotate-deg", o.rotate_deg,
                 "Turn the probe about the vertical axis: the output centre shows the input's map azimuth A");
  app.add_option("--colorspace-out", o.colorspace_out, "Convert pixels to this OpenColorIO colour space");
  app.add_option("--preview-exposure", o.preview_exposure, "Preview exposure in stops (EV)")
      ->capture_default_str();
  app.add_flag("--preview-auto-exposure", o.preview_auto, "Preview: expose the median luminance as mid-grey");
  app.add_flag("--float", o.float_out, "EXR: 32-bit float channels (default half, float if values exceed it)");
  app.add_option("--compression", o.compression,
                 "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab")
      ->capture_default_str();
  app.add_flag("--in-place", o.in_place, "Allow the output to be the input file");
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  return cli::run(app, argc, argv, [&] { return convert(o); });
}
