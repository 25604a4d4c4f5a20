// probe-range: dynamic range, illuminance and capture defects of probes, many files per call,
// in one streaming read each (man/probe-range.pod).
#include "tool.h"

#include "probe/core/error.h"
#include "probe/sun/extract.h"
#include "probe/core/json_text.h"
#include "probe/photometry/photometry.h"
#include "probe/photometry/range.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <optional>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <vector>

namespace {

using namespace probe;
using json = nlohmann::ordered_json;
using cli::num;
using cli::round6;

struct Options {
  cli::CommonOptions common;
  std::vector<std::string> inputs;
  bool tsv = false;
  std::optional<double> require_dr;
  std::optional<std::string> require;
  double sunny_dr = 1e6;
  double partly_cloudy_dr = 1e5;
  int plateau_pixels = 4;
  bool no_sources = false;
};

struct Row {
  std::string file;
  std::string error;  // non-empty: the file could not be analysed
  int exit_code = 0;
  json j;             // the full report
  std::vector<std::string> cells;  // table / TSV cells
  bool meets = true;
};

const char* kColumns[] = {"file", "layout", "size", "nits_rule", "dr_floor1", "stops", "dr_sky_floor1",
                          "max_cd_m2", "horizontal_lux", "sun_sky", "verdict", "defects"};

json stats_json(const LuminanceStats& s) {
  json j;
  j["min_cd_m2"] = round6(s.min);
  j["max_cd_m2"] = round6(s.max);
  j["mean_cd_m2"] = round6(s.mean);
  j["min_positive_cd_m2"] = round6(s.min_positive);
  j["dynamic_range_floor1"] = round6(s.dynamic_range_floor1);
  j["dynamic_range_floor1_stops"] = round6(std::log2(s.dynamic_range_floor1));
  j["dynamic_range_unfloored"] = round6(s.dynamic_range);
  json p;
  for (std::size_t i = 0; i < kPercentiles.size(); ++i) p[num(kPercentiles[i], 4)] = round6(s.percentiles[i]);
  j["percentiles_cd_m2"] = p;
  j["solid_angle_sr"] = round6(s.solid_angle_sr);
  return j;
}

// The paper's expectations (seed §3): with sun ≥ 1e6, partly cloudy ≥ 1e5, a photograph ~1e2.
std::string verdict(const Options& o, double dr, std::string* why) {
  if (dr >= o.sunny_dr) {
    *why = "DR " + num(dr, 3) + " >= " + num(o.sunny_dr, 3) + ": enough for a probe with sun";
    return "sunny";
  }
  if (dr >= o.partly_cloudy_dr) {
    *why = "DR " + num(dr, 3) + " >= " + num(o.partly_cloudy_dr, 3) + ": enough for partly cloudy, short of sun (" +
           num(o.sunny_dr, 3) + ")";
    return "partly-cloudy";
  }
  if (dr >= 1e3) {
    *why = "DR " + num(dr, 3) + " < " + num(o.partly_cloudy_dr, 3) + ": overcast, indoor, or the sun is missing";
    return "low";
  }
  *why = "DR " + num(dr, 3) + " < 1e3: the range of an ordinary photograph (~1e2)";
  return "photograph";
}

Row analyse(const Options& o, const std::string& path) {
  const cli::CommonOptions& c = o.common;
  Row row;
  row.file = path;
  auto src = open_image(path, c.read_options());
  const Layout layout = c.resolve_layout(path, src->width(), src->height(), src->meta().layout);
  std::string weights_source;
  const auto weights = probe_luminance_weights(src->meta(), c.colorspace, &weights_source);
  RangeAnalysis analysis(layout, weights, o.plateau_pixels, src->meta().pixel_type == "half");
  // The sun : sky ratio needs the sources, which need a luminance map of the whole probe (one
  // float and three bytes per pixel); --no-sources keeps probe-range a pass of a few strips.
  LuminanceMap map;
  for_each_strip(*src, [&](int y0, int n, const float* r, const float* g, const float* b) {
    analysis.add_rows(y0, n, r, g, b);
    if (!o.no_sources) luminance_rows(layout, weights, y0, n, r, g, b, &map, /*chroma=*/true);
  });
  const ImageMeta& meta = src->meta();
  NitsChoice nits;
  try {
    nits = choose_nits(meta, c.nits_per_unit, c.calibrate_lux, analysis.horizontal_units());
  } catch (const DataError& e) {
    throw DataError(path, e.what());
  }
  const RangeResult res = analysis.finish(nits.nits_per_unit);
  std::optional<ExtractResult> sources;
  if (!o.no_sources) {
    ExtractOptions eo;
    eo.nits_per_unit = nits.nits_per_unit;
    eo.threads = c.threads;
    sources = analyse_sources(map, layout, weights, res.defects, eo);
  }
  const PixelCensus& census = src->census();
  const DefectReport& d = res.defects;

  std::vector<std::string> defects;
  if (d.plateau) defects.push_back("plateau: " + std::to_string(d.near_max_pixels) + " neutral px at the maximum " + num(d.max_channel, 6));
  if (d.neutral_peak) defects.push_back("neutral R=G=B peak at the maximum");
  if (d.at_half_ceiling) defects.push_back(std::to_string(d.at_half_ceiling) + " values at the half-float ceiling 65504");
  if (d.clipped() && d.peak_in_sky) defects.push_back("sun likely clipped");
  if (census.nan) defects.push_back(std::to_string(census.nan) + " NaN");
  if (census.inf) defects.push_back(std::to_string(census.inf) + " Inf");
  if (census.negative) defects.push_back(std::to_string(census.negative) + " negative");
  const bool lossy = meta.compression == "dwaa" || meta.compression == "dwab" || meta.compression == "b44" ||
                     meta.compression == "b44a" || meta.compression == "pxr24";
  if (lossy) defects.push_back("lossy " + meta.compression + " compression");
  std::string why;
  const std::string v = verdict(o, res.whole.dynamic_range_floor1, &why);
  const double need = o.require_dr ? *o.require_dr
                      : o.require ? (*o.require == "sunny" ? o.sunny_dr : o.partly_cloudy_dr) : 0.0;
  row.meets = res.whole.dynamic_range_floor1 >= need;

  json& j = row.j;
  j["file"] = path;
  j["format"] = meta.format;
  j["layout"] = std::string(layout_name(layout.kind()));
  j["width"] = layout.width();
  j["height"] = layout.height();
  j["pixel_type"] = meta.pixel_type;
  j["compression"] = meta.compression;
  j["luminance_weights_source"] = weights_source;
  j["nits_per_unit"] = round6(nits.nits_per_unit);
  j["nits_rule"] = nits.rule;
  j["orientation_deg"] = c.resolve_orientation(meta);
  j["whole"] = stats_json(res.whole);
  j["sky"] = stats_json(res.sky);
  j["dynamic_range_floor1"] = round6(res.whole.dynamic_range_floor1);
  j["horizontal_illuminance_lux"] = round6(res.horizontal_illuminance_lux);
  j["downward_illuminance_lux"] = round6(res.downward_illuminance_lux);
  j["verdict"] = v;
  j["verdict_reason"] = why;
  j["thresholds"] = {{"sunny_dr", o.sunny_dr}, {"partly_cloudy_dr", o.partly_cloudy_dr}};
  if (need > 0.0) {
    j["required_dr"] = need;
    j["meets_requirement"] = row.meets;
  }
  std::string sun_cell = "-";
  if (sources) {
    // The same extraction as probe-sun-extract (defaults), on luminance (extract.h).
    json sj;
    const CutSource* sun = nullptr;
    for (const auto& s : sources->sources)
      if (s.light.kind == "sun") sun = &s;
    sj["sources_found"] = sources->regions_found;
    sj["sky_horizontal_lux"] = round6(sources->sky_horizontal_lux_after);
    sj["lights_horizontal_lux"] = round6(sources->lights_horizontal_lux);
    sj["sun_sky_ratio"] = round6(sources->sun_sky_ratio);
    if (sun) {
      sj["sun"] = {{"azimuth_deg", round6(sun->light.azimuth_deg)},
                   {"elevation_deg", round6(sun->light.elevation_deg)},
                   {"illuminance_lux", round6(sun->light.illuminance_lux)},
                   {"horizontal_illuminance_lux", round6(sun->light.horizontal_illuminance_lux())},
                   {"saturated", sun->light.saturated},
                   {"kind_reason", sun->light.extra.value("kind_reason", "")}};
      sun_cell = "1:" + num(1.0 / sources->sun_sky_ratio, 3);
    } else {
      sj["sun"] = nullptr;
      sj["no_sun_reason"] = sources->sources.empty() ? std::string("no source above the thresholds")
                                                     : sources->sources.front().light.extra.value("kind_reason", "");
    }
    j["sources"] = sj;
  }
  json dj;
  dj["clipped"] = d.clipped();
  dj["sun_likely_clipped"] = d.clipped() && d.peak_in_sky;
  dj["max_channel"] = round6(d.max_channel);
  dj["near_max_pixels"] = d.near_max_pixels;
  dj["plateau"] = d.plateau;
  dj["neutral_peak"] = d.neutral_peak;
  dj["at_half_ceiling"] = d.at_half_ceiling;
  dj["peak_pixel"] = {d.peak_x, d.peak_y};
  dj["nan"] = census.nan;
  dj["inf"] = census.inf;
  dj["negative"] = census.negative;
  dj["zero_pixels"] = d.zero_pixels;
  dj["lossy_compression"] = lossy;
  dj["alpha_ignored"] = meta.alpha_ignored;
  j["defects"] = dj;
  json cap;
  for (const char* k : {"capDate", "utcOffset", "latitude", "longitude", "altitude", "CAPDATE", "GMT", "LATLONG"})
    if (auto it = meta.extra.find(k); it != meta.extra.end()) cap[k] = it->second;
  if (!cap.empty()) j["capture"] = cap;

  std::string defect_text;
  for (const auto& s : defects) defect_text += (defect_text.empty() ? "" : "; ") + s;
  row.cells = {path, std::string(layout_name(layout.kind())),
               std::to_string(layout.width()) + "x" + std::to_string(layout.height()), nits.rule,
               num(res.whole.dynamic_range_floor1, 3), num(std::log2(res.whole.dynamic_range_floor1), 3),
               num(res.sky.dynamic_range_floor1, 3), num(res.whole.max, 4), num(res.horizontal_illuminance_lux, 5), sun_cell, v,
               defect_text.empty() ? "-" : defect_text};
  return row;
}

void print_table(const std::vector<Row>& rows) {
  std::vector<std::size_t> width(std::size(kColumns));
  for (std::size_t c = 0; c < width.size(); ++c) width[c] = std::string(kColumns[c]).size();
  for (const Row& r : rows)
    for (std::size_t c = 0; c < r.cells.size() && c + 1 < width.size(); ++c)
      width[c] = std::max(width[c], r.cells[c].size());
  auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      out += cells[c];
      if (c + 1 < cells.size()) out += std::string(width[c] - std::min(width[c], cells[c].size()) + 2, ' ');
    }
    std::cout << out << "\n";
  };
  line(std::vector<std::string>(std::begin(kColumns), std::end(kColumns)));
  for (const Row& r : rows) line(r.cells);
}

