// A cut probe's sun and sky rebuilt from a sky model (probe/reconstruct/reconstruction.h).
#include "probe/reconstruct/reconstruction.h"
#include "probe/core/number_format.h"

#include "probe/core/error.h"
#include "probe/capture/instant.h"
#include "probe/photometry/photometry.h"
#include "probe/core/math.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace probe {

namespace {

constexpr double kMaxMedianResidual = 0.25;  // ln units: a median luminance error of 28 %


// "A,B" → two numbers; UsageError naming the option otherwise.
std::pair<double, double> two_numbers(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  double a = 0, b = 0;
  char comma = 0;
  if (!(in >> a >> comma >> b) || comma != ',' || !(in >> std::ws).eof() || !std::isfinite(a) || !std::isfinite(b))
    throw UsageError(option + " wants two numbers separated by a comma, not \"" + text + "\"");
  return {a, b};
}

// The zenith luminance of the map through the chosen point (or the fit's own).
SkyPointCalibration calibrate(const Image& img, const Layout& layout, const std::array<double, 3>& weights, double k,
                              const SkyModel& model, const std::vector<SkySample>& samples,
                              const std::optional<SkyFitResult>& fitted, const ReconstructOptions& o,
                              std::string* how) {
  SkyPointCalibration cal;
  if (o.sky_pixel) {
    const auto [x, y] = two_numbers(*o.sky_pixel, "--sky-pixel");
    if (!(x >= 0.0 && x < layout.width() && y >= 0.0 && y < layout.height()))
      throw UsageError("--sky-pixel " + *o.sky_pixel + ": outside the " + std::to_string(layout.width()) + "x" +
                       std::to_string(layout.height()) + " probe");
    cal = calibrate_at_pixel(img, layout, weights, k, model, static_cast<int>(x), static_cast<int>(y));
    *how = "--sky-pixel";
  } else if (o.sky_point != "auto") {
    const auto [az, el] = two_numbers(o.sky_point, "--sky-point");
    if (!(el > 0.0 && el <= 90.0)) throw UsageError("--sky-point: the elevation must be within (0, 90] degrees");
    double px = 0, py = 0;
    layout.image_point(direction_from_deg(az, el), &px, &py);
    cal = calibrate_at_pixel(img, layout, weights, k, model, std::min(static_cast<int>(px), layout.width() - 1),
                             std::min(static_cast<int>(py), layout.height() - 1));
    *how = "--sky-point";
  } else if (fitted) {
    cal.zenith_nits = fitted->zenith_nits;
    cal.samples_used = fitted->samples;
    *how = "the fit's zenith luminance";
  } else {
    cal = calibrate_auto(samples, model);
    *how = "auto";
  }
  return cal;
}

}  // namespace

int find_sun(const LightsDocument& doc) {
  int best = -1;
  for (std::size_t n = 0; n < doc.lights.size(); ++n)
    if (doc.lights[n].kind == "sun" && !doc.lights[n].baked &&
        (best < 0 || doc.lights[n].illuminance_lux > doc.lights[best].illuminance_lux))
      best = static_cast<int>(n);
  return best;
}

