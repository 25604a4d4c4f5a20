// Private to libprobe: simple polygons in an image cut along its pixel grid, with the exact
// area moments of each piece: the geometry of resample.cpp's area-weighted remapping.
#pragma once

#include <Imath/ImathVec.h>

#include <array>
#include <vector>

namespace probe::polygon {

// A simple polygon (vertices in order, either orientation), in image pixels.
using Polygon = std::vector<Imath::V2d>;

// Splits p by the grid line x = at (axis 0) or y = at (axis 1) into its parts on each side
// (Sutherland–Hodgman; the parts' signed areas are right for any simple polygon).
void split(const Polygon& p, int axis, double at, Polygon* below, Polygon* above);

// The part of a polygon in pixel cell (x, y) of the unbounded grid, with its moments about the
// cell's centre (X, Y = x − x_c, y − y_c; signed like the polygon's orientation): area ∫dA (px²),
// first ∫X, ∫Y and second ∫X², ∫XY, ∫Y².
struct Piece {
  int x, y;
  double area;
  Imath::V2d first;
  double xx, xy, yy;
};

// The moments of polygon p, taken as a piece of cell (x, y).
// Why: Green's theorem on each edge (the shoelace formula and its first- and second-moment
// analogues), exact for polygons.
Piece moments(const Polygon& p, int x, int y);

// Buffers for cut(), reused so that cutting allocates nothing once warm.
struct CutBuffers {
  std::array<Polygon, 2> rest, strip;
  Polygon cell;
  std::vector<Piece> pieces;
};

// Cuts polygon p into its pieces, one a cell it covers, into b->pieces.
void cut(const Polygon& p, CutBuffers* b);

// Twice the signed area of a polygon (px², the shoelace formula).
double signed_area2(const Polygon& p);

}  // namespace probe::polygon
