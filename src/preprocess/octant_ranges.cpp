#include "dasray/octant_ranges.h"

#include <algorithm>
#include <cmath>

#include "dasray/sampling.h"
#include "util/parallel.h"

namespace dasray {
namespace {

// The voxels octant half h (0 or 1) of cell c reads along an axis of n voxels: 8c + 4h - 1 ..
// 8c + 4h + 5, clamped to the grid (lo > hi: none).
struct Span {
  int lo, hi;
};
Span octant_span(int c, int h, int n) {
  constexpr int s = MacrocellGrid::kCellSize, half = s / 2;
  return {std::max(c * s + h * half - 1, 0), std::min(c * s + h * half + half + 1, n - 1)};
}

// The eight octant ranges of cell (cx, cy, cz), each voxel row of the cell's block read once
// for the two x halves it feeds.
template <class T>
void cell_octants(const GridView<T>& g, int cx, int cy, int cz, MacrocellGrid::Range* out) {
  const Span x[2] = {octant_span(cx, 0, g.nx), octant_span(cx, 1, g.nx)};
  const Span y[2] = {octant_span(cy, 0, g.ny), octant_span(cy, 1, g.ny)};
  const Span z[2] = {octant_span(cz, 0, g.nz), octant_span(cz, 1, g.nz)};
  float lo[8], hi[8];
  bool nan[8] = {};
  std::fill(lo, lo + 8, INFINITY);
  std::fill(hi, hi + 8, -INFINITY);
  for (int k = z[0].lo; k <= std::max(z[0].hi, z[1].hi); ++k)
    for (int j = y[0].lo; j <= std::max(y[0].hi, y[1].hi); ++j) {
      const T* row = g.voxels + g.stride_y * j + g.stride_z * k;
      for (int hx = 0; hx < 2; ++hx) {
        float row_lo = INFINITY, row_hi = -INFINITY;
        bool row_nan = false;
        for (int i = x[hx].lo; i <= x[hx].hi; ++i) {
          const float v = static_cast<float>(row[i]);
          if constexpr (std::is_floating_point_v<T>) row_nan |= std::isnan(v);
          row_lo = v < row_lo ? v : row_lo;
          row_hi = v > row_hi ? v : row_hi;
        }
        for (int hy = 0; hy < 2; ++hy)
          for (int hz = 0; hz < 2; ++hz) {
            if (j < y[hy].lo || j > y[hy].hi || k < z[hz].lo || k > z[hz].hi) continue;
            const int o = hx + 2 * hy + 4 * hz;
            lo[o] = std::min(lo[o], row_lo);
            hi[o] = std::max(hi[o], row_hi);
            nan[o] |= row_nan;
          }
      }
    }
  for (int o = 0; o < 8; ++o) out[o] = nan[o] ? MacrocellGrid::Range{-INFINITY, INFINITY} : MacrocellGrid::Range{lo[o], hi[o]};
}

}  // namespace

OctantRanges::OctantRanges(const Volume& volume) {
  const Dims d = volume.dims();
  const auto cells_along = [](std::int64_t n) { return static_cast<int>(((n - 1) >> MacrocellGrid::kCellShift) + 1); };
  const int cx = cells_along(d.x), cy = cells_along(d.y), cz = cells_along(d.z);
  ranges_.resize(8 * std::size_t(cx) * std::size_t(cy) * std::size_t(cz));
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> grid(volume);
    parallel_for_each(0, cz * cy, [&](int row) {
      const int y = row % cy, z = row / cy;
      for (int x = 0; x < cx; ++x)
        cell_octants(grid, x, y, z, &ranges_[8 * (std::size_t(x) + std::size_t(cx) * (std::size_t(y) + std::size_t(cy) * z))]);
    });
  });
}

}  // namespace dasray
