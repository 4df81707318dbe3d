#pragma once
// The ray's side of empty-space skipping: which macrocell a point lies in, whether a ray may
// skip it, and where the ray leaves it. Rays walk cells lazily: a loop asks again only once
// its position passes the exit of the last cell it asked about, so the cost is one lookup
// per cell crossed — the incremental plane-family traversal of the paper's §3.2 at macrocell
// granularity, with the exit of each cell taken from its three bounding planes.
//
// Two levels: the lattice modes (fixed, iso) ask visit_interval, which also reads how far the
// empty space around a cell reaches (its Chebyshev distance to the nearest occupied cell, in
// cells) and hands out the whole empty cube of cells around it at once, so a ray through air
// leaves in one visit what took it many; DAS asks visit_cell, the 8^3 cells alone, because
// its steps start at each empty cell's exit and a longer jump would move them.
#include <cmath>
#include <cstdint>

#include "dasray/macrocell_grid.h"
#include "ray_context.h"

namespace dasray {

// Per ray: 1 / direction, with the sign kept for zero components.
struct RayInverse {
  Vec3f inv;
  RayInverse() = default;
  explicit RayInverse(const IndexRay& ray)
      : inv{1.0f / ray.direction.x, 1.0f / ray.direction.y, 1.0f / ray.direction.z} {}
};

struct CellVisit {
  bool empty;
  float t_exit;  // where the ray leaves the cell (mm); +inf if it never does inside the box
};

// The byte a cell has in CellSkipper::occupied (cell_levels.h builds them): kCellOccupied,
// or for an empty cell 2 r, where the cube of (2 r - 1)^3 cells centred on it is all empty
// (r >= 1; cells outside the grid count as empty).
inline constexpr std::uint8_t kCellOccupied = 1;
inline constexpr int kMaxEmptyRadius = 16;  // 128 voxels: the cost of building stays ~1 ms at 256^3

namespace detail {
// The exit along one axis of the cube of cells c - r + 1 .. c + r - 1 (of a grid of
// `last + 1`) holding position o + d t; r = 1 is the cell c alone. No exit on an axis where
// the cube reaches the grid's end: the box exit ends the ray there.
inline float axis_exit(float o, float d, float inv, int c, int last, int r = 1) {
  constexpr float s = MacrocellGrid::kCellSize;
  if (d > 0.0f) return c + r - 1 >= last ? INFINITY : (static_cast<float>(c + r) * s - o) * inv;
  if (d < 0.0f) return c - r + 1 <= 0 ? INFINITY : (static_cast<float>(c - r + 1) * s - o) * inv;
  return INFINITY;
}
inline int cell_of(float x, float max) {
  return static_cast<int>(clampf(x, 0.0f, max)) >> MacrocellGrid::kCellShift;
}
}  // namespace detail

inline CellVisit visit_cell(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, float t) {
  const Vec3f p = ray.at(t);
  const int cx = detail::cell_of(p.x, s.max_x), cy = detail::cell_of(p.y, s.max_y), cz = detail::cell_of(p.z, s.max_z);
  const bool empty = (s.occupied[cx + std::size_t(s.cells_x) * (cy + std::size_t(s.cells_y) * cz)] & kCellOccupied) == 0;
  const float ex = detail::axis_exit(ray.origin.x, ray.direction.x, r.inv.x, cx, s.cells_x - 1);
  const float ey = detail::axis_exit(ray.origin.y, ray.direction.y, r.inv.y, cy, s.cells_y - 1);
  const float ez = detail::axis_exit(ray.origin.z, ray.direction.z, r.inv.z, cz, s.cells_z - 1);
  const float exit = min_of(ex, min_of(ey, ez));
  // Rounding can put the exit a hair behind t; the callers still advance by one sample.
  return {empty, exit};
}

// The interval [t, t_exit) a lattice mode may skip or must sample: the empty cube of cells
// around o + d t where its cell is empty, else that cell (visit_cell's interval).
inline CellVisit visit_interval(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, float t) {
  const Vec3f p = ray.at(t);
  const int cx = detail::cell_of(p.x, s.max_x), cy = detail::cell_of(p.y, s.max_y), cz = detail::cell_of(p.z, s.max_z);
  const std::uint8_t level = s.occupied[cx + std::size_t(s.cells_x) * (cy + std::size_t(s.cells_y) * cz)];
  const bool empty = (level & kCellOccupied) == 0;
  const int radius = empty ? level >> 1 : 1;
  const float ex = detail::axis_exit(ray.origin.x, ray.direction.x, r.inv.x, cx, s.cells_x - 1, radius);
  const float ey = detail::axis_exit(ray.origin.y, ray.direction.y, r.inv.y, cy, s.cells_y - 1, radius);
  const float ez = detail::axis_exit(ray.origin.z, ray.direction.z, r.inv.z, cz, s.cells_z - 1, radius);
  return {empty, min_of(ex, min_of(ey, ez))};
}

// The first fixed-lattice sample index k (positions t0 + (k + offset) dt) at or after t.
inline std::int64_t first_sample_at_or_after(float t, float t0, float dt, float offset, std::int64_t n) {
  if (!(t < INFINITY)) return n;
  const double k = std::ceil((double(t) - double(t0)) / double(dt) - double(offset));
  return k < 0 ? 0 : (k > double(n) ? n : static_cast<std::int64_t>(k));
}

}  // namespace dasray
