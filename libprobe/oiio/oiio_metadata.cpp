// Probe metadata (docs/conventions.md, Image metadata) on OIIO attributes, and its JSON fallback
// for TIFF.
#include "oiio_formats.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <optional>

namespace probe {
namespace {

constexpr const char* kLayout = "probe:layout";
constexpr const char* kOrientation = "probe:orientation";
constexpr const char* kNitsPerUnit = "probe:nitsPerUnit";
constexpr const char* kColorspace = "probe:colorspace";
constexpr const char* kLights = "probe:lights";
constexpr const char* kChromaticities = "chromaticities";
constexpr const char* kDescription = "ImageDescription";
const OIIO::TypeDesc kChromaticitiesType(OIIO::TypeDesc::FLOAT, 8);

// True for the JSON this file writes into a TIFF's ImageDescription: an object holding at least
// one probe key (capture extras travel only alongside them).
bool is_probe_json(const nlohmann::json& doc) {
  if (!doc.is_object()) return false;
  for (const auto& item : doc.items())
    if (item.key().rfind("probe:", 0) == 0 || item.key() == kChromaticities) return true;
  return false;
}

std::optional<std::string> string_attribute(const OIIO::ImageSpec& spec, const char* name) {
  const OIIO::ParamValue* p = spec.find_attribute(name, OIIO::TypeString);
  if (!p) return std::nullopt;
  return p->get_string();
}

// A float attribute, or a string one holding a number (PNG keeps only text chunks).
std::optional<double> number_attribute(const OIIO::ImageSpec& spec, const char* name) {
  const OIIO::ParamValue* p = spec.find_attribute(name);
  if (!p) return std::nullopt;
  if (p->type() == OIIO::TypeString) {
    const std::string text = p->get_string();
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0') return std::nullopt;
    return v;
  }
  if (p->type().basetype == OIIO::TypeDesc::FLOAT || p->type().basetype == OIIO::TypeDesc::DOUBLE)
    return p->get_float();
  return std::nullopt;
}

Chromaticities chromaticities_from(const float c[8]) {
  Chromaticities out;
  out.red = {c[0], c[1]};
  out.green = {c[2], c[3]};
  out.blue = {c[4], c[5]};
  out.white = {c[6], c[7]};
  return out;
}

// The ImageDescription JSON written for TIFF; ignored unless it is an object with probe keys,
// since other writers put free text there.
void read_description_json(const OIIO::ImageSpec& spec, ImageMeta& meta) {
  const auto text = string_attribute(spec, kDescription);
  if (!text || text->empty() || (*text)[0] != '{') return;
  const nlohmann::json doc = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!is_probe_json(doc)) return;
  for (const auto& [key, value] : doc.items()) {
    if (key == kLayout && value.is_string()) meta.layout = value.get<std::string>();
    else if (key == kOrientation && value.is_number()) meta.orientation_deg = value.get<double>();
    else if (key == kNitsPerUnit && value.is_number()) meta.nits_per_unit = value.get<double>();
    else if (key == kColorspace && value.is_string()) meta.colorspace = value.get<std::string>();
    else if (key == kLights && value.is_string()) meta.lights_json = value.get<std::string>();
    else if (key == kChromaticities && value.is_array() && value.size() == 8) {
      float c[8];
      for (int i = 0; i < 8; ++i) c[i] = value[i].get<float>();
      meta.chromaticities = chromaticities_from(c);
    } else if (value.is_string()) {
      meta.extra[key] = value.get<std::string>();
    }
  }
}

}  // namespace

void read_meta_from_spec(const OIIO::ImageSpec& spec, ImageMeta& meta) {
  read_description_json(spec, meta);
  if (auto v = string_attribute(spec, kLayout)) meta.layout = *v;
  if (auto v = number_attribute(spec, kOrientation)) meta.orientation_deg = *v;
  if (auto v = number_attribute(spec, kNitsPerUnit)) meta.nits_per_unit = *v;
  if (auto v = string_attribute(spec, kColorspace)) meta.colorspace = *v;
  if (auto v = string_attribute(spec, kLights)) meta.lights_json = *v;
  if (const auto* p = spec.find_attribute(kChromaticities, kChromaticitiesType))
    meta.chromaticities = chromaticities_from(static_cast<const float*>(p->data()));
  // Why not meta.colorspace: OIIO says "sRGB" / "Linear", which need not be names in the OCIO
  // config, and meta.colorspace is looked up there.
  if (auto v = string_attribute(spec, "oiio:ColorSpace")) meta.extra["oiio:ColorSpace"] = *v;
}

void write_meta_to_spec(const ImageMeta& meta, const std::string& format, OIIO::ImageSpec& spec) {
  nlohmann::json doc = nlohmann::json::object();
  auto put_string = [&](const char* key, const std::string& value) {
    spec.attribute(key, value);
    doc[key] = value;
  };
  auto put_number = [&](const char* key, double value) {
    spec.attribute(key, static_cast<float>(value));  // EXR float attributes (docs/conventions.md)
    doc[key] = value;
  };
  if (meta.layout) put_string(kLayout, *meta.layout);
  if (meta.orientation_deg) put_number(kOrientation, *meta.orientation_deg);
  if (meta.nits_per_unit) put_number(kNitsPerUnit, *meta.nits_per_unit);
  if (meta.colorspace) put_string(kColorspace, *meta.colorspace);
  if (!meta.lights_json.empty()) put_string(kLights, meta.lights_json);
  if (meta.chromaticities) {
    const Chromaticities& c = *meta.chromaticities;
    const float v[8] = {float(c.red[0]),   float(c.red[1]),   float(c.green[0]), float(c.green[1]),
                        float(c.blue[0]),  float(c.blue[1]),  float(c.white[0]), float(c.white[1])};
    spec.attribute(kChromaticities, kChromaticitiesType, v);
    doc[kChromaticities] = std::vector<float>(v, v + 8);
  }
  // Why only into EXR attributes and the TIFF JSON: a free-form capture key written as an OIIO
  // attribute could collide with one the writer interprets (compression, Orientation, ...).
  for (const auto& [key, value] : meta.extra) {
    if (key.rfind("oiio:", 0) == 0) continue;  // OIIO's own, re-derived by its writers
    doc[key] = value;
    if (format == "openexr") spec.attribute(key, value);
  }
  if (format == "tiff" && is_probe_json(doc)) spec.attribute(kDescription, doc.dump());
}

}  // namespace probe
