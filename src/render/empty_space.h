#pragma once
// The ray's side of empty-space skipping: which macrocell a point lies in, whether a ray may
// skip it, and where the ray leaves it. Rays walk cells lazily: a loop asks again only once
// its position passes the exit of the last cell it asked about, so the cost is one lookup
// per cell crossed — the incremental plane-family traversal of the paper's §3.2 at macrocell
// granularity, with the exit of each cell taken from its three bounding planes.
//
// Levels: the lattice modes (fixed, iso) ask visit_interval, which also reads how far the
// empty space around a cell reaches (its Chebyshev distance to the nearest occupied cell, in
// cells) and hands out the whole empty cube of cells around it at once, so a ray through air
// leaves in one visit what took it many; iso and fixed ask visit_crossing, which inside an
// occupied cell goes one level finer, to the 4^3 octant the ray is in (empty where the octant's
// range excludes the isovalue, or classifies transparent throughout); DAS asks visit_cell, the 8^3 cells alone, because its steps start at
// each empty cell's exit and a longer jump would move them.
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
// `last + 1` cells of 2^shift voxels) holding position o + d t; r = 1 is the cell c alone. No
// exit on an axis where the cube reaches the grid's end: the box exit ends the ray there.
inline float axis_exit(float o, float d, float inv, int c, int last, int r = 1, int shift = MacrocellGrid::kCellShift) {
  const float s = static_cast<float>(1 << shift);
  if (d > 0.0f) return c + r - 1 >= last ? INFINITY : (static_cast<float>(c + r) * s - o) * inv;
  if (d < 0.0f) return c - r + 1 <= 0 ? INFINITY : (static_cast<float>(c - r + 1) * s - o) * inv;
  return INFINITY;
}
inline int voxel_of(float x, float max) { return static_cast<int>(clampf(x, 0.0f, max)); }
inline int cell_of(float x, float max) { return voxel_of(x, max) >> MacrocellGrid::kCellShift; }
inline constexpr int kOctantShift = MacrocellGrid::kCellShift - 1;  // octants of 4^3 voxels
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

namespace detail {
// visit_interval's answer for cell (cx, cy, cz), whose byte is `level`.
inline CellVisit cube_visit(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, int cx, int cy, int cz,
                            std::uint8_t level) {
  const bool empty = (level & kCellOccupied) == 0;
  const int radius = empty ? level >> 1 : 1;
  const float ex = axis_exit(ray.origin.x, ray.direction.x, r.inv.x, cx, s.cells_x - 1, radius);
  const float ey = axis_exit(ray.origin.y, ray.direction.y, r.inv.y, cy, s.cells_y - 1, radius);
  const float ez = axis_exit(ray.origin.z, ray.direction.z, r.inv.z, cz, s.cells_z - 1, radius);
  return {empty, min_of(ex, min_of(ey, ez))};
}
inline std::size_t cell_index(const CellSkipper& s, int cx, int cy, int cz) {
  return cx + std::size_t(s.cells_x) * (cy + std::size_t(s.cells_y) * cz);
}
}  // namespace detail

// The interval [t, t_exit) a lattice mode may skip or must sample: the empty cube of cells
// around o + d t where its cell is empty, else that cell (visit_cell's interval).
inline CellVisit visit_interval(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, float t) {
  const Vec3f p = ray.at(t);
  const int cx = detail::cell_of(p.x, s.max_x), cy = detail::cell_of(p.y, s.max_y), cz = detail::cell_of(p.z, s.max_z);
  return detail::cube_visit(s, ray, r, cx, cy, cz, s.occupied[detail::cell_index(s, cx, cy, cz)]);
}

// visit_interval one level finer inside occupied cells (iso and fixed, CellSkipper::octants):
// there the interval is the 4^3 octant holding o + d t, empty where its bit is clear. An empty
// cell's interval is visit_interval's.
inline CellVisit visit_crossing(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, float t) {
  if (!s.octants) return visit_interval(s, ray, r, t);
  const Vec3f p = ray.at(t);
  const int vx = detail::voxel_of(p.x, s.max_x), vy = detail::voxel_of(p.y, s.max_y), vz = detail::voxel_of(p.z, s.max_z);
  constexpr int shift = MacrocellGrid::kCellShift, fine = detail::kOctantShift;
  const int cx = vx >> shift, cy = vy >> shift, cz = vz >> shift;
  const std::size_t cell = detail::cell_index(s, cx, cy, cz);
  const std::uint8_t level = s.occupied[cell];
  if ((level & kCellOccupied) == 0) return detail::cube_visit(s, ray, r, cx, cy, cz, level);
  const int octant = ((vx >> fine) & 1) | (((vy >> fine) & 1) << 1) | (((vz >> fine) & 1) << 2);
  const bool empty = ((s.octants[cell] >> octant) & 1) == 0;
  const float ex = detail::axis_exit(ray.origin.x, ray.direction.x, r.inv.x, vx >> fine, detail::voxel_of(s.max_x, s.max_x) >> fine, 1, fine);
  const float ey = detail::axis_exit(ray.origin.y, ray.direction.y, r.inv.y, vy >> fine, detail::voxel_of(s.max_y, s.max_y) >> fine, 1, fine);
  const float ez = detail::axis_exit(ray.origin.z, ray.direction.z, r.inv.z, vz >> fine, detail::voxel_of(s.max_z, s.max_z) >> fine, 1, fine);
  return {empty, min_of(ex, min_of(ey, ez))};
}

// The first fixed-lattice sample index k (positions t0 + (k + offset) dt) at or after t.
inline std::int64_t first_sample_at_or_after(float t, float t0, float dt, float offset, std::int64_t n) {
  if (!(t < INFINITY)) return n;
  const double k = std::ceil((double(t) - double(t0)) / double(dt) - double(offset));
  return k < 0 ? 0 : (k > double(n) ? n : static_cast<std::int64_t>(k));
}

}  // namespace dasray
