// Cube layouts: six gnomonic faces of F × F pixels laid out in a grid of F × F cells.
//
// Each face is described by its place in the grid and by the frame in which a point (s, t) of
// the face (s to the right, t down in the image, both in [−1, 1]) sees the direction
// n + s·U + t·V (n the face normal, U and V signed axes, U × V = n so no face is mirrored).
// A face of F pixels spans [−1, 1] exactly: pixel X covers s ∈ [2X/F − 1, 2(X+1)/F − 1].
//
// OpenEXR's envmap=cube (ImfEnvmap.cpp, namespace CubeMap): faces +X, −X, +Y, −Y, +Z, −Z of
// OpenEXR's frame stacked top to bottom; OpenEXR's frame is ours turned 180° about +Y
// (d_ours = (−x, y, −z)), so its +Z is our front −Z. Its per-face orientation, read from
// CubeMap::direction and CubeMap::pixelPosition, is in kStrip below. ⚠ OpenEXR places pixel
// *centres* on the face edges: pixel index p ↔ face coordinate 2p/(F − 1) − 1 (and its lat-long
// likewise puts pixel centres on the poles and on φ = ±180°). We keep pixel *edges* on the face
// edges, which is what makes solid angles sum to 4π; the two differ by at most half a pixel
// (the face scale differs by F/(F − 1)).
#include "core/layout_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace probe::layout_detail {