ReconstructedSun reconstruct_sun(const CaptureContext& c, const std::optional<Vec3>& extracted, const std::string& input) {
  ReconstructedSun r;
  r.direction = direction_from_deg(c.sun.azimuth_deg - c.orientation_deg, c.sun_elevation_deg);
  const std::string where = "the solar position at " + format_iso8601(c.time.utc) + " (elevation " +
                            format_fixed(c.sun_elevation_deg, 2) + "°, compass azimuth " + format_fixed(c.sun.azimuth_deg, 2) +
                            "°) turned by the orientation " + format_fixed(c.orientation_deg, 2) + "°";
  if (!extracted) {
    r.placed = where + "; no sun was extracted";
    return r;
  }
  r.difference_deg = angle_between_deg(r.direction, *extracted);
  // Why 10°: a probe's sun stands within a degree of the solar position once place, time and
  // orientation are right; 10° away is another light, or one of them is wrong.
  r.extracted_is_sun = *r.difference_deg <= 10.0;
  if (!r.extracted_is_sun && !c.derived.empty())
    throw DataError(input, "the computed sun (elevation " + format_fixed(c.sun_elevation_deg, 2) + ", compass azimuth " +
                               format_fixed(c.sun.azimuth_deg, 2) + ") is " + format_fixed(*r.difference_deg, 2) +
                               " degrees from the extracted one, from which the " +
                               (c.derived.size() == 2 ? "time and orientation were" : c.derived[0].substr(0, c.derived[0].find(' ')) + " was") +
                               " derived: wrong place, time or orientation");
  r.placed = where + (r.extracted_is_sun ? "; the extracted sun, " + format_fixed(*r.difference_deg, 2) + "° away, moved there"
                                         : "; the extracted sun, " + format_fixed(*r.difference_deg, 2) +
                                               "° away, is not the sun and stays a bright source");
  if (!r.extracted_is_sun)
    r.warning = "the computed sun is " + format_fixed(*r.difference_deg, 2) +
                " degrees from the extracted one, which stays a bright source: a new sun is placed by the solar "
                "position (if the probe shows its sun there, check the place, time and orientation)";
  else if (*r.difference_deg > 2.0)
    r.warning = "the computed sun is " + format_fixed(*r.difference_deg, 2) +
                " degrees from the extracted one: check the place, time and orientation";
  return r;
}

std::optional<SkySpec> named_sky(const ReconstructOptions& o) {
  if (o.fits()) return std::nullopt;
  return o.sky == "ies-clear" ? ies_sky_spec(IesSky::kClear) : parse_sky_spec(o.sky);
}

std::vector<unsigned char> sky_mask(const Image& m, const Image& img, const std::string& mask_path) {
  if (m.width() != img.width() || m.height() != img.height())
    throw DataError(mask_path, "the mask is " + std::to_string(m.width()) + "x" + std::to_string(m.height()) +
                                   ", the probe " + std::to_string(img.width()) + "x" + std::to_string(img.height()));
  std::vector<unsigned char> mask(m.pixel_count());
  for (std::size_t n = 0; n < mask.size(); ++n) mask[n] = m.plane(0)[n] > 0.5f;
  return mask;
}

std::vector<SkySample> probe_sky_samples(const Image& img, const Layout& layout, const std::array<double, 3>& weights,
                                         double nits_per_unit, const Vec3& sun, const ReconstructOptions& o) {
  float max_channel = 0;
  for (int ch = 0; ch < 3; ++ch)
    for (std::size_t n = 0; n < img.pixel_count(); ++n) max_channel = std::max(max_channel, img.plane(ch)[n]);
  SkySampleOptions so;
  so.count = o.samples;
  so.sun = sun;
  so.mask = o.mask;
  // Why: a clipped sky pixel (the camera's maximum) is no measurement of the sky.
  so.clip_level = 0.999 * max_channel;
  return sample_sky(img, layout, weights, nits_per_unit, so);
}

std::optional<SkyFitResult> fit_probe_sky(const std::vector<SkySample>& samples, const Vec3& sun,
                                          const ReconstructOptions& o, const std::string& input) {
  if (!o.fits()) return std::nullopt;
  try {
    return o.sky == "fit" ? fit_cie_sky(samples, sun, o.fit) : fit_standard_type(samples, sun, o.fit);
  } catch (const DataError& e) {
    throw DataError(input, e.what());
  }
}

