// Colour spaces through OpenColorIO (docs/conventions.md, Units): which config the suite uses,
// luminance weights derived from primaries (never a constant table), and in-place conversion of
// planar images. Colour-space names are those of the OCIO config; ours (data/ocio/config.ocio) has
// lin_rec709 (the default), acescg, aces2065-1, lin_p3d65, lin_rec2020, cie_xyz_d65 and raw.
#pragma once

#include "probe/core/image.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace probe {

// The OCIO config file: $OCIO when set and non-empty (used as given, so a wrong $OCIO is an
// error rather than silently ignored); else, for an executable inside the build tree, the source
// tree's data/ocio/config.ocio; else the installed one (PROBE_DATADIR/ocio/config.ocio, or that
// of a relocated installation). The policy is src/core/data_paths.h's.
// The config is loaded once per process, at first use, from the path this returns then.
std::string ocio_config_path();

// The config's colour-space names (canonical, not aliases or roles), in config order.
// Throws IoError(66) / DataError(65) when the config file is missing / malformed.
std::vector<std::string> colorspace_names();

// Luminance Y of RGB (1,0,0), (0,1,0), (0,0,1) for primaries and white given as CIE xy: the Y row
// of the RGB→XYZ matrix normalised so that RGB white has Y = 1 (so the weights sum to 1).
// Linear Rec.709 with BT.709's D65 (0.3127, 0.3290): 0.2126390, 0.7151687, 0.0721923.
// Throws DataError when the chromaticities are degenerate (a y of 0, collinear primaries).
std::array<double, 3> luminance_weights(const Chromaticities& chromaticities);

// The same through the OCIO config: Y after converting each primary to the config's scene-
// referred "cie_xyz_d65". Identical (to float precision) to the chromaticity form for D65-white
// spaces; for spaces with another white (acescg, aces2065-1) the config's Bradford adaptation to
// D65 shifts individual weights (acescg: 0.2676722, 0.6743400, 0.0579878 against the un-adapted
// 0.2722287, 0.6740818, 0.0536895) while white keeps Y = 1. Prefer the chromaticity form when a
// file states its primaries: photometric luminance is the un-adapted Y.
// Accepts names, aliases and roles. Throws UsageError for an unknown name (listing the known
// ones), a data or display colour space, or a config without "cie_xyz_d65".
std::array<double, 3> luminance_weights(const std::string& colorspace);

// The true (un-adapted) primaries and white of the colour spaces the shipped config defines
// (lin_rec709, lin_p3d65, lin_rec2020, acescg, aces2065-1), by name or alias; nothing for other
// spaces. Written into EXR chromaticities after a conversion, and preferred for luminance.
std::optional<Chromaticities> chromaticities_of(const std::string& colorspace);

// Converts img's pixels from one colour space to another in place, in strips on `threads`
// threads (0: one per core). Sets img.meta.colorspace to `to` (its canonical name) and clears
// img.meta.chromaticities, which described the old primaries. Throws UsageError for unknown names.
void convert_colorspace(Image& img, const std::string& from, const std::string& to,
                        int threads = 0);

}  // namespace probe
