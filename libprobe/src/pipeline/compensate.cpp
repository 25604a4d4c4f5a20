// probe-compensate's pipeline (probe/pipeline/compensate.h).
#include "probe/pipeline/compensate.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "probe/core/number_format.h"
#include "probe/photometry/photometry.h"
#include "probe/sky/daylight.h"

#include <cmath>
#include <ostream>

namespace probe {
namespace {

void check_job(const CompensateJob& job, const Diagnostics& diag) {
  const CompensateOptions& co = job.compensate;
  if (co.ratio.fixed && !(*co.ratio.fixed > 0.0 && std::isfinite(*co.ratio.fixed)))
    throw UsageError("--ratio must be a positive number");
  if (job.auto_below) {
    if (co.mode == CompensateMode::kForce) throw UsageError("--auto-below is the test of --mode auto (and off), not force");
    if (!(*job.auto_below > 0.0 && *job.auto_below <= 1.0)) throw UsageError("--auto-below must be within (0, 1]");
  }
  if (job.disk_radius_deg && !(*job.disk_radius_deg > 0.0 && *job.disk_radius_deg <= 20.0))
    throw UsageError("--disk-radius-deg must be within (0, 20]");
  if (job.input == "-" && job.probe.lights_file && *job.probe.lights_file == "-")
    throw UsageError("the cut map and --lights cannot both come from standard input");
  if (job.output == "-" && job.lights_out == "-")
    throw UsageError("-o - and --lights-out - cannot both use standard output");
  if (!job.output.empty() && job.output != "-" && job.input != "-" && same_file(job.input, job.output))
    throw UsageError("output is the input file; write the baked map elsewhere", job.output);
  if (job.output.empty() && job.lights_out.empty()) diag.note("neither --lights-out nor --bake -o: reporting only");
}

// The measured sky against the document's: the original probe given instead of its cut map, or
// the lights of another probe of the same size, are data errors.
void check_sky(const LightsDocument& doc, const std::string& doc_name, double sky, const std::string& input) {
  if (!doc.sky_horizontal_lux || !(*doc.sky_horizontal_lux > 0.0)) return;
  const double recorded = *doc.sky_horizontal_lux, lights = doc.lights_horizontal_lux();
  // Why 0.5 % and 2 %: the cut map written and read back differs from the extraction's
  // in-memory cut by its storage rounding (half: 2^-11 per pixel, far less on the integral);
  // the lights of another probe, or a map edited since, differ by more.
  if (lights > 0.005 * recorded && std::fabs(sky - (recorded + lights)) <= 0.005 * (recorded + lights))
    throw DataError(input, "its sky (" + format_sig(sky, 6) + " lx) is the lights document's sky plus its lights: this is "
                           "the probe before the cut; give the cut map (probe-sun-extract -o)");
  if (std::fabs(sky / recorded - 1.0) > 0.02)
    throw DataError(doc_name, "the lights document's sky is " + format_sig(recorded, 6) + " lx horizontal, but \"" + input +
                                  "\" gives " + format_sig(sky, 6) + " lx: the lights of another probe, or a map edited since");
}

}  // namespace

CompensateResult run_compensate(const CompensateJob& job, const Diagnostics& diag) {
  check_job(job, diag);
  // Both outputs are created now, so an unwritable target fails (73) before the work.
  OutputSet outputs;
  AtomicOutput* image_out = outputs.add(job.output, "-o");
  AtomicOutput* lights_out = outputs.add(job.lights_out, "--lights-out");

  CompensateResult r{open_probe(job.input, job.probe), {}, 0, {}, {}, {}, {}, 0, {}};
  Probe& p = r.probe;
  if (!p.lights)
    throw UsageError("no lights: give --lights FILE, or a cut map that carries its lights (probe:lights)", job.input);
  // One pass: the sky's horizontal illuminance, and the pixels when baking.
  PhotometryPass pass(*p.layout, p.weights);
  const auto add = [&](int y0, int n, const float* rr, const float* g, const float* b) { pass.add_rows(y0, n, rr, g, b); };
  if (job.bake) read_probe(&p, add);
  else stream_probe(&p, add);
  report_census(p.path, p.stream->census(), p.meta, diag);
  settle_nits(&p, job.probe, pass.horizontal_up(), diag);
  LightsDocument& doc = r.doc = *p.lights;
  const double k = p.nits_per_unit();
  r.sky_lux = pass.horizontal_up() * k;
  check_sky(doc, p.lights_name, r.sky_lux, job.input);
  if (job.probe.orientation_deg && *job.probe.orientation_deg != doc.probe.orientation_deg)
    diag.note("--orientation " + format_sig(p.orientation_deg, 6) + "° replaces the lights' " +
              format_sig(doc.probe.orientation_deg, 6) + "°");
  doc.probe.orientation_deg = p.orientation_deg;

  CompensateOptions co = job.compensate;
  if (job.auto_below) co.auto_below = *job.auto_below;
  r.comp = decide_compensation(doc, r.sky_lux, co, p.lights_name);
  const Compensation& comp = r.comp;
  apply_compensation(comp, &doc);

  r.figures = comp.to_json();
  r.details["source"] = job.input;
  for (const auto& [key, value] : r.figures.items()) r.details[key] = value;
  const Light* subject = comp.light >= 0 ? &doc.lights[static_cast<std::size_t>(comp.light)] : nullptr;
  // A light is baked when it is the sun the compensation is about: auto's sun (compensated or
  // left alone), the forced one, or in off mode the one auto would take.
  const bool bake_subject = subject && (comp.is_sun || comp.mode == CompensateMode::kForce);
  if (job.bake) {
    // Why the true sun by default: the extracted light's radius includes the capture's glare and
    // the pixel grid (a clipped sun measures 1–2°); a renderer wants the 0.533° disk.
    const double radius_rad = job.disk_radius_deg ? *job.disk_radius_deg * kDeg
                              : job.day_of_year   ? sun_angular_diameter_rad(earth_sun_distance_au(*job.day_of_year)) / 2.0
                                                  : sun_angular_diameter_rad() / 2.0;
    if (bake_subject) {
      try {
        r.baked = bake_light(*subject, radius_rad, *p.layout, p.weights, k, &p.image);
      } catch (const DataError& e) {
        throw DataError(p.lights_name, e.what());
      }
      r.baked_sky_lux = measure(p.image, *p.layout, p.weights).horizontal_up() * k;
      r.details["baked"] = {{"output", job.output},
                            {"light", comp.light + 1},
                            {"radius_deg", round_sig6(r.baked->radius_deg)},
                            {"solid_angle_sr", round_sig6(r.baked->solid_angle_sr)},
                            {"luminance_nits", round_sig6(r.baked->luminance_nits)},
                            {"pixels", r.baked->pixels},
                            {"map_horizontal_illuminance_lux", round_sig6(r.baked_sky_lux)}};
    } else {
      r.bake_note = "nothing baked (no sun: " + comp.reason + "); the output is the cut map";
      diag.warn("\"" + job.output + "\": " + r.bake_note);
    }
  }
  // A baked sun is in the map now: the document describes the baked map, and keeps the sun
  // marked baked (what it was), so no renderer takes it as a live light too.
  if (r.baked) {
    doc.lights[static_cast<std::size_t>(comp.light)].baked = true;
    doc.sky_horizontal_lux = r.baked_sky_lux;
    doc.probe.file = job.output;
  }
  doc.append_history("probe-compensate", job.command_line, r.details);

  if (image_out) {
    LightsDocument inside = doc;
    inside.probe.file = job.output;
    stamp(p, &p.image.meta);
    p.image.meta.lights_json = dump_lights(inside);
    MapWriteOptions wo;
    // Why not half: the disk of a real sun is ~10⁹ cd/m², beyond half's 65504 at any usual K.
    wo.half_holds_values = !r.baked;
    write_map(*image_out, job.output, job.input, p.image, r.baked ? r.baked->rows : std::vector<int>{}, wo, "the disk",
              diag);
  }
  if (lights_out) write_lights(*lights_out, doc);
  outputs.commit();
  return r;
}

ReportJson compensate_json(const CompensateJob& job, const CompensateResult& r) {
  const Probe& p = r.probe;
  const Light* subject = r.comp.light >= 0 ? &r.doc.lights[static_cast<std::size_t>(r.comp.light)] : nullptr;
  ReportJson j;
  j["file"] = job.input;
  j["lights"] = p.lights_name;
  j["lights_out"] = job.lights_out;
  j["output"] = job.output;
  add_probe_keys(&j, p);
  j["nits_rule"] = r.doc.probe.nits_rule;  // the rule the lights were measured by
  for (const auto& [key, value] : r.figures.items()) j[key] = value;
  if (subject) {
    j["azimuth_deg"] = round_sig6(subject->azimuth_deg);
    j["compass_azimuth_deg"] = round_sig6(compass_azimuth_deg(subject->azimuth_deg, p.orientation_deg));
  }
  if (r.baked) j["baked"] = r.details["baked"];
  return j;
}

void print_compensate(std::ostream& os, const CompensateJob& job, const CompensateResult& r) {
  const auto num = [](double v, int digits) { return format_sig(v, digits); };
  const Probe& p = r.probe;
  const Compensation& comp = r.comp;
  const Light* subject = comp.light >= 0 ? &r.doc.lights[static_cast<std::size_t>(comp.light)] : nullptr;
  os << p.path << " (" << layout_name(p.layout->kind()) << " " << p.width() << "x" << p.height() << ", "
     << num(p.nits_per_unit(), 6) << " cd/m² per unit: " << r.doc.probe.nits_rule << ") with " << p.lights_name << "\n";
  os << "  sky " << num(r.sky_lux, 6) << " lx horizontal (the cut map's upper hemisphere)\n";
  if (subject) {
    const Light& l = *subject;
    os << "  light " << comp.light + 1 << ": " << l.kind << ", azimuth " << num(l.azimuth_deg, 5) << "° (compass "
       << num(compass_azimuth_deg(l.azimuth_deg, p.orientation_deg), 5) << "°), elevation " << num(l.elevation_deg, 5)
       << "°, " << num(comp.normal_lux_before, 6) << " lx normal, " << num(comp.horizontal_lux_before, 6)
       << " lx horizontal" << (l.saturated ? ", saturated" : "") << "\n";
    os << "  sun : sky " << num(comp.ratio_before, 4) << ", target " << num(comp.target_ratio, 4) << " ("
       << (job.compensate.ratio.fixed ? "fixed --ratio" : comp.ratio_source + " at " + num(comp.elevation_deg, 4) + "°")
       << ")\n";
    for (const auto& ch : comp.checks)
      os << "    " << (ch.passed ? "yes" : "no ") << "  " << ch.name << ": " << ch.detail << "\n";
  }
  os << "  " << comp.decision << ": " << comp.reason << "\n";
  if (comp.applied)
    os << "  sun ×" << num(comp.scale, 5) << ": " << num(comp.normal_lux_before, 6) << " → "
       << num(comp.normal_lux_after, 6) << " lx normal, " << num(comp.horizontal_lux_before, 6) << " → "
       << num(comp.horizontal_lux_after, 6) << " lx horizontal, sun : sky " << num(comp.ratio_before, 4) << " → "
       << num(comp.ratio_after, 4) << "\n";
  if (r.baked)
    os << "  baked into " << job.output << ": disk of radius " << num(r.baked->radius_deg, 4) << "°, "
       << num(r.baked->luminance_nits, 4) << " cd/m², " << r.baked->pixels << " px; the map now gives "
       << num(r.baked_sky_lux, 6) << " lx horizontal\n";
  else if (!r.bake_note.empty())
    os << "  " << r.bake_note << "\n";
}

}  // namespace probe
