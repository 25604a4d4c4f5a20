// probe-range's pipeline (probe/pipeline/range.h).
#include "probe/pipeline/range.h"

#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/core/number_format.h"
#include "probe/photometry/range.h"
#include "probe/pipeline/report.h"
#include "probe/sun/extract.h"

#include <cmath>
#include <limits>
#include <optional>
#include <ostream>

namespace probe {
namespace {

// The source map's tiles (SourceMapBuilder): 2^23 pixels, ~50 MB, every tile of a 4k probe.
constexpr std::size_t kSourceMapBudgetPixels = std::size_t{1} << 23;

struct Row {
  std::string file;
  std::string error;  // non-empty: the file could not be analysed
  int exit_code = 0;
  ReportJson j;             // the full report
  std::vector<std::string> cells;  // table / TSV cells
  bool meets = true;
};

const char* kColumns[] = {"file", "layout", "size", "nits_rule", "dr_floor1", "stops", "dr_sky_floor1",
                          "max_cd_m2", "horizontal_lux", "sun_sky", "verdict", "defects"};

ReportJson stats_json(const LuminanceStats& s) {
  ReportJson j;
  j["min_cd_m2"] = round_sig6(s.min);
  j["max_cd_m2"] = round_sig6(s.max);
  j["mean_cd_m2"] = round_sig6(s.mean);
  j["min_positive_cd_m2"] = round_sig6(s.min_positive);
  j["dynamic_range_floor1"] = round_sig6(s.dynamic_range_floor1);
  j["dynamic_range_floor1_stops"] = round_sig6(std::log2(s.dynamic_range_floor1));
  j["dynamic_range_unfloored"] = round_sig6(s.dynamic_range);
  ReportJson p;
  for (std::size_t i = 0; i < kPercentiles.size(); ++i) p[format_sig(kPercentiles[i], 4)] = round_sig6(s.percentiles[i]);
  j["percentiles_cd_m2"] = p;
  j["solid_angle_sr"] = round_sig6(s.solid_angle_sr);
  return j;
}

// Valiev, Voloboy & Galaktionov's expectations (§3): with sun ≥ 1e6, partly cloudy ≥ 1e5, a photograph ~1e2.
std::string verdict(const RangeJob& o, double dr, std::string* why) {
  if (dr >= o.sunny_dr) {
    *why = "DR " + format_sig(dr, 3) + " >= " + format_sig(o.sunny_dr, 3) + ": enough for a probe with sun";
    return "sunny";
  }
  if (dr >= o.partly_cloudy_dr) {
    *why = "DR " + format_sig(dr, 3) + " >= " + format_sig(o.partly_cloudy_dr, 3) + ": enough for partly cloudy, short of sun (" +
           format_sig(o.sunny_dr, 3) + ")";
    return "partly-cloudy";
  }
  if (dr >= 1e3) {
    *why = "DR " + format_sig(dr, 3) + " < " + format_sig(o.partly_cloudy_dr, 3) + ": overcast, indoor, or the sun is missing";
    return "low";
  }
  *why = "DR " + format_sig(dr, 3) + " < 1e3: the range of an ordinary photograph (~1e2)";
  return "photograph";
}

// The report of one probe from its analysis: the JSON object and the table / TSV cells.
Row report_row(const RangeJob& o, const std::string& path, const Probe& p, const RangeResult& res,
               const ExtractResult* sources) {
  Row row;
  row.file = path;
  const Layout& layout = *p.layout;
  const ImageMeta& meta = p.meta;
  const NitsChoice& nits = p.nits;
  const PixelCensus& census = p.stream->census();
  const DefectReport& d = res.defects;

  std::vector<std::string> defects;
  if (d.plateau) defects.push_back("plateau: " + std::to_string(d.near_max_pixels) + " neutral px at the maximum " + format_sig(d.max_channel, 6));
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

  ReportJson& j = row.j;
  j["file"] = path;
  j["format"] = meta.format;
  j["layout"] = std::string(layout_name(layout.kind()));
  j["width"] = layout.width();
  j["height"] = layout.height();
  j["pixel_type"] = meta.pixel_type;
  j["compression"] = meta.compression;
  j["luminance_weights_source"] = p.weights_source;
  j["nits_per_unit"] = round_sig6(nits.nits_per_unit);
  j["nits_rule"] = nits.rule;
  j["orientation_deg"] = p.orientation_deg;
  j["whole"] = stats_json(res.whole);
  j["sky"] = stats_json(res.sky);
  j["dynamic_range_floor1"] = round_sig6(res.whole.dynamic_range_floor1);
  j["horizontal_illuminance_lux"] = round_sig6(res.horizontal_illuminance_lux);
  j["downward_illuminance_lux"] = round_sig6(res.downward_illuminance_lux);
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
    ReportJson sj;
    const CutSource* sun = nullptr;
    for (const auto& s : sources->sources)
      if (s.light.kind == "sun") sun = &s;
    sj["sources_found"] = sources->regions_found;
    sj["sky_horizontal_lux"] = round_sig6(sources->sky_horizontal_lux_after);
    sj["lights_horizontal_lux"] = round_sig6(sources->lights_horizontal_lux);
    sj["sun_sky_ratio"] = round_sig6(sources->sun_sky_ratio);
    if (sun) {
      sj["sun"] = {{"azimuth_deg", round_sig6(sun->light.azimuth_deg)},
                   {"elevation_deg", round_sig6(sun->light.elevation_deg)},
                   {"illuminance_lux", round_sig6(sun->light.illuminance_lux)},
                   {"horizontal_illuminance_lux", round_sig6(sun->light.horizontal_illuminance_lux())},
                   {"saturated", sun->light.saturated},
                   {"kind_reason", sun->light.extra.value("kind_reason", "")}};
      sun_cell = "1:" + format_sig(1.0 / sources->sun_sky_ratio, 3);
    } else {
      sj["sun"] = nullptr;
      sj["no_sun_reason"] = sources->sources.empty() ? std::string("no source above the thresholds")
                                                     : sources->sources.front().light.extra.value("kind_reason", "");
    }
    j["sources"] = sj;
  }
  ReportJson dj;
  dj["clipped"] = d.clipped();
  dj["sun_likely_clipped"] = d.clipped() && d.peak_in_sky;
  dj["max_channel"] = round_sig6(d.max_channel);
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
  ReportJson cap;
  for (const char* k : {"capDate", "utcOffset", "latitude", "longitude", "altitude", "CAPDATE", "GMT", "LATLONG"})
    if (auto it = meta.extra.find(k); it != meta.extra.end()) cap[k] = it->second;
  if (!cap.empty()) j["capture"] = cap;

