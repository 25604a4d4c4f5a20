// Panoramic layouts (docs/conventions.md, Layouts): each maps image points to world directions and
// back, and gives every pixel its exact solid angle and exact cosine-weighted (horizontal) weight.
// World frame: right-handed, +Y up; the lat-long centre column looks along −Z, +X to its right.
// Pixel (i, j) covers the image square [i, i+1] × [j, j+1]; its centre is (i + ½, j + ½).
#pragma once

#include <Imath/ImathVec.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probe {

using Vec3 = Imath::V3d;

enum class LayoutKind { kLatLong, kMirrorBall, kAngular, kCubeVCross, kCubeHCross, kCubeStrip,
                        kEqualArea };

// Command-line and metadata names: latlong, mirrorball, angular, cube-vcross, cube-hcross,
// cube-strip, equal-area.
std::string_view layout_name(LayoutKind kind);
// Throws UsageError naming the accepted values.
LayoutKind parse_layout(std::string_view name);
// From the image size and, when present, the EXR envmap attribute ("latlong" or "cube") or our
// probe:layout attribute; a recognised attribute wins over the size. Returns nothing when the
// size does not decide it: in particular W = H, which is a mirror ball, an angular map or an
// equal-area square (callers ask for --layout), and sizes that do not divide exactly.
std::optional<LayoutKind> detect_layout(int width, int height,
                                        const std::optional<std::string>& attribute);

// Geometry of one layout at one size. Immutable and cheap to copy except for lat-long, which
// keeps three per-row tables (3 × height doubles). Safe to share between threads.
//
// Per-layout conventions, (u, v) ∈ [−1, 1]² being the image square with v up:
//   latlong      column centre φ = 360°((i+½)/W − ½), row centre e = 90° − 180°(j+½)/H.
//   mirrorball   θ from −Z = 2 asin r, d = (sin θ u/r, sin θ v/r, −cos θ): centre −Z, rim +Z,
//                +X right of centre (HDRShop; a raw photograph of a ball is this image flipped
//                left-right, see layout_disc.cpp).
//   angular      the same with θ = π r (Debevec light probe).
//   cube-*       gnomonic faces, pixel edges on the face edges (a face of F pixels spans
//                [−1, 1] exactly). Crosses are unfolded around the front face (−Z), seen from
//                inside; the vertical cross stores the back face upside down. The strip is
//                OpenEXR's envmap=cube (+X, −X, +Y, −Y, +Z, −Z of OpenEXR's frame, which is ours
//                turned 180° about +Y), but see layout_cube.cpp for its pixel-centre convention.
//   equal-area   Clarberg's octahedral equal-area square as pbrt-v4 reads it (N × N, every pixel
//                4π/N² sr): the zenith at the centre, the horizon the inscribed diamond, the nadir
//                the corners; pbrt's map frame (x', y', z') is our (Z, X, Y), a rotation, so the
//                image is not mirrored (layout_equal_area.cpp).
class Layout {
 public:
  // Throws DataError (with an empty path; callers add it) when width × height cannot hold the
  // layout: lat-long needs W = 2H, mirror ball, angular and equal-area W = H, crosses 3:4 / 4:3, strip 1:6.
  Layout(LayoutKind kind, int width, int height);

  LayoutKind kind() const { return kind_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Cube face edge in pixels (0 for non-cube layouts).
  int face_size() const { return face_; }

  // Unit direction seen at continuous image point (x, y) (pixel units, origin at the top-left
  // corner). Returns false outside the layout's domain (outside [0, W] × [0, H], mirror-ball
  // corners, unused cross cells).
  bool direction(double x, double y, Vec3* d) const;
  // Continuous image point at which direction d (need not be unit; must be non-zero) is seen,
  // in [0, W] × [0, H]. Always succeeds. Seams (lat-long φ = 180°, cube edges, the disc rim
  // which is the single direction +Z) give one of the valid points.
  void image_point(const Vec3& d, double* x, double* y) const;

  // Exact solid angle (sr) of pixel (i, j) ∩ domain; 0 for masked pixels.
  double solid_angle(int i, int j) const;
  // Exact ∫ max(0, d_y) dΩ over the pixel (sr): its weight in the horizontal illuminance of the
  // upper hemisphere. down_weight is ∫ max(0, −d_y) dΩ (downward-facing normal).
  double up_weight(int i, int j) const;
  double down_weight(int i, int j) const;
  // The three weights of every pixel of row j (0 ≤ j < height), width() values each, into
  // caller-provided arrays; any pointer may be null. The fast path for whole-image passes:
  // lat-long O(W) copies, other layouts share work between neighbouring pixels.
  void row_weights(int j, double* omega, double* up, double* down) const;
  // Lat-long only (false otherwise, and for j outside the image): every pixel of row j has the
  // same three weights, which this gives without filling a row (the per-pixel loops of the
  // streaming passes then read scalars; the values are row_weights' own, bit for bit).
  bool uniform_row_weights(int j, double* omega, double* up, double* down) const {
    if (kind_ != LayoutKind::kLatLong || j < 0 || j >= height_) return false;
    *omega = band_omega_[j];
    *up = band_up_[j];
    *down = band_down_[j];
    return true;
  }
  // True when the pixel has a non-zero solid angle. A valid pixel on the rim of a disc layout
  // may have its centre outside the disc (direction(i + ½, j + ½) false): take the nearest
  // point of the domain, or sub-sample.
  bool valid(int i, int j) const;
  // Unit direction representing pixel (i, j): its centre's, or for a rim pixel whose centre lies
  // outside the disc, the mean of its sub-samples inside. False for masked pixels.
  bool pixel_direction(int i, int j, Vec3* d) const;

  // Sum of solid_angle over all pixels: 4π for every layout (to rounding). O(H) for lat-long,
  // O(W × H) otherwise.
  double total_solid_angle() const;

 private:
  LayoutKind kind_;
  int width_;
  int height_;
  int face_ = 0;
  // Lat-long only: the exact band weights of each row (sr).
  std::vector<double> band_omega_;
  std::vector<double> band_up_;
  std::vector<double> band_down_;
};

// The pixels adjacent to (i, j) on the sphere — image neighbours where the image is continuous,
// and across lat-long seams and poles, cube-face edges and disc rims where it is not — appended
// to out as j · width + i. Never (i, j) itself; may repeat a pixel.
void sphere_neighbours(const Layout& layout, int i, int j, std::vector<std::int64_t>* out);

// Size of a layout holding about the same angular resolution as a lat-long map of width
// latlong_width (cube faces of W/4, balls and equal-area squares of W/2).
void default_size(LayoutKind kind, int latlong_width, int* width, int* height);

}  // namespace probe
