// probe-render-sphere's pipeline (probe/pipeline/render_sphere.h).
#include "probe/pipeline/render_sphere.h"

#include "probe/colour/preview.h"
#include "probe/core/error.h"
#include "probe/core/json_text.h"
#include "probe/core/number_format.h"
#include "probe/photometry/lights.h"
#include "probe/photometry/photometry.h"
#include "probe/pipeline/report.h"
#include "probe/render/render_brdf.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <ostream>

namespace probe {
namespace {
}  // namespace

bool valid_material(const std::string& v) {
  return v == "lambert" || v == "mirror" || v == "ggx" || v == "dielectric" || (v.rfind("table:", 0) == 0 && v.size() > 6);
}

namespace {

SphereMaterial sphere_material(const std::string& name) {
  if (name.rfind("table:", 0) == 0)
    return {MaterialKind::kTable, std::make_shared<BrdfTable>(read_brdf_table(name.substr(6)))};
  return {parse_material(name), nullptr};
}

// A probe with its lights, ready to render.
struct Lit {
  std::string path;
  Image env;
  std::unique_ptr<Layout> layout;
  std::array<double, 3> weights{};
  NitsChoice nits;
  double k = 179;
  std::vector<RenderLight> lights;
  std::unique_ptr<Scene> scene;
};

std::unique_ptr<Lit> load(const RenderJob& o, const std::string& path, const std::string& lights_path, const Lit* first,
                          const Diagnostics& diag) {
  
  auto l = std::make_unique<Lit>();
  l->path = path;
  // The lights: --lights (--compare-lights), else the ones the map carries (a cut or compensated
  // map's probe:lights), unless --no-lights.
  ProbeOptions po = o.probe;
  po.lights_from = !lights_path.empty() ? LightsFrom::kFile : o.no_lights ? LightsFrom::kNone : LightsFrom::kFileOrMap;
  if (!lights_path.empty()) po.lights_file = lights_path;
  Probe p = open_probe(path, po);
  const double horizontal_units = read_probe_measured(&p).horizontal_up();
  report_census(path, p.stream->census(), p.image.meta, diag);
  settle_nits(&p, po, horizontal_units, diag);
  l->env = std::move(p.image);
  l->layout = std::move(p.layout);
  l->weights = p.weights;
  l->nits = p.nits;
  l->k = l->nits.nits_per_unit;
  const std::optional<LightsDocument>& doc = p.lights;
  const std::string& doc_name = p.lights_name;
  if (doc && lights_path.empty())
    diag.info("\"" + path + "\": using the " + std::to_string(doc->lights.size()) +
              " light(s) it carries (probe:lights); --no-lights renders the map alone");
  if (doc) {
    for (const Light& li : doc->lights) {
      if (li.baked) {
        diag.info("\"" + doc_name + "\": a baked " + li.kind + " skipped (the map holds it)");
        continue;
      }
      if (li.type != "directional") {
        diag.warn("\"" + doc_name + "\": light of type \"" + li.type + "\" ignored");
        continue;
      }
      if (o.light_disks && !(li.angular_radius_deg >= 0 && li.angular_radius_deg < 45))
        throw DataError(doc_name, "angular_radius_deg " + format_sig(li.angular_radius_deg, 6) + " is not in [0, 45)");
      // rgb_irradiance is in the map's pixel units (settle_nits re-expressed it if need be).
      l->lights.push_back({li.direction, {li.rgb_irradiance[0], li.rgb_irradiance[1], li.rgb_irradiance[2]},
                           o.light_disks ? li.angular_radius_deg : 0.0});
    }
  }
  if (first && std::abs(first->k / l->k - 1) > 1e-9)
    diag.note("\"" + path + "\": nits per unit " + format_sig(l->k, 6) + ": shown in the first probe's units");
  diag.note("\"" + path + "\": " + std::string(layout_name(l->layout->kind())) + " " + std::to_string(l->layout->width()) +
            "x" + std::to_string(l->layout->height()) + ", nits per unit " + format_sig(l->k, 6) + " (" + l->nits.rule + "), " +
            std::to_string(l->lights.size()) + " light(s)");
  l->scene = std::make_unique<Scene>(l->env, *l->layout, l->weights, l->lights, o.s);
  return l;
}

int validate(const RenderJob& o, const Lit& l, std::ostream& out, const Diagnostics& diag) {
  
  const auto& weights = l.weights;
  const double k = l.k;
  int status = kExitOk;
  // Analytic: the map's exact band integral on an upward normal plus E·max(0, n·d) of the
  // lights; both points see exactly the upper hemisphere (the sphere's top, and a ground point
  // 100 radii away towards the brightest light, where the sphere covers < 1e-5 of the sky).
  const Vec3 up(0, 1, 0);
  const double sky = measure(l.env, *l.layout, weights, up).horizontal_up();
  const auto le = l.scene->lights_irradiance(up);
  const double analytic = k * (sky + weights[0] * le[0] + weights[1] * le[1] + weights[2] * le[2]);
  Vec3 toward(1, 0, 0);
  double best = -1;
  for (const RenderLight& li : l.lights) {
    const double y = weights[0] * li.irradiance[0] + weights[1] * li.irradiance[1] + weights[2] * li.irradiance[2];
    const Vec3 h(li.direction.x, 0, li.direction.z);
    if (y > best && h.length() > 1e-6) { best = y; toward = h.normalized(); }
  }
  struct Point { const char* name; Vec3 p; };
  const Point points[] = {{"sphere-top", Vec3(0, 2, 0)}, {"ground", toward * 100.0}};
  ReportJson j;
  j["file"] = l.path;
  j["nits_per_unit"] = round_sig6(k);
  j["nits_rule"] = l.nits.rule;
  j["samples"] = o.validate_samples;
  j["tolerance"] = o.tolerance;
  ReportJson pts = ReportJson::array();
  if (!o.json) {
    if (!o.compare.empty()) out << l.path << ":\n";
    out << "point        monte_carlo_lux  analytic_lux  rel_error\n";
  }
  for (const Point& pt : points) {
    const auto e = l.scene->irradiance(pt.p, up, o.validate_samples, o.s.seed + (&pt - points));
    const double mc = k * (weights[0] * e[0] + weights[1] * e[1] + weights[2] * e[2]);
    const double rel = analytic > 0 ? (mc - analytic) / analytic : (mc == 0 ? 0.0 : 1.0);
    const bool ok = std::abs(rel) <= o.tolerance;
    if (!ok) status = kExitCheckFailed;
    pts.push_back({{"point", pt.name}, {"monte_carlo_lux", round_sig6(mc)}, {"analytic_lux", round_sig6(analytic)},
                   {"relative_error", round_sig6(rel)}, {"pass", ok}});
    if (!o.json) {
      std::string name = pt.name;
      name.resize(13, ' ');
      out << name << format_sig(mc, 7) << "  " << format_sig(analytic, 7) << "  " << format_sig(100 * rel, 3) << " %"
                << (ok ? "" : "  FAIL") << "\n";
    }
  }
  // The rig, not the estimator: a live light where the map still holds a source (a baked sun,
  // or the uncut probe given with its lights) is counted twice. Why 2° and a quarter: a sun's
  // disc and glare lie within 2° of its light; what a cut leaves there is a few per cent of it.
  ReportJson overlaps = ReportJson::array();
  for (std::size_t n = 0; n < l.lights.size(); ++n) {
    const RenderLight& li = l.lights[n];
    const double e_light = k * (weights[0] * li.irradiance[0] + weights[1] * li.irradiance[1] + weights[2] * li.irradiance[2]);
    const double e_map = k * excess_illuminance_in_cone(l.env, *l.layout, weights, li.direction, 2.0);
    if (e_light > 0.0 && e_map > 0.25 * e_light) {
      overlaps.push_back({{"light", n + 1}, {"light_lux", round_sig6(e_light)}, {"map_lux", round_sig6(e_map)}});
      diag.warn("\"" + l.path + "\": light " + std::to_string(n + 1) + " (" + format_sig(e_light, 6) + " lx) lies where the map " +
                "still holds a source (" + format_sig(e_map, 6) + " lx within 2° of it): it is counted twice (a baked or uncut map?)");
    }
  }
  j["points"] = pts;
  j["overlapping_lights"] = overlaps;
  j["pass"] = status == kExitOk;
  if (o.json) out << json_text(j) << "\n";
  else if (status != kExitOk) diag.warn("\"" + l.path + "\": validation failed: relative error above " + format_sig(100 * o.tolerance, 3) + " %");
  return status;
}

// A and B side by side in one image (B in A's units when both carry their nits per unit).
Image side_by_side(const Image& a, const Image& b, double b_scale) {
  Image img(a.width() + b.width(), a.height());
  for (int ch = 0; ch < 3; ++ch)
    for (int y = 0; y < a.height(); ++y) {
      for (int x = 0; x < a.width(); ++x) img.at(ch, x, y) = a.at(ch, x, y);
      for (int x = 0; x < b.width(); ++x) img.at(ch, a.width() + x, y) = static_cast<float>(b.at(ch, x, y) * b_scale);
    }
  img.meta.nits_per_unit = a.meta.nits_per_unit;
  img.meta.colorspace = a.meta.colorspace;
  return img;
}

// Writes the image (-o) and its preview (--png), each only if asked for; both were opened.
void write_outputs(const RenderJob& o, const Image& img, OutputSet& outputs, AtomicOutput* out,
                   AtomicOutput* png_out, const Diagnostics& diag) {
  if (out) {
    WriteOptions wo;
    wo.half = false;
    for (const auto& n : write_image(*out, img, wo)) diag.note("\"" + o.output + "\": " + n);
  }
  if (png_out) {
    PreviewOptions po;
    po.auto_exposure = !o.exposure_ev.has_value();
    po.exposure_ev = o.exposure_ev.value_or(0.0);
    po.colorspace = img.meta.colorspace.value_or("lin_rec709");
    po.threads = o.threads;
    png_out->write([&](const std::string& temp) { write_preview(temp, img, po); });
  }
  outputs.commit();
}

// --side-by-side A B: two rendered images (of the same height) in one, like --compare but
// without rendering: for renders made apart, e.g. by a Makefile.
int compose(const RenderJob& o, const Diagnostics& diag) {
  
  if (!o.input.empty() || !o.compare.empty() || o.validate)
    throw UsageError("--side-by-side takes two rendered images instead of a probe (not with a probe, --compare or --validate)");
  if (o.output.empty() && o.png.empty()) throw UsageError("--side-by-side needs -o and/or --png");
  OutputSet outputs;
  AtomicOutput* out = outputs.add(o.output, "-o");
  AtomicOutput* png_out = outputs.add(o.png, "--png");
  ReadOptions ro = o.probe.read;
  std::vector<Image> imgs;
  for (const std::string& path : o.side_by_side) {
    PixelCensus census;
    imgs.push_back(read_image(path, ro, &census));
    report_census(path, census, imgs.back().meta, diag);
  }
  const Image& a = imgs[0];
  const Image& b = imgs[1];
  if (a.height() != b.height())
    throw DataError(o.side_by_side[1], "is " + std::to_string(b.height()) + " pixels high, \"" + o.side_by_side[0] +
                                           "\" " + std::to_string(a.height()) + ": renders of one scene have one height");
  double scale = 1;
  if (a.meta.nits_per_unit && b.meta.nits_per_unit) scale = *b.meta.nits_per_unit / *a.meta.nits_per_unit;
  else if (a.meta.nits_per_unit || b.meta.nits_per_unit)
    diag.warn("only one image carries probe:nitsPerUnit: shown side by side unscaled");
  if (std::abs(scale - 1) > 1e-9) diag.note("\"" + o.side_by_side[1] + "\": shown in the first image's units (x" + format_sig(scale, 6) + ")");
  Image img = side_by_side(a, b, scale);
  if (!img.meta.colorspace) img.meta.colorspace = o.probe.colorspace ? *o.probe.colorspace : std::string("lin_rec709");
  write_outputs(o, img, outputs, out, png_out, diag);
  return kExitOk;
}

}  // namespace

int run_render_sphere(RenderJob& o, std::ostream& out_report, const Diagnostics& diag, const Progress& progress) {
  RenderSettings& s = o.s;
  if (!o.make_table.empty()) {
    // The generator of tabulated BRDFs: writes the table to -o and renders nothing.
    if (o.output.empty()) throw UsageError("--make-table needs -o TABLE");
    const BrdfTable t = make_brdf_table(o.make_table, s.albedo, s.roughness);
    AtomicOutput out(o.output);
    out.write([&](const std::string& temp) {
      std::ofstream f(temp, std::ios::binary);
      f << dump_brdf_table(t, "probe-render-sphere --make-table " + o.make_table + " --albedo " + format_sig(s.albedo, 6) +
                                  " --roughness " + format_sig(s.roughness, 6));
      f.close();
      if (!f) throw IoError(kExitIo, temp, "write failed");
    });
    out.commit();
    return kExitOk;
  }
  if (!o.side_by_side.empty()) return compose(o, diag);
  if (o.input.empty()) throw UsageError("input is required");
  const SphereMaterial first = sphere_material(o.material);
  s.material = first.kind;
  s.table = first.table;
  if (o.extra_spheres.size() > 2) throw UsageError("--extra-sphere: at most two");
  for (const std::string& m : o.extra_spheres) s.extra_spheres.push_back(sphere_material(m));
  s.sampling = o.sampling == "bsdf" ? SamplingMode::kBsdf : SamplingMode::kMis;
  s.ground = !o.no_ground;
  s.threads = o.threads;
  check_settings(s);
  if (o.output.empty() && !o.validate) throw UsageError("give -o OUT.exr (or --validate)");
  if (!o.png.empty() && o.output.empty()) throw UsageError("--png needs -o");
  if (!(o.tolerance > 0)) throw UsageError("--tolerance must be positive");
  if (!o.compare_lights.empty() && o.compare.empty()) throw UsageError("--compare-lights needs --compare");
  if (o.validate_samples < 1000) throw UsageError("--validate-samples must be at least 1000");
  OutputSet outputs;  // every output created now: an unwritable one fails early (73)
  AtomicOutput* out = outputs.add(o.output, "-o");
  AtomicOutput* png_out = outputs.add(o.png, "--png");

  std::vector<std::unique_ptr<Lit>> lit;
  lit.push_back(load(o, o.input, o.lights, nullptr, diag));
  if (!o.compare.empty()) lit.push_back(load(o, o.compare, o.compare_lights, lit.front().get(), diag));
  int status = kExitOk;
  bool mirror = s.material == MaterialKind::kMirror;
  for (const SphereMaterial& m : s.extra_spheres) mirror = mirror || m.kind == MaterialKind::kMirror;
  bool delta = false;
  for (const auto& l : lit)
    for (const RenderLight& li : l->lights) delta = delta || (s.sun_radius_deg == 0 && li.radius_deg == 0);
  if (mirror && delta)
    diag.info("delta lights are not seen in a mirror (they have no size): --light-disks or --sun-radius-deg shows them");

  if (o.validate)
    for (const auto& l : lit)
      if (validate(o, *l, out_report, diag) != kExitOk) status = kExitCheckFailed;

  if (out) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Image> imgs;
    for (std::size_t k = 0; k < lit.size(); ++k) {
      const std::string label =
          lit.size() > 1 ? "rendering " + std::to_string(k + 1) + "/" + std::to_string(lit.size()) : "rendering";
      ProgressCounter rows(progress, label, "rows", s.height);
      imgs.push_back(lit[k]->scene->render([&](int, int) { rows.advance(1); }));
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    diag.info("rendered " + std::string(lit.size() > 1 ? "2 x " : "") + std::to_string(s.width) + "x" +
              std::to_string(s.height) + " at " + std::to_string(s.spp) + " spp in " + format_sig(secs, 3) + " s");
    // The comparison probe in the first probe's units (one luminance scale, one exposure).
    Image img = imgs.size() == 1 ? std::move(imgs.front()) : side_by_side(imgs[0], imgs[1], lit[1]->k / lit[0]->k);
    img.meta.nits_per_unit = lit[0]->k;
    img.meta.colorspace = o.probe.colorspace ? *o.probe.colorspace : lit[0]->env.meta.colorspace.value_or("lin_rec709");
    write_outputs(o, img, outputs, out, png_out, diag);
  }
  return status;
}


}  // namespace probe