  std::string defect_text;
  for (const auto& s : defects) defect_text += (defect_text.empty() ? "" : "; ") + s;
  row.cells = {path, std::string(layout_name(layout.kind())),
               std::to_string(layout.width()) + "x" + std::to_string(layout.height()), nits.rule,
               format_sig(res.whole.dynamic_range_floor1, 3), format_sig(std::log2(res.whole.dynamic_range_floor1), 3),
               format_sig(res.sky.dynamic_range_floor1, 3), format_sig(res.whole.max, 4), format_sig(res.horizontal_illuminance_lux, 5), sun_cell, v,
               defect_text.empty() ? "-" : defect_text};
  return row;
}

// index: the file's place among the inputs (1-based), shown in the progress label.
Row analyse(const RangeJob& o, const std::string& path, std::size_t index, const Diagnostics& diag) {
  ProbeOptions po = o.probe;
  if (po.progress) {
    const std::size_t slash = path.find_last_of('/');
    po.progress_label = std::to_string(index) + "/" + std::to_string(o.inputs.size()) + " " +
                        (path == "-" ? std::string("stdin") : path.substr(slash == std::string::npos ? 0 : slash + 1));
  }
  Probe p = open_probe(path, po);
  const Layout& layout = *p.layout;
  const auto& weights = p.weights;
  RangeAnalysis analysis(layout, weights, o.plateau_pixels, p.meta.pixel_type == "half");
  // The sun : sky ratio needs the sources: SourceMapBuilder keeps, of a lat-long probe, only
  // the tiles around its bright pixels (other layouts: a luminance map of the whole probe, one
  // float and three bytes per pixel); --no-sources keeps probe-range a pass of a few strips.
  // Why no budget from stdin: it cannot be read again if the kept tiles fall short (other
  // inputs are regular files: open_probe refuses the rest).
  const bool once_only = path == "-";
  std::optional<SourceMapBuilder> builder;
  if (!o.no_sources)
    builder.emplace(layout, weights, /*chroma=*/true,
                    once_only ? std::numeric_limits<std::size_t>::max() : kSourceMapBudgetPixels);
  // The analysis's parts and the map share the cores (each keeps its sums in pixel order).
  analysis.set_threads(o.threads);
  stream_probe(&p, [&](int y0, int n, const float* r, const float* g, const float* b) {
    if (!builder) {
      analysis.add_rows(y0, n, r, g, b);
      return;
    }
    analysis.add_rows(y0, n, r, g, b, [&] { builder->add_rows(y0, n, r, g, b); });
  });
  settle_nits(&p, o.probe, analysis.horizontal_units(), diag);
  const RangeResult res = analysis.finish(p.nits.nits_per_unit);
  std::optional<ExtractResult> sources;
  if (builder) {
    ExtractOptions eo;
    eo.nits_per_unit = p.nits.nits_per_unit;
    eo.threads = o.threads;
    {
      const LuminanceMap map = builder->finish();
      builder.reset();
      sources = analyse_sources(map, layout, weights, res.defects, eo);
    }
    if (sources->map_incomplete) {
      // More bright tiles than the budget holds, and some below a segment's T_min were
      // dropped: a second read keeps every tile (exact, at the cost of the read and memory).
      ProbeOptions again = po;
      again.progress = Progress{};
      Probe q = open_probe(path, again);
      SourceMapBuilder all(layout, weights, /*chroma=*/true, std::numeric_limits<std::size_t>::max());
      stream_probe(&q, [&](int y0, int n, const float* r, const float* g, const float* b) { all.add_rows(y0, n, r, g, b); });
      const LuminanceMap map = all.finish();
      sources = analyse_sources(map, layout, weights, res.defects, eo);
    }
  }
  return report_row(o, path, p, res, sources ? &*sources : nullptr);
}

std::vector<std::string> error_cells(const std::string& path, const std::string& message) {
  return {path, "-", "-", "-", "-", "-", "-", "-", "-", "-", "error", message};
}

std::string tsv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (const auto& cell : cells) line += (line.empty() ? "" : "\t") + cell;
  return line + "\n";
}