namespace {

struct Axis {
  int index;  // 0 = X, 1 = Y, 2 = Z
  int sign;   // +1 or −1
};

struct FaceCell {
  int col;
  int row;
  Axis n;
  Axis u;
  Axis v;
};

// Faces are indexed by their normal in our frame: 0 +X, 1 −X, 2 +Y, 3 −Y, 4 +Z, 5 −Z
// (index = 2 × axis + (sign < 0)).
struct CubeNet {
  int cols;
  int rows;
  std::array<FaceCell, 6> faces;
  // Face index of each grid cell (row-major, cols × rows ≤ 12), −1 for an unused cell.
  std::array<int, 12> cell_face;
};

constexpr CubeNet make_net(int cols, int rows, std::array<FaceCell, 6> faces) {
  CubeNet net{cols, rows, faces, {}};
  for (int& c : net.cell_face) c = -1;
  for (int f = 0; f < 6; ++f) net.cell_face[faces[f].row * cols + faces[f].col] = f;
  return net;
}

constexpr Axis kPosX{0, 1}, kNegX{0, -1}, kPosY{1, 1}, kNegY{1, -1}, kPosZ{2, 1}, kNegZ{2, -1};

// HDRShop vertical cross, unfolded around the front (−Z) face as seen from inside: the up face
// above it, the down face below it, the back face below the down face, hence upside down.
constexpr CubeNet kVCross = make_net(3, 4,
                          {{{2, 1, kPosX, kPosZ, kNegY},
                            {0, 1, kNegX, kNegZ, kNegY},
                            {1, 0, kPosY, kPosX, kNegZ},
                            {1, 2, kNegY, kPosX, kPosZ},
                            {1, 3, kPosZ, kPosX, kPosY},
                            {1, 1, kNegZ, kPosX, kNegY}}});

// Horizontal cross: left, front, right, back in the middle row, all upright.
constexpr CubeNet kHCross = make_net(4, 3,
                          {{{2, 1, kPosX, kPosZ, kNegY},
                            {0, 1, kNegX, kNegZ, kNegY},
                            {1, 0, kPosY, kPosX, kNegZ},
                            {1, 2, kNegY, kPosX, kPosZ},
                            {3, 1, kPosZ, kNegX, kNegY},
                            {1, 1, kNegZ, kPosX, kNegY}}});

// OpenEXR strip. In OpenEXR's frame the faces see (1, −t, s), (−1, −t, −s), (s, 1, −t),
// (s, −1, t), (−s, −t, 1), (s, −t, −1) for rows 0…5; turned into ours by (x, z) → (−x, −z).
constexpr CubeNet kStrip = make_net(1, 6,
                         {{{0, 1, kPosX, kPosZ, kNegY},
                           {0, 0, kNegX, kNegZ, kNegY},
                           {0, 2, kPosY, kNegX, kPosZ},
                           {0, 3, kNegY, kNegX, kNegZ},
                           {0, 5, kPosZ, kNegX, kNegY},
                           {0, 4, kNegZ, kPosX, kNegY}}});

constexpr bool is_pole(const FaceCell& f) { return f.n.index == 1; }

// Every layout keeps "up" along the image's vertical on the side faces (V = ±Y), which the
// weight code below relies on.
constexpr bool sides_upright(const CubeNet& net) {
  for (const FaceCell& f : net.faces) {
    if (!is_pole(f) && (f.v.index != 1 || f.u.index == 1)) return false;
  }
  return true;
}
static_assert(sides_upright(kVCross) && sides_upright(kHCross) && sides_upright(kStrip));

// U × V = n for every face: each is seen from inside the cube, none mirrored.
constexpr bool unmirrored(const CubeNet& net) {
  for (const FaceCell& f : net.faces) {
    if (f.u.index == f.v.index) return false;
    const int c = 3 - f.u.index - f.v.index;
    const int cyclic = (f.v.index - f.u.index + 3) % 3 == 1 ? 1 : -1;
    if (f.n.index != c || f.n.sign != f.u.sign * f.v.sign * cyclic) return false;
  }
  return true;
}
static_assert(unmirrored(kVCross) && unmirrored(kHCross) && unmirrored(kStrip));

const CubeNet& net_of(LayoutKind kind) {
  switch (kind) {
    case LayoutKind::kCubeVCross:
      return kVCross;
    case LayoutKind::kCubeHCross:
      return kHCross;
    default:
      return kStrip;
  }
}

// Face index at grid cell (col, row), −1 for an unused cell.
int face_at(const CubeNet& net, int col, int row) { return net.cell_face[row * net.cols + col]; }

double component(const Vec3& d, int index) { return d[index]; }

void add_axis(Vec3* d, Axis axis, double amount) {
  (*d)[axis.index] += axis.sign * amount;
}

// Face coordinate of pixel edge e (0…F): integer numerator, so X and F−X are exact mirrors.
double face_coord(int e, int face) { return (2.0 * e - face) / face; }

// ---- closed-form corner functions: ∫_0^a ∫_0^b of the density over [0, a] × [0, b] ----
// Gnomonic face at distance 1: dΩ = (1 + a² + b²)^{−3/2} da db; a rectangle's value is
// F(a1,b1) − F(a0,b1) − F(a1,b0) + F(a0,b0).

// Why: ∫∫ (1 + a² + b²)^{−3/2} = atan(ab / √(1 + a² + b²)) (the classic solid angle of a
// rectangle seen from distance 1).
double omega_corner(double a, double b) {
  return std::atan(a * b / std::sqrt(1.0 + a * a + b * b));
}

// Why: on the ±Y faces d_y = ±(1 + a² + b²)^{−1/2}, so the weight is ∫∫ (1 + a² + b²)^{−2}
// = ½ [a/√(1+a²) atan(b/√(1+a²)) + b/√(1+b²) atan(a/√(1+b²))] (differentiate: ∂²/∂a∂b gives
// the integrand; checked numerically in layout_test.cpp).
double pole_corner(double a, double b) {
  const double ra = std::sqrt(1.0 + a * a);
  const double rb = std::sqrt(1.0 + b * b);
  return 0.5 * (a / ra * std::atan(b / ra) + b / rb * std::atan(a / rb));
}

// Why: on a side face with b the upward face coordinate, d_y = b (1 + a² + b²)^{−1/2}, so the
// weight is ∫∫ b (1 + a² + b²)^{−2}: the inner b-integral is −½ (1 + a² + b²)^{−1} and then
// ∫ −½ (1 + b² + a²)^{−1} da = −½ atan(a/√(1+b²)) / √(1+b²).
double side_corner(double a, double b) {
  const double rb = std::sqrt(1.0 + b * b);
  return -0.5 * std::atan(a / rb) / rb;
}

template <typename Corner>
double rect_integral(Corner corner, double a0, double a1, double b0, double b1) {
  if (a1 <= a0 || b1 <= b0) return 0.0;
  // Same association as face_row, so per-pixel and per-row values agree to the bit.
  return std::max(0.0, (corner(a1, b1) - corner(a1, b0)) - (corner(a0, b1) - corner(a0, b0)));
}

// The upward coordinate b = σ t of a side face (σ = V's Y sign) over the pixel's t-range,
// split into its parts above (up) and below (down) the horizon, each mirrored to b ≥ 0.
struct SideRanges {
  double up0, up1, down0, down1;
};

SideRanges side_ranges(const FaceCell& f, double t0, double t1) {
  const double b0 = f.v.sign > 0 ? t0 : -t1;
  const double b1 = f.v.sign > 0 ? t1 : -t0;
  return {std::max(b0, 0.0), std::max(b1, 0.0), std::max(0.0 - b1, 0.0), std::max(0.0 - b0, 0.0)};
}

}  // namespace

bool cube_direction(LayoutKind kind, int face, double x, double y, Vec3* d) {
  const CubeNet& net = net_of(kind);
  const int col = std::min(static_cast<int>(x / face), net.cols - 1);
  const int row = std::min(static_cast<int>(y / face), net.rows - 1);
  const int f = face_at(net, col, row);
  if (f < 0) return false;
  const FaceCell& cell = net.faces[f];
  const double s = 2.0 * (x - col * face) / face - 1.0;
  const double t = 2.0 * (y - row * face) / face - 1.0;
  Vec3 dir(0.0, 0.0, 0.0);
  add_axis(&dir, cell.n, 1.0);
  add_axis(&dir, cell.u, s);
  add_axis(&dir, cell.v, t);
  *d = dir / std::sqrt(1.0 + s * s + t * t);
  return true;
}