int run_range(Options& o) {
  const cli::CommonOptions& c = o.common;
  cli::set_verbosity(c.quiet, c.verbose);
  set_io_threads(c.threads);
  if (o.require_dr && !(*o.require_dr > 0.0)) throw UsageError("--require-dr must be positive");
  std::vector<Row> rows;
  int worst = kExitOk;
  int failed_checks = 0, bad = 0;
  if (o.tsv) std::cout << [] { std::string h; for (const char* k : kColumns) h += std::string(h.empty() ? "" : "\t") + k; return h; }() << "\n";
  for (const std::string& path : o.inputs) {
    Row row;
    try {
      row = analyse(o, path);
    } catch (const Error& e) {
      row.file = path;
      row.error = e.what();
      row.exit_code = e.exit_code();
      row.meets = false;
      std::cerr << "probe-range: error: " << e.what() << "\n";
      row.cells = {path, "-", "-", "-", "-", "-", "-", "-", "-", "-", "error", e.what()};
      row.j = json{{"file", path}, {"error", e.what()}, {"exit_status", e.exit_code()}};
      ++bad;
      if (worst == kExitOk || worst == kExitCheckFailed) worst = e.exit_code();
    }
    if (row.error.empty() && !row.meets) {
      ++failed_checks;
      if (worst == kExitOk) worst = kExitCheckFailed;
    }
    if (c.json) std::cout << json_text(row.j) << "\n";
    else if (o.tsv) {
      std::string line;
      for (const auto& cell : row.cells) line += (line.empty() ? "" : "\t") + cell;
      std::cout << line << "\n";
    }
    rows.push_back(std::move(row));
  }
  if (!c.json && !o.tsv) print_table(rows);
  if (o.inputs.size() > 1 || o.require_dr || o.require) {
    const std::size_t ok = rows.size() - bad;
    std::string s = std::to_string(rows.size()) + " probes: " + std::to_string(ok) + " analysed, " +
                    std::to_string(bad) + " unreadable";
    int sunny = 0;
    for (const Row& r : rows) sunny += r.error.empty() && r.j.value("verdict", "") == "sunny";
    s += ", " + std::to_string(sunny) + " reach the sunny range (DR >= " + num(o.sunny_dr, 3) + ")";
    if (o.require_dr || o.require) s += ", " + std::to_string(failed_checks) + " below the requirement";
    // Why: the summary goes to stderr with --json/--tsv so stdout stays one record per line.
    if (c.json || o.tsv) cli::info(s); else std::cout << s << "\n";
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Measure the dynamic range (cd/m², 1 cd/m² floor), illuminance and capture defects of "
               "light probes.", "probe-range"};
  app.add_option("inputs", o.inputs, "Probes to analyse (- for stdin)")->required();
  auto* tsv = app.add_flag("--tsv", o.tsv, "Tab-separated rows with a header line on stdout");
  auto* rdr = app.add_option("--require-dr", o.require_dr,
                             "Exit 1 when a probe's dynamic range (floor 1 cd/m²) is below this");
  app.add_option("--require", o.require, "Exit 1 when a probe falls short of: sunny or partly-cloudy")
      ->check(CLI::IsMember({"sunny", "partly-cloudy"}))
      ->excludes(rdr);
  app.add_option("--sunny-dr", o.sunny_dr, "Dynamic range a probe with sun should reach")->capture_default_str();
  app.add_option("--partly-cloudy-dr", o.partly_cloudy_dr, "Dynamic range a partly cloudy probe should reach")
      ->capture_default_str();
  app.add_option("--plateau-pixels", o.plateau_pixels,
                 "Pixels within one half-float step of the maximum that make a clipping plateau")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--no-sources", o.no_sources,
               "Skip the source search (the sun : sky ratio): a pass of a few strips, no luminance map");
  cli::add_probe_input_options(app, o.common, /*photometry=*/true);
  tsv->excludes(app.get_option("--json"));
  return cli::run(app, argc, argv, [&] { return run_range(o); });
}
