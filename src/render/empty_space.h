#pragma once
// The ray's side of empty-space skipping: which macrocell a point lies in, whether a ray may
// skip it, and where the ray leaves it. Rays walk cells lazily: a loop asks again only once
// its position passes the exit of the last cell it asked about, so the cost is one lookup
// per cell crossed — the incremental plane-family traversal of the paper's §3.2 at macrocell
// granularity, with the exit of each cell taken from its three bounding planes.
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

namespace detail {
// The exit along one axis of the cell `c` (of `last + 1`) holding position o + d t.
inline float axis_exit(float o, float d, float inv, int c, int last) {
  constexpr float s = MacrocellGrid::kCellSize;
  if (d > 0.0f) return c == last ? INFINITY : (static_cast<float>(c + 1) * s - o) * inv;
  if (d < 0.0f) return c == 0 ? INFINITY : (static_cast<float>(c) * s - o) * inv;
  return INFINITY;
}
inline int cell_of(float x, float max) {
  return static_cast<int>(clampf(x, 0.0f, max)) >> MacrocellGrid::kCellShift;
}
}  // namespace detail

inline CellVisit visit_cell(const CellSkipper& s, const IndexRay& ray, const RayInverse& r, float t) {
  const Vec3f p = ray.at(t);
  const int cx = detail::cell_of(p.x, s.max_x), cy = detail::cell_of(p.y, s.max_y), cz = detail::cell_of(p.z, s.max_z);
  const bool empty = s.occupied[cx + std::size_t(s.cells_x) * (cy + std::size_t(s.cells_y) * cz)] == 0;
  const float ex = detail::axis_exit(ray.origin.x, ray.direction.x, r.inv.x, cx, s.cells_x - 1);
  const float ey = detail::axis_exit(ray.origin.y, ray.direction.y, r.inv.y, cy, s.cells_y - 1);
  const float ez = detail::axis_exit(ray.origin.z, ray.direction.z, r.inv.z, cz, s.cells_z - 1);
  const float exit = min_of(ex, min_of(ey, ez));
  // Rounding can put the exit a hair behind t; the callers still advance by one sample.
  return {empty, exit};
}

// The first fixed-lattice sample index k (positions t0 + (k + offset) dt) at or after t.
inline std::int64_t first_sample_at_or_after(float t, float t0, float dt, float offset, std::int64_t n) {
  if (!(t < INFINITY)) return n;
  const double k = std::ceil((double(t) - double(t0)) / double(dt) - double(offset));
  return k < 0 ? 0 : (k > double(n) ? n : static_cast<std::int64_t>(k));
}

}  // namespace dasray
