// probe-sun-extract: find the sun and other bright sources of a probe, cut them down to the
// surrounding sky and replace them by directional lights of equal illuminance
// (man/probe-sun-extract.pod; the method is in probe/sun/extract.h).
#include "tool.h"

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/sun/extract.h"
#include "probe/core/json_text.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/photometry/range.h"
#include "probe/version.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

namespace {

using namespace probe;
using json = nlohmann::ordered_json;
using cli::num;
using cli::round6;

struct Options {
  cli::CommonOptions common;
  std::string input;
  std::string output;
  std::string lights_out;
  ExtractOptions extract;
  std::optional<double> peak_nits, min_nits, radius_deg;
  bool float_out = false;
  std::optional<std::string> compression;
  int plateau_pixels = 4;
};

// Reads the probe into memory while probe-range's analysis (clipping detection, the horizontal
// integral --calibrate-lux needs) and the luminance map run on the same strips, as they arrive.
Image read_with_analysis(CheckedSource& src, const Layout& layout, const std::array<double, 3>& weights,
                         RangeAnalysis* analysis, LuminanceMap* map) {
  Image img = Image::uninitialized(src.width(), src.height());
  img.meta = src.meta();
  const std::size_t w = static_cast<std::size_t>(src.width());
  for_each_strip(src, [&](int y0, int n, const float* r, const float* g, const float* b) {
    const std::size_t off = static_cast<std::size_t>(y0) * w, count = static_cast<std::size_t>(n) * w;
    std::memcpy(img.plane(0) + off, r, count * sizeof(float));
    std::memcpy(img.plane(1) + off, g, count * sizeof(float));
    std::memcpy(img.plane(2) + off, b, count * sizeof(float));
    analysis->add_rows(y0, n, r, g, b);
    luminance_rows(layout, weights, y0, n, r, g, b, map);
  });
  return img;
}

json light_summary_json(const CutSource& c) {
  json j;
  j["kind"] = c.light.kind;
  j["azimuth_deg"] = round6(c.light.azimuth_deg);
  j["elevation_deg"] = round6(c.light.elevation_deg);
  j["illuminance_lux"] = round6(c.light.illuminance_lux);
  j["horizontal_illuminance_lux"] = round6(c.light.horizontal_illuminance_lux());
  j["pixels"] = c.light.pixels;
  j["angular_radius_deg"] = round6(c.light.angular_radius_deg);
  j["spread_deg"] = round6(c.spread_deg);
  j["peak_nits"] = round6(c.light.peak_nits);
  j["saturated"] = c.light.saturated;
  j["saturation"] = c.light.extra.value("saturation", "");
  j["kind_reason"] = c.light.extra.value("kind_reason", "");
  return j;
}

int run_extract(Options& o) {
  cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  if (o.output.empty() && o.lights_out.empty())
    cli::note("neither -o nor --lights-out: reporting only");
  if (o.output == "-" && o.lights_out == "-")
    throw UsageError("-o - and --lights-out - cannot both use standard output");
  if (!o.output.empty() && o.output != "-" && same_file(o.input, o.output))
    throw UsageError("output is the input file; write the cut map elsewhere", o.output);
  ExtractOptions& e = o.extract;
  e.peak_nits = o.peak_nits;
  e.min_nits = o.min_nits;
  e.radius_deg = o.radius_deg;
  for (double v : {e.peak_factor, e.min_factor})
    if (!(v > 1.0) || !std::isfinite(v)) throw UsageError("--peak-factor and --min-factor must be finite and > 1");
  if (e.min_factor >= e.peak_factor && !e.peak_nits && !e.min_nits)
    throw UsageError("--min-factor must be below --peak-factor");
  if (e.peak_nits && e.min_nits && *e.min_nits >= *e.peak_nits)
    throw UsageError("--min-nits must be below --peak-nits");
  for (const auto& v : {e.peak_nits, e.min_nits})
    if (v && !(*v > 0.0 && std::isfinite(*v))) throw UsageError("--peak-nits and --min-nits must be positive");
  if (e.radius_deg && !(*e.radius_deg > 0.0 && *e.radius_deg <= 90.0))
    throw UsageError("--radius-deg must be within (0, 90]");
  if (!(e.min_illuminance_lux >= 0.0) || !std::isfinite(e.min_illuminance_lux))
    throw UsageError("--min-illuminance-lux must be a non-negative number");
  e.threads = c.threads;
  // Both outputs are created now, so an unwritable target fails (73) before the work.
  OutputSet outputs;
  AtomicOutput* image_out = outputs.add(o.output, "-o");
  AtomicOutput* lights_out = outputs.add(o.lights_out, "--lights-out");

  auto src = open_image(o.input, c.read_options());
  const Layout layout = c.resolve_layout(o.input, src->width(), src->height(), src->meta().layout);
  std::string weights_source;
  const auto weights = probe_luminance_weights(src->meta(), c.colorspace, &weights_source);
  const bool half_source = src->meta().pixel_type == "half";
  RangeAnalysis analysis(layout, weights, o.plateau_pixels, half_source, /*statistics=*/false);
  LuminanceMap map;
  Image img = read_with_analysis(*src, layout, weights, &analysis, &map);
  cli::report_census(o.input, src->census(), img.meta);
  NitsChoice nits;
  try {
    nits = choose_nits(img.meta, c.nits_per_unit, c.calibrate_lux, analysis.horizontal_units());
  } catch (const DataError& err) {
    throw DataError(o.input, err.what());
  }
  const RangeResult range = analysis.finish(nits.nits_per_unit);
  e.nits_per_unit = nits.nits_per_unit;
  const double orientation = c.resolve_orientation(img.meta);

  const ExtractResult res = extract_sources(&img, layout, weights, range.defects, e, image_out != nullptr, &map);

  LightsDocument doc;
  doc.probe.file = o.output.empty() || o.output == "-" ? o.input : o.output;
  doc.probe.layout = std::string(layout_name(layout.kind()));
  doc.probe.width = layout.width();
  doc.probe.height = layout.height();
  doc.probe.nits_per_unit = nits.nits_per_unit;
  doc.probe.nits_rule = nits.rule;
  doc.probe.orientation_deg = orientation;
  for (const auto& s : res.sources) doc.lights.push_back(s.light);
  doc.sky_horizontal_lux = res.sky_horizontal_lux_after;
  json details;
  details["source"] = o.input;
  details["sources_found"] = res.regions_found;
  details["lights"] = res.sources.size();
  details["sources_policy"] = e.sources == SourcePolicy::kAll ? "all" : "compact";
  details["sky_horizontal_lux_before"] = round6(res.sky_horizontal_lux_before);
  if (res.sun_sky_ratio > 0.0) details["sun_sky_ratio"] = round6(res.sun_sky_ratio);
  doc.append_history("probe-sun-extract", cli::command_line(), details);

  // How the cut map was written: "patched" (the input's chunks copied, the cut ones re-encoded),
  // "whole" (with why), or "none" (no -o).
  struct {
    std::string mode = "none", reason, compression;
  } write;
  if (image_out) {
    img.meta.layout = std::string(layout_name(layout.kind()));
    img.meta.orientation_deg = orientation;
    img.meta.nits_per_unit = nits.nits_per_unit;
    img.meta.lights_json = dump_lights(doc);
    // Why patch: an EXR input written with its own compression and precision needs only the
    // chunks holding cut pixels re-encoded; the rest is copied compressed (16k: a file copy
    // instead of seconds of compression), and every untouched pixel and attribute stays as it was.
    const bool exr_out = o.output == "-" || extension_of(o.output) == "exr";
    if (!exr_out) write.reason = "the output is not EXR";
    else if (o.input == "-") write.reason = "the input is standard input";
    else if (img.meta.format != "openexr") write.reason = "the input is not EXR";
    else if (o.float_out) write.reason = "--float";
    else if (o.compression) write.reason = "--compression";
    else {
      std::vector<int> rows;
      for (const auto& s : res.sources)
        for (auto p : s.pixels) rows.push_back(static_cast<int>(p / layout.width()));
      bool patched = false;
      image_out->write([&](const std::string& temp) { patched = write_exr_patched(temp, o.input, img, rows, &write.reason); });
      if (patched) {
        write.mode = "patched";
        write.compression = img.meta.compression;
        cli::note("\"" + o.output + "\": the input's chunks copied, only those with cut pixels re-encoded");
      }
    }
    if (write.mode != "patched") {
      write.mode = "whole";
      WriteOptions wo;
      // Why the input's precision by default: the cut map is the probe minus a few pixels;
      // writing a float input as half would lose more than the cut changes.
      wo.half = !o.float_out && img.meta.pixel_type != "float";
      // Why not a lossy input's compression: it would change every pixel the cut left alone
      // and round the cut ones, so the map would no longer balance the lights' energy.
      wo.compression = o.compression.value_or(exr_rewrite_compression(img.meta));
      if (exr_out) {
        write.compression = wo.compression;
        cli::note("\"" + o.output + "\": the whole image written (" + write.reason + ")");
      }
      if (exr_out && !o.compression && img.meta.format == "openexr" && wo.compression != img.meta.compression)
        cli::note("\"" + o.output + "\": written with " + wo.compression + ", not the input's lossy " +
                  img.meta.compression + " (--compression " + img.meta.compression + " keeps it)");
      for (const auto& n : write_image(*image_out, img, wo)) cli::note("\"" + o.output + "\": " + n);
    }
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();  // the image first: the lights name it

  const double k = nits.nits_per_unit;
  const bool stdout_taken = o.output == "-" || o.lights_out == "-";
  if (c.json) {
    json j;
    j["file"] = o.input;
    j["output"] = o.output;
    j["lights_out"] = o.lights_out;
    j["output_write"] = write.mode;
    j["output_write_reason"] = write.mode == "whole" ? write.reason : "";
    j["output_compression"] = write.compression;
    j["layout"] = doc.probe.layout;
    j["width"] = layout.width();
    j["height"] = layout.height();
    j["nits_per_unit"] = round6(k);
    j["nits_rule"] = nits.rule;
    j["luminance_weights_source"] = weights_source;
    j["orientation_deg"] = orientation;
    j["clipped"] = range.defects.clipped();
    j["sources_found"] = res.regions_found;
    j["sources_policy"] = e.sources == SourcePolicy::kAll ? "all" : "compact";
    json lights = json::array();
    for (const auto& s : res.sources) {
      json l = light_summary_json(s);
      l["compass_azimuth_deg"] = round6(std::fmod(s.light.azimuth_deg + orientation + 720.0, 360.0));
      lights.push_back(l);
    }
    j["lights"] = lights;
    j["horizontal_illuminance_lux"] = {{"original", round6(res.sky_horizontal_lux_before)},
                                       {"sky", round6(res.sky_horizontal_lux_after)},
                                       {"lights", round6(res.lights_horizontal_lux)},
                                       {"total", round6(res.sky_horizontal_lux_after + res.lights_horizontal_lux)}};
    j["sun_sky_ratio"] = round6(res.sun_sky_ratio);
    json segs = json::array();
    for (std::size_t n = 0; n < res.segments.size(); ++n) {
      const Segment& g = res.segments[n];
      if (!g.searched) continue;
      segs.push_back({{"azimuth_deg", {g.azimuth_min_deg, g.azimuth_max_deg}},
                      {"elevation_deg", {g.elevation_min_deg, g.elevation_max_deg}},
                      {"mean_nits", round6(g.mean_nits)},
                      {"level_nits", round6(g.level_nits)},
                      {"peak_threshold_nits", round6(g.peak_threshold_nits)},
                      {"min_nits", round6(g.min_nits)},
                      {"radius_deg", round6(g.radius_deg)}});
    }
    j["segments"] = segs;
    (stdout_taken ? std::cerr : std::cout) << json_text(j) << "\n";
    return kExitOk;
  }
  if (stdout_taken && c.quiet) return kExitOk;  // the summary is a diagnostic then
  std::ostream& os = stdout_taken ? std::cerr : std::cout;
  os << o.input << " (" << doc.probe.layout << " " << layout.width() << "x" << layout.height() << ", "
     << num(k, 6) << " cd/m² per unit: " << nits.rule << ", orientation " << num(orientation, 6) << "°)\n";
  if (res.sources.empty() && res.regions_found == 0) {
    os << "  no source above the thresholds\n";
  } else if (res.sources.empty()) {
    os << "  no light: " << res.regions_found << " source" << (res.regions_found == 1 ? "" : "s")
       << " found, all left in the map (extended, weak or beyond --max-lights; --all-sources makes every source a light)\n";
  } else {
    os << "  " << res.sources.size() << " light" << (res.sources.size() == 1 ? "" : "s") << " of "
       << res.regions_found << " sources found:\n";
    int n = 0;
    for (const auto& s : res.sources) {
      const Light& l = s.light;
      os << "  " << ++n << ". " << l.kind << ": azimuth " << num(l.azimuth_deg, 5) << "° (compass "
         << num(std::fmod(l.azimuth_deg + orientation + 720.0, 360.0), 5) << "°), elevation "
         << num(l.elevation_deg, 5) << "°, " << num(l.illuminance_lux, 6) << " lx normal, "
         << num(l.horizontal_illuminance_lux(), 6) << " lx horizontal, " << l.pixels << " px, radius "
         << num(l.angular_radius_deg, 3) << "°, peak " << num(l.peak_nits, 4) << " cd/m²"
         << (l.saturated ? ", saturated" : "") << "\n"
         << "     " << l.extra.value("kind_reason", "") << "\n";
    }
  }
  os << "  horizontal illuminance: original " << num(res.sky_horizontal_lux_before, 6) << " lx = cut sky "
     << num(res.sky_horizontal_lux_after, 6) << " + lights " << num(res.lights_horizontal_lux, 6) << " lx\n";
  if (res.sun_sky_ratio > 0.0)
    os << "  sun : sky horizontal illuminance 1 : " << num(1.0 / res.sun_sky_ratio, 3) << " (ratio "
       << num(res.sun_sky_ratio, 3) << ")\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Find the sun and other bright sources of a light probe, cut them down to the surrounding sky "
               "and replace them by directional lights of equal illuminance.",
               "probe-sun-extract"};
  app.add_option("input", o.input, "Input probe (EXR, HDR, PFM, TIFF, ...; - for stdin)")->required();
  app.add_option("-o,--output", o.output, "The cut probe (.exr, .hdr, .pfm, .tif; - for stdout)");
  app.add_option("--lights-out", o.lights_out, "The lights document (probe-lights/1 JSON; - for stdout)");
  ExtractOptions& e = o.extract;
  auto* pf = app.add_option("--peak-factor", e.peak_factor, "Peak threshold: this times the segment's sky level")
                 ->capture_default_str();
  auto* pn = app.add_option("--peak-nits", o.peak_nits, "Peak threshold in cd/m² (instead of --peak-factor)");
  pn->excludes(pf);
  auto* mf = app.add_option("--min-factor", e.min_factor,
                            "Least luminance of a source pixel: this times the segment's sky level")
                 ->capture_default_str();
  auto* mn = app.add_option("--min-nits", o.min_nits, "Least luminance of a source pixel in cd/m² (instead of --min-factor)");
  mn->excludes(mf);
  auto* rd = app.add_option("--radius-deg", o.radius_deg, "Maximum source radius in degrees (instead of the formula)");
  app.add_option("--radius-base-deg", e.radius_base_deg, "R0 of the radius formula (degrees)")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str()
      ->excludes(rd);
  app.add_option("--radius-max-deg", e.radius_max_deg, "Rmax of the radius formula (degrees)")
      ->check(CLI::Range(0.01, 90.0))
      ->capture_default_str()
      ->excludes(rd);
  app.add_option("--max-lights", e.max_lights, "Keep at most N lights, the strongest; the rest stay in the map")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--min-illuminance-lux", e.min_illuminance_lux,
                 "Leave sources weaker than this (normal illuminance, lx) in the map")
      ->capture_default_str();
  app.add_flag_callback("--all-sources", [&e] { e.sources = SourcePolicy::kAll; },
                        "Every source found becomes a light (the paper's method), not only the sun and compact, strong ones");
  app.add_option("--min-share", e.min_share,
                 "Leave compact sources other than the sun in the map below this fraction of the cut sky's horizontal illuminance")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--lower-hemisphere", e.lower_hemisphere, "Also extract sources below the horizon");
  app.add_option("--plateau-pixels", o.plateau_pixels,
                 "Pixels within one half-float step of the maximum that make a clipping plateau")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--float", o.float_out, "EXR: 32-bit float channels (default: the input's precision)");
  app.add_option("--compression", o.compression,
                 "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab (default: the input's when "
                 "lossless, else zip)");
  cli::add_common_options(app, o.common,
                          cli::kIoOptions | cli::kProbeOptions | cli::kPhotometryOptions | cli::kReportOptions);
  return cli::run(app, argc, argv, [&] { return run_extract(o); });
}
