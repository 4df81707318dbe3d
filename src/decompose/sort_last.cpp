// Fragment blending and the occupancy cost of the k-d split.
#include "dasray/sort_last.h"

#include <algorithm>
#include <string>

#include "dasray/error.h"

namespace dasray {

FragmentBlend fragment_blend(RenderMode mode) {
  return mode == RenderMode::mip ? FragmentBlend::max : FragmentBlend::over;
}

void blend_behind(float* acc, const float* back, std::size_t pixels, FragmentBlend blend) {
  if (blend == FragmentBlend::max) {
    for (std::size_t i = 0; i < pixels * 4; ++i) acc[i] = std::max(acc[i], back[i]);
    return;
  }
  for (std::size_t i = 0; i < pixels; ++i) {
    float* a = acc + 4 * i;
    const float* b = back + 4 * i;
    const float w = 1.0f - a[3];
    a[0] += w * b[0];
    a[1] += w * b[1];
    a[2] += w * b[2];
    a[3] += w * b[3];
  }
}

void composite_fragments(std::span<const float* const> front_to_back, std::size_t pixels, FragmentBlend blend,
                         float* out) {
  std::fill(out, out + pixels * 4, 0.0f);
  for (const float* fragment : front_to_back) blend_behind(out, fragment, pixels, blend);
}

CostGrid visible_cost(const Volume& volume, const TransferFunction& tf, int cell, double empty_weight) {
  if (cell < 1) throw Error(ErrorKind::argument, "cost grid cell: expected >= 1 voxel");
  CostGrid g;
  g.dims = volume.dims();
  g.cell = cell;
  g.cells_x = int((g.dims.x + cell - 1) / cell);
  g.cells_y = int((g.dims.y + cell - 1) / cell);
  g.cells_z = int((g.dims.z + cell - 1) / cell);
  g.cost.assign(std::size_t(g.cells_x) * g.cells_y * g.cells_z, 0.0);
  // Classify through the table the renderer uses, so "visible" means what a render shows.
  const TfTable table = TfTable::build(tf, volume.value_min(), volume.value_max());
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* v = volume.data<T>();
    for (std::int64_t k = 0; k < g.dims.z; ++k)
      for (std::int64_t j = 0; j < g.dims.y; ++j) {
        double* row = &g.cost[std::size_t(g.cells_x) * (std::size_t(j / cell) + std::size_t(g.cells_y) * (k / cell))];
        for (std::int64_t i = 0; i < g.dims.x; ++i, ++v)
          row[i / cell] += table.lookup(static_cast<float>(*v)).a > 0 ? 1.0 : empty_weight;
      }
  });
  return g;
}

CostGrid rescale_cost(const CostGrid& coarse, Dims dims, int cell) {
  CostGrid g = coarse;
  g.dims = dims;
  g.cell = cell;
  if (cell < 1 || g.cells_x != int((dims.x + cell - 1) / cell) || g.cells_y != int((dims.y + cell - 1) / cell) ||
      g.cells_z != int((dims.z + cell - 1) / cell))
    throw Error(ErrorKind::argument, "cost grid: " + std::to_string(g.cells_x) + " cells across do not cover " +
                                         std::to_string(dims.x) + " voxels in cells of " + std::to_string(cell));
  const double per_cell = double(coarse.cell) * coarse.cell * coarse.cell;
  for (double& c : g.cost) c *= double(cell) * cell * cell / per_cell;
  return g;
}

}  // namespace dasray
