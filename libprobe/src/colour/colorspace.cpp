#include "probe/colour/colorspace.h"

#include "core/data_paths.h"
#include "colour/ocio_support.h"
#include "probe/core/error.h"

#include <cmath>
#include <cstdlib>

namespace probe {
namespace {

// The config's scene-referred CIE XYZ (D65 white at Y = 1), where luminance is read off.
constexpr const char* kXyzColorspace = "cie_xyz_d65";

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;  // rows

double det(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Solves m · s = v by Cramer's rule (3×3, well conditioned for real primaries).
Vec3 solve(const Mat3& m, const Vec3& v) {
  const double d = det(m);
  Vec3 s{};
  for (int col = 0; col < 3; ++col) {
    Mat3 mc = m;
    for (int row = 0; row < 3; ++row) mc[row][col] = v[row];
    s[col] = det(mc) / d;
  }
  return s;
}

// XYZ with Y = 1 of chromaticity xy.
Vec3 xyz_of(const std::array<double, 2>& xy) {
  return {xy[0] / xy[1], 1.0, (1.0 - xy[0] - xy[1]) / xy[1]};
}

void check_scene_colour(const OCIO::ColorSpace& cs) {
  if (cs.isData())
    throw UsageError("colour space \"" + std::string(cs.getName()) +
                     "\" holds non-colour data; it has no luminance");
  if (cs.getReferenceSpaceType() == OCIO::REFERENCE_SPACE_DISPLAY)
    throw UsageError("colour space \"" + std::string(cs.getName()) +
                     "\" is display-referred; give the scene-linear space of the pixels");
}

}  // namespace

std::string ocio_config_path() {
  return data_paths::first_existing_file(data_paths::current().ocio_config);
}

std::vector<std::string> colorspace_names() {
  const auto config = ocio_config();
  std::vector<std::string> names;
  for (int i = 0; i < config->getNumColorSpaces(); ++i)
    names.emplace_back(config->getColorSpaceNameByIndex(i));
  return names;
}

std::array<double, 3> luminance_weights(const Chromaticities& c) {
  // Why: SMPTE RP 177-1993 §3.3. The RGB→XYZ matrix is P · diag(S), P's columns being each
  // primary's XYZ at Y = 1, and S = P⁻¹ · W so that RGB (1,1,1) gives the white W (Y = 1).
  // P's middle row is all ones, so the matrix's Y row — the luminance weights — is S itself.
  for (const auto* xy : {&c.red, &c.green, &c.blue, &c.white})
    if (!(std::fabs((*xy)[1]) > 1e-9))
      throw DataError("", "degenerate chromaticities: a y coordinate is 0");
  const Vec3 r = xyz_of(c.red), g = xyz_of(c.green), b = xyz_of(c.blue);
  const Mat3 p{{{r[0], g[0], b[0]}, {r[1], g[1], b[1]}, {r[2], g[2], b[2]}}};
  if (!(std::fabs(det(p)) > 1e-12))
    throw DataError("", "degenerate chromaticities: the primaries are collinear");
  return solve(p, xyz_of(c.white));
}

std::array<double, 3> luminance_weights(const std::string& colorspace) {
  const auto config = ocio_config();
  const auto src = find_colorspace(*config, colorspace);
  check_scene_colour(*src);
  const auto xyz = config->getColorSpace(kXyzColorspace);
  if (!xyz)
    throw UsageError(std::string("the OCIO config has no scene-referred colour space \"") +
                         kXyzColorspace + "\" to measure luminance in",
                     ocio_config_path());
  const auto cpu = with_ocio_errors(
      [&] { return config->getProcessor(src, xyz)->getDefaultCPUProcessor(); });
  std::array<double, 3> weights{};
  for (int i = 0; i < 3; ++i) {
    float rgb[3] = {0.0f, 0.0f, 0.0f};
    rgb[i] = 1.0f;
    cpu->applyRGB(rgb);
    weights[i] = rgb[1];
  }
  return weights;
}

std::optional<Chromaticities> chromaticities_of(const std::string& colorspace) {
  // Sources: ITU-R BT.709, SMPTE EG 432-1 (P3-D65), ITU-R BT.2020, SMPTE ST 2065-1 (AP0) and
  // Academy S-2014-004 (AP1, ACES white).
  struct Entry { const char* name; Chromaticities c; };
  static const Entry kTable[] = {
      {"lin_rec709", {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, {0.3127, 0.3290}}},
      {"lin_p3d65", {{0.680, 0.320}, {0.265, 0.690}, {0.150, 0.060}, {0.3127, 0.3290}}},
      {"lin_rec2020", {{0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}, {0.3127, 0.3290}}},
      {"acescg", {{0.713, 0.293}, {0.165, 0.830}, {0.128, 0.044}, {0.32168, 0.33767}}},
      {"aces2065-1", {{0.7347, 0.2653}, {0.0, 1.0}, {0.0001, -0.0770}, {0.32168, 0.33767}}},
  };
  const auto config = ocio_config();
  const std::string name = find_colorspace(*config, colorspace)->getName();
  for (const Entry& e : kTable)
    if (name == e.name) return e.c;
  return std::nullopt;
}

void convert_colorspace(Image& img, const std::string& from, const std::string& to, int threads) {
  const auto config = ocio_config();
  const auto src = find_colorspace(*config, from);
  const auto dst = find_colorspace(*config, to);
  const auto processor = with_ocio_errors([&] { return config->getProcessor(src, dst); });
  img.meta.colorspace = dst->getName();
  if (std::string(src->getName()) != dst->getName()) img.meta.chromaticities.reset();
  if (processor->isNoOp() || img.empty()) return;
  const auto cpu = with_ocio_errors([&] { return processor->getDefaultCPUProcessor(); });
  const int w = img.width();
  parallel_row_strips(img.height(), threads, [&](int y0, int y1) {
    const std::size_t first = static_cast<std::size_t>(y0) * w;
    OCIO::PlanarImageDesc strip(img.plane(0) + first, img.plane(1) + first, img.plane(2) + first,
                                nullptr, w, y1 - y0);
    cpu->apply(strip);  // Why no lock: CPUProcessor::apply is const and re-entrant
  });
}

}  // namespace probe
