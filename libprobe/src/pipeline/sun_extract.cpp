// probe-sun-extract's pipeline (probe/pipeline/sun_extract.h).
#include "probe/pipeline/sun_extract.h"

#include "probe/core/error.h"
#include "probe/core/number_format.h"
#include "probe/io/image_io.h"
#include "probe/pipeline/range.h"

#include <cmath>
#include <optional>
#include <ostream>

namespace probe {
namespace {

void check_job(const SunExtractJob& job, const Diagnostics& diag) {
  if (job.output.empty() && job.lights_out.empty() && job.qa_tsv.empty())
    diag.note("neither -o nor --lights-out: reporting only");
  if ((job.output == "-") + (job.lights_out == "-") + (job.qa_tsv == "-") > 1)
    throw UsageError("only one of -o, --lights-out and --qa-tsv can use standard output");
  if (!job.output.empty() && job.output != "-" && same_file(job.input, job.output))
    throw UsageError("output is the input file; write the cut map elsewhere", job.output);
  const ExtractOptions& e = job.extract;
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
}

std::string policy_name(const ExtractOptions& e) { return e.sources == SourcePolicy::kAll ? "all" : "compact"; }

ReportJson light_summary_json(const CutSource& c, double orientation) {
  ReportJson j;
  j["kind"] = c.light.kind;
  j["azimuth_deg"] = round_sig6(c.light.azimuth_deg);
  j["elevation_deg"] = round_sig6(c.light.elevation_deg);
  j["illuminance_lux"] = round_sig6(c.light.illuminance_lux);
  j["horizontal_illuminance_lux"] = round_sig6(c.light.horizontal_illuminance_lux());
  j["pixels"] = c.light.pixels;
  j["angular_radius_deg"] = round_sig6(c.light.angular_radius_deg);
  j["spread_deg"] = round_sig6(c.spread_deg);
  j["peak_nits"] = round_sig6(c.light.peak_nits);
  j["saturated"] = c.light.saturated;
  j["saturation"] = c.light.extra.value("saturation", "");
  j["kind_reason"] = c.light.extra.value("kind_reason", "");
  j["compass_azimuth_deg"] = round_sig6(compass_azimuth_deg(c.light.azimuth_deg, orientation));
  return j;
}

}  // namespace

SunExtractResult run_sun_extract(const SunExtractJob& job, const Diagnostics& diag) {
  check_job(job, diag);
  ExtractOptions e = job.extract;
  // Every output is created now, so an unwritable target fails (73) before the work.
  OutputSet outputs;
  AtomicOutput* qa_out = outputs.add(job.qa_tsv, "--qa-tsv");
  AtomicOutput* image_out = outputs.add(job.output, "-o");
  AtomicOutput* lights_out = outputs.add(job.lights_out, "--lights-out");

  std::optional<Probe> opened;
  std::optional<RangeAnalysis> analysis;
  std::optional<SourceMapBuilder> builder;
  try {
    opened.emplace(open_probe(job.input, job.probe));
    Probe& p = *opened;
    // The range analysis (clipping, the horizontal integral --calibrate-lux needs; with
    // --qa-tsv its statistics too) and the luminance map run on the strips as they arrive.
    const bool half_source = p.meta.pixel_type == "half";
    analysis.emplace(*p.layout, p.weights, job.plateau_pixels, half_source, /*statistics=*/qa_out != nullptr);
    // Lat-long: only the tiles around bright pixels (SourceMapBuilder); when they fall short
    // the extraction makes the whole map from the image.
    builder.emplace(*p.layout, p.weights, /*chroma=*/false);
    // The statistics, the defects and the map: a task each, on the cores there are.
    analysis->set_threads(job.extract.threads);
    read_probe(&p, [&](int y0, int n, const float* rr, const float* g, const float* b) {
      analysis->add_rows(y0, n, rr, g, b, [&] { builder->add_rows(y0, n, rr, g, b); });
    });
  } catch (const Error& err) {
    // The QA row of a file that cannot be read says so, as probe-range's does.
    if (qa_out) {
      write_text(*qa_out, range_tsv_header() + range_tsv_error_line(job.input, err.what()));
      qa_out->commit();
    }
    throw;
  }
  SunExtractResult r{std::move(*opened), {}, {}, {}, {}};
  Probe& p = r.probe;
  const LuminanceMap map = builder->finish();
  builder.reset();
  report_census(p.path, p.stream->census(), p.image.meta, diag);
  settle_nits(&p, job.probe, analysis->horizontal_units(), diag);
  r.range = analysis->finish(p.nits_per_unit());
  e.nits_per_unit = p.nits_per_unit();

  r.extract = extract_sources(&p.image, *p.layout, p.weights, r.range.defects, e, image_out != nullptr, &map);
  const ExtractResult& res = r.extract;

  LightsDocument& doc = r.doc;
  doc.probe = lights_probe_block(p, job.output.empty() || job.output == "-" ? job.input : job.output);
  for (const auto& s : res.sources) doc.lights.push_back(s.light);
  doc.sky_horizontal_lux = res.sky_horizontal_lux_after;
  ReportJson details;
  details["source"] = job.input;
  details["sources_found"] = res.regions_found;
  details["lights"] = res.sources.size();
  details["sources_policy"] = policy_name(e);
  details["sky_horizontal_lux_before"] = round_sig6(res.sky_horizontal_lux_before);
  if (res.sun_sky_ratio > 0.0) details["sun_sky_ratio"] = round_sig6(res.sun_sky_ratio);
  doc.append_history("probe-sun-extract", job.command_line, details);

  // Why the QA row first: each output's time is its writing's, so a batch's rule sees the cut
  // map and the lights newer than the row made with them (examples/batch/Makefile).
  if (qa_out) write_text(*qa_out, range_tsv_header() + range_tsv_line(job.input, p, r.range, &res));
  if (image_out) {
    stamp(p, &p.image.meta);
    p.image.meta.lights_json = dump_lights(doc);
    std::vector<int> rows;
    for (const auto& s : res.sources)
      for (auto px : s.pixels) rows.push_back(static_cast<int>(px / p.width()));
    r.write = write_map(*image_out, job.output, job.input, p.image, rows, job.write, "cut pixels", diag);
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();  // the QA row, then the image, then the lights, which name it
  return r;
}

ReportJson sun_extract_json(const SunExtractJob& job, const SunExtractResult& r) {
  const ExtractResult& res = r.extract;
  ReportJson j;
  j["file"] = job.input;
  j["output"] = job.output;
  j["lights_out"] = job.lights_out;
  j["output_write"] = r.write.mode;
  j["output_write_reason"] = r.write.mode == "whole" ? r.write.reason : "";
  j["output_compression"] = r.write.compression;
  add_probe_keys(&j, r.probe);
  j["clipped"] = r.range.defects.clipped();
  j["sources_found"] = res.regions_found;
  j["sources_policy"] = policy_name(job.extract);
  ReportJson lights = ReportJson::array();
  for (const auto& s : res.sources) lights.push_back(light_summary_json(s, r.probe.orientation_deg));
  j["lights"] = lights;
  j["horizontal_illuminance_lux"] = {{"original", round_sig6(res.sky_horizontal_lux_before)},
                                     {"sky", round_sig6(res.sky_horizontal_lux_after)},
                                     {"lights", round_sig6(res.lights_horizontal_lux)},
                                     {"total", round_sig6(res.sky_horizontal_lux_after + res.lights_horizontal_lux)}};
  j["sun_sky_ratio"] = round_sig6(res.sun_sky_ratio);
  ReportJson segs = ReportJson::array();
  for (const Segment& g : res.segments) {
    if (!g.searched) continue;
    segs.push_back({{"azimuth_deg", {g.azimuth_min_deg, g.azimuth_max_deg}},
                    {"elevation_deg", {g.elevation_min_deg, g.elevation_max_deg}},
                    {"mean_nits", round_sig6(g.mean_nits)},
                    {"level_nits", round_sig6(g.level_nits)},
                    {"peak_threshold_nits", round_sig6(g.peak_threshold_nits)},
                    {"min_nits", round_sig6(g.min_nits)},
                    {"radius_deg", round_sig6(g.radius_deg)}});
  }
  j["segments"] = segs;
  return j;
}

void print_sun_extract(std::ostream& os, const SunExtractResult& r) {
  const ExtractResult& res = r.extract;
  const auto num = [](double v, int digits) { return format_sig(v, digits); };
  os << probe_heading(r.probe) << ", orientation " << num(r.probe.orientation_deg, 6) << "°)\n";
  if (res.sources.empty() && res.regions_found == 0) {
    os << "  no source above the thresholds\n";
  } else if (res.sources.empty()) {
    os << "  no light: " << res.regions_found << " source" << (res.regions_found == 1 ? "" : "s")
       << " found, all left in the map (extended, weak or beyond --max-lights; --all-sources makes every source a light)\n";
  } else {
    os << "  " << res.sources.size() << " light" << (res.sources.size() == 1 ? "" : "s") << " of " << res.regions_found
       << " sources found:\n";
    int n = 0;
    for (const auto& s : res.sources) {
      const Light& l = s.light;
      os << "  " << ++n << ". " << l.kind << ": azimuth " << num(l.azimuth_deg, 5) << "° (compass "
         << num(compass_azimuth_deg(l.azimuth_deg, r.probe.orientation_deg), 5) << "°), elevation "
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
}

}  // namespace probe
