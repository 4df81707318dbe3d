// Cutting a brick out of a whole volume (tests, and rank 0 scattering formats it must read whole).
#include <cstring>

#include "dasray/brick.h"
#include "dasray/error.h"

namespace dasray {

Volume copy_box(const Volume& volume, const VoxelBox& box) {
  const Dims d = volume.dims();
  const std::int64_t n[3] = {d.x, d.y, d.z};
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > n[a] || box.lo[a] >= box.hi[a])
      throw Error(ErrorKind::argument, "brick box leaves the volume's grid or is empty");
  const Vec3 lo{double(box.lo[0]), double(box.lo[1]), double(box.lo[2])};
  Volume out({box.extent(0), box.extent(1), box.extent(2)}, volume.type(), volume.spacing_mm(),
             volume.origin_mm() + volume.direction() * mul(lo, volume.spacing_mm()));
  out.set_direction(volume.direction());
  const std::size_t bytes = scalar_size(volume.type()), row = std::size_t(box.extent(0)) * bytes;
  for (std::int64_t k = 0; k < box.extent(2); ++k)
    for (std::int64_t j = 0; j < box.extent(1); ++j)
      std::memcpy(out.bytes().data() + out.index(0, j, k) * bytes,
                  volume.bytes().data() + volume.index(box.lo[0], box.lo[1] + j, box.lo[2] + k) * bytes, row);
  out.update_range();
  return out;
}

BrickRegion brick_region(const Volume& whole, const VoxelBox& owned, int apron) {
  BrickRegion r;
  r.global_dims = whole.dims();
  r.global_origin_mm = whole.origin_mm();
  r.owned = owned;
  r.stored = grow_box(owned, apron, whole.dims());
  r.value_min = whole.value_min();
  r.value_max = whole.value_max();
  return r;
}

}  // namespace dasray