void print_table(std::ostream& os, const std::vector<Row>& rows) {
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
    os << out << "\n";
  };
  line(std::vector<std::string>(std::begin(kColumns), std::end(kColumns)));
  for (const Row& r : rows) line(r.cells);
}

}  // namespace

int run_probe_range(const RangeJob& o, std::ostream& out, const Diagnostics& diag) {
  if (o.require_dr && !(*o.require_dr > 0.0)) throw UsageError("--require-dr must be positive");
  std::vector<Row> rows;
  int worst = kExitOk;
  int failed_checks = 0, bad = 0;
  if (o.tsv) out << range_tsv_header();
  for (std::size_t i = 0; i < o.inputs.size(); ++i) {
    const std::string& path = o.inputs[i];
    Row row;
    try {
      row = analyse(o, path, i + 1, diag);
    } catch (const Error& e) {
      row.file = path;
      row.error = e.what();
      row.exit_code = e.exit_code();
      row.meets = false;
      diag.error(e.what());
      row.cells = error_cells(path, e.what());
      row.j = ReportJson{{"file", path}, {"error", e.what()}, {"exit_status", e.exit_code()}};
      ++bad;
      if (worst == kExitOk || worst == kExitCheckFailed) worst = e.exit_code();
    }
    if (row.error.empty() && !row.meets) {
      ++failed_checks;
      if (worst == kExitOk) worst = kExitCheckFailed;
    }
    if (o.json) out << json_text(row.j) << "\n";
    else if (o.tsv) out << tsv_line(row.cells);
    rows.push_back(std::move(row));
  }
  if (!o.json && !o.tsv) print_table(out, rows);
  if (o.inputs.size() > 1 || o.require_dr || o.require) {
    const std::size_t ok = rows.size() - bad;
    std::string s = std::to_string(rows.size()) + " probes: " + std::to_string(ok) + " analysed, " +
                    std::to_string(bad) + " unreadable";
    int sunny = 0;
    for (const Row& r : rows) sunny += r.error.empty() && r.j.value("verdict", "") == "sunny";
    s += ", " + std::to_string(sunny) + " reach the sunny range (DR >= " + format_sig(o.sunny_dr, 3) + ")";
    if (o.require_dr || o.require) s += ", " + std::to_string(failed_checks) + " below the requirement";
    // Why: the summary goes to stderr with --json/--tsv so stdout stays one record per line.
    if (o.json || o.tsv) diag.info(s); else out << s << "\n";
  }
  return worst;
}


std::string range_tsv_header() { return tsv_line(std::vector<std::string>(std::begin(kColumns), std::end(kColumns))); }

std::string range_tsv_line(const std::string& path, const Probe& probe, const RangeResult& range,
                           const ExtractResult* sources) {
  return tsv_line(report_row(RangeJob{}, path, probe, range, sources).cells);
}

std::string range_tsv_error_line(const std::string& path, const std::string& message) {
  return tsv_line(error_cells(path, message));
}

}  // namespace probe
