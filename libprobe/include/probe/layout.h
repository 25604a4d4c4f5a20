// Panoramic layouts (DESIGN §3): each maps image points to world directions and back, and
// gives every pixel its exact solid angle and exact cosine-weighted (horizontal) weight.
// World frame: right-handed, +Y up; the lat-long centre column looks along −Z, +X to its right.
// Pixel (i, j) covers the image square [i, i+1] × [j, j+1]; its centre is (i + ½, j + ½).
#pragma once

#include <Imath/ImathVec.h>

#include <optional>
#include <string>
#include <string_view>

namespace probe {

using Vec3 = Imath::V3d;

enum class LayoutKind { kLatLong, kMirrorBall, kAngular, kCubeVCross, kCubeHCross, kCubeStrip };

// Command-line and metadata names: latlong, mirrorball, angular, cube-vcross, cube-hcross, cube-strip.
std::string_view layout_name(LayoutKind kind);
// Throws UsageError naming the accepted values.
LayoutKind parse_layout(std::string_view name);
// From the image size and, when present, the EXR envmap attribute ("latlong" or "cube") or our
// probe:layout attribute. Returns nothing when the size does not decide it.
std::optional<LayoutKind> detect_layout(int width, int height,
                                        const std::optional<std::string>& attribute);

class Layout {
 public:
  // Throws DataError (with an empty path; callers add it) when width × height cannot hold the
  // layout: lat-long needs W = 2H, mirror ball and angular W = H, crosses 3:4 / 4:3, strip 1:6.
  Layout(LayoutKind kind, int width, int height);

  LayoutKind kind() const { return kind_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // Cube face edge in pixels (0 for non-cube layouts).
  int face_size() const { return face_; }

  // Unit direction seen at continuous image point (x, y) (pixel units, origin at the top-left
  // corner). Returns false outside the layout's domain (mirror-ball corners, unused cross cells).
  bool direction(double x, double y, Vec3* d) const;
  // Continuous image point at which direction d (need not be unit) is seen. Always succeeds.
  void image_point(const Vec3& d, double* x, double* y) const;

  // Exact solid angle (sr) of pixel (i, j) ∩ domain; 0 for masked pixels.
  double solid_angle(int i, int j) const;
  // Exact ∫ max(0, d_y) dΩ over the pixel (sr): its weight in the horizontal illuminance of the
  // upper hemisphere. down_weight is ∫ max(0, −d_y) dΩ (downward-facing normal).
  double up_weight(int i, int j) const;
  double down_weight(int i, int j) const;
  // True when the pixel has a non-zero solid angle.
  bool valid(int i, int j) const { return solid_angle(i, j) > 0.0; }

  // Sum of solid_angle over all pixels: 4π for every layout (to rounding).
  double total_solid_angle() const;

 private:
  LayoutKind kind_;
  int width_;
  int height_;
  int face_ = 0;
};

// Size of a layout holding about the same angular resolution as a lat-long map of width
// latlong_width (cube faces of W/4, balls of W/2).
void default_size(LayoutKind kind, int latlong_width, int* width, int* height);

}  // namespace probe