SkyReconstruction reconstruct_sky(Image* img, const Layout& layout, const std::array<double, 3>& weights, double k,
                                  const Vec3& sun, double solar_elevation_deg, int day_of_year,
                                  const std::vector<SkySample>& samples, const std::optional<SkyFitResult>& fitted,
                                  const ReconstructOptions& o, const std::string& input) {
  SkyReconstruction r;
  const bool fit = o.sky == "fit";
  if (fitted) {
    r.spec = fit ? SkySpec::cie_custom(fitted->coefficients) : SkySpec::cie_standard(fitted->standard_type);
    // Why the median residual: it measures how well the model describes the visible sky whatever
    // the loss scale (real skies deviate by several per cent per pixel, so most pixels may lie
    // beyond a 2 % scale while the fit is good); half the sky off by more than 28 % is no fit.
    if (fitted->median_abs_residual > kMaxMedianResidual)
      throw DataError(input, "the " + std::string(fit ? "fitted CIE sky" : "best standard sky (cie:" +
                                 std::to_string(fitted->standard_type) + ")") + " is off by more than " +
                                 format_fixed(100.0 * (std::exp(fitted->median_abs_residual) - 1.0), 0) +
                                 " % on half of the visible sky: the model cannot fit this sky (give --mask, or "
                                 "name a model with --sky)");
  } else {
    r.spec = *named_sky(o);
  }
  const SkyModel model(r.spec, sun);
  r.condition = o.daylight ? *o.daylight
                           : daylight_condition(fit ? SkySpec::cie_standard(fitted->nearest_type) : r.spec);
  try {
    r.calibration = calibrate(*img, layout, weights, k, model, samples, fitted, o, &r.calibration_how);
  } catch (const DataError& e) {
    throw DataError(input, e.what());
  }
  r.calibration_point = r.calibration_how != "the fit's zenith luminance";
  const double alpha = solar_elevation_deg * kDeg;
  r.model_zenith_nits = model_zenith_nits(model, r.condition, alpha);
  DaylightOptions dl;
  dl.day_of_year = day_of_year;
  // Why Kasten–Young: RP-21's secant air mass diverges towards the horizon (probe-sky's choice too).
  dl.air_mass = AirMassModel::kKastenYoung1989;
  r.model_direct_normal_lux = ies_direct_normal_lux(r.condition, alpha, dl);
  const double lz_map = r.calibration.zenith_nits;
  r.nits_per_unit_in = k;
  r.nits_per_unit = o.scale_to_model ? k * r.model_zenith_nits / lz_map : k;
  r.sun_illuminance_lux =
      o.scale_to_model ? r.model_direct_normal_lux : r.model_direct_normal_lux * lz_map / r.model_zenith_nits;
  r.sky_zenith_nits = o.scale_to_model ? r.model_zenith_nits : lz_map;  // absolute, cd/m²

  // The image: sky replaced where asked (in the map's own units), then its new nits per unit.
  const auto chroma = sky_chromaticity(*img, weights, samples);
  r.replaced_rows = replace_sky(img, layout, weights, k, model, lz_map, chroma, o.replace, o.mask, o.occluder_ratio,
                                &r.replaced_pixels);
  r.sky_horizontal_lux = measure(*img, layout, weights).horizontal_up() * r.nits_per_unit;
  return r;
}

double rescale_lights(LightsDocument* doc, int sun_index, const std::array<double, 3>& weights, const Vec3& sun,
                      const SkyReconstruction& r) {
  const double k = r.nits_per_unit_in, k_out = r.nits_per_unit;
  const double lights_k = doc->probe.nits_per_unit > 0.0 ? doc->probe.nits_per_unit : k;
  Light& s = doc->lights[sun_index];
  const Vec3 seen = s.direction.normalized();
  const double sun_map_e = s.illuminance_lux * k / lights_k;  // the map's sun at the probe's K
  for (std::size_t n = 0; n < doc->lights.size(); ++n)
    if (static_cast<int>(n) != sun_index) doc->lights[n].illuminance_lux *= k_out / lights_k;
  const double y_old = weights[0] * s.rgb_irradiance[0] + weights[1] * s.rgb_irradiance[1] + weights[2] * s.rgb_irradiance[2];
  const double y_new = r.sun_illuminance_lux / k_out;
  for (int ch = 0; ch < 3; ++ch)
    s.rgb_irradiance[ch] = y_old > 0.0 ? s.rgb_irradiance[ch] * y_new / y_old : y_new / (weights[0] + weights[1] + weights[2]);
  s.extra["map_illuminance_lux"] = round_sig6(sun_map_e);
  if (s.illuminance_lux > 0.0) s.extra["extracted_direction"] = {seen.x, seen.y, seen.z};
  s.direction = sun;
  azimuth_elevation_deg(sun, &s.azimuth_deg, &s.elevation_deg);
  s.illuminance_lux = r.sun_illuminance_lux;
  doc->probe.nits_per_unit = k_out;
  doc->sky_horizontal_lux = r.sky_horizontal_lux;
  return sun_map_e;
}

}  // namespace probe
