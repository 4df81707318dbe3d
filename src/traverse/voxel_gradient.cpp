#include <algorithm>

#include "dasray/sampling.h"

namespace dasray {

Vec3 voxel_gradient(const Volume& volume, std::int64_t i, std::int64_t j, std::int64_t k) {
  const Dims d = volume.dims();
  const std::int64_t at[3] = {i, j, k}, n[3] = {d.x, d.y, d.z};
  Vec3 g;
  for (int axis = 0; axis < 3; ++axis) {
    std::int64_t lo[3] = {i, j, k}, hi[3] = {i, j, k};
    lo[axis] = std::max<std::int64_t>(at[axis] - 1, 0);
    hi[axis] = std::min<std::int64_t>(at[axis] + 1, n[axis] - 1);
    // Always over two voxels: at a face the missing neighbour is the edge voxel itself (the
    // field is constant across the half-voxel border), which is what the per-sample central
    // differences of the reconstructed field see there too.
    g[axis] = 0.5 * (volume.value_at(hi[0], hi[1], hi[2]) - volume.value_at(lo[0], lo[1], lo[2]));
  }
  return g;
}

}  // namespace dasray