void cube_image_point(LayoutKind kind, int face, const Vec3& d, double* x, double* y) {
  const double ax = std::abs(d.x);
  const double ay = std::abs(d.y);
  const double az = std::abs(d.z);
  const int axis = (ax >= ay && ax >= az) ? 0 : (ay >= az ? 1 : 2);
  const double major = component(d, axis);
  const int f = 2 * axis + (major < 0.0 ? 1 : 0);
  const FaceCell& cell = net_of(kind).faces[f];
  const double scale = major != 0.0 ? 1.0 / std::abs(major) : 0.0;
  const double s = cell.u.sign * component(d, cell.u.index) * scale;
  const double t = cell.v.sign * component(d, cell.v.index) * scale;
  *x = face * (cell.col + 0.5 * (s + 1.0));
  *y = face * (cell.row + 0.5 * (t + 1.0));
}

PixelWeights cube_weights(LayoutKind kind, int face, int i, int j) {
  const CubeNet& net = net_of(kind);
  const int f = face_at(net, i / face, j / face);
  PixelWeights w;
  if (f < 0) return w;
  const FaceCell& cell = net.faces[f];
  const int px = i % face;
  const int py = j % face;
  const double s0 = face_coord(px, face), s1 = face_coord(px + 1, face);
  const double t0 = face_coord(py, face), t1 = face_coord(py + 1, face);
  // Why: Ω and the pole weight are symmetric under a ↔ −a, b ↔ −b and a ↔ b, so the face's
  // orientation does not matter for them; the side weight only needs the sign of "up" along t.
  w.omega = rect_integral(omega_corner, s0, s1, t0, t1);
  if (is_pole(cell)) {
    (cell.n.sign > 0 ? w.up : w.down) = rect_integral(pole_corner, s0, s1, t0, t1);
  } else {
    const SideRanges b = side_ranges(cell, t0, t1);
    w.up = rect_integral(side_corner, s0, s1, b.up0, b.up1);
    w.down = rect_integral(side_corner, s0, s1, b.down0, b.down1);
  }
  return w;
}

namespace {

// One face row: corner values at the F + 1 pixel edges along s for two b values, differenced.
template <typename Corner>
void face_row(Corner corner, int face, double b0, double b1, std::vector<double>* out) {
  out->assign(static_cast<std::size_t>(face), 0.0);
  if (b1 <= b0) return;
  double left = corner(face_coord(0, face), b1) - corner(face_coord(0, face), b0);
  for (int x = 0; x < face; ++x) {
    const double a = face_coord(x + 1, face);
    const double right = corner(a, b1) - corner(a, b0);
    (*out)[x] = std::max(0.0, right - left);
    left = right;
  }
}

void put(double* dst, int offset, const std::vector<double>* values, int face) {
  if (!dst) return;
  if (values) {
    std::copy(values->begin(), values->end(), dst + offset);
  } else {
    std::fill(dst + offset, dst + offset + face, 0.0);
  }
}

}  // namespace

void cube_row_weights(LayoutKind kind, int face, int j, double* omega, double* up,
                      double* down) {
  const CubeNet& net = net_of(kind);
  const int row = j / face;
  const int py = j % face;
  const double t0 = face_coord(py, face), t1 = face_coord(py + 1, face);
  // Why: every face of a row shares the same t-range, and Ω and the pole weight do not depend
  // on the face's orientation, so each is computed once per image row.
  std::vector<double> omega_row, pole_row, side_up[2], side_down[2];
  bool have_pole = false;
  bool have_side[2] = {false, false};
  face_row(omega_corner, face, t0, t1, &omega_row);
  for (int col = 0; col < net.cols; ++col) {
    const int offset = col * face;
    const int f = face_at(net, col, row);
    if (f < 0) {
      put(omega, offset, nullptr, face);
      put(up, offset, nullptr, face);
      put(down, offset, nullptr, face);
      continue;
    }
    const FaceCell& cell = net.faces[f];
    put(omega, offset, &omega_row, face);
    if (is_pole(cell)) {
      if (!have_pole) face_row(pole_corner, face, t0, t1, &pole_row);
      have_pole = true;
      put(up, offset, cell.n.sign > 0 ? &pole_row : nullptr, face);
      put(down, offset, cell.n.sign > 0 ? nullptr : &pole_row, face);
    } else {
      const int k = cell.v.sign > 0 ? 1 : 0;
      if (!have_side[k]) {
        const SideRanges b = side_ranges(cell, t0, t1);
        face_row(side_corner, face, b.up0, b.up1, &side_up[k]);
        face_row(side_corner, face, b.down0, b.down1, &side_down[k]);
        have_side[k] = true;
      }
      put(up, offset, &side_up[k], face);
      put(down, offset, &side_down[k], face);
    }
  }
}

bool cube_pixel_valid(LayoutKind kind, int face, int i, int j) {
  return face_at(net_of(kind), i / face, j / face) >= 0;
}

}  // namespace probe::layout_detail
