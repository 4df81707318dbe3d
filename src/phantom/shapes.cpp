// Analytic test shapes: a sphere distance field, a box, a linear ramp and a constant.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "dasray/phantom.h"

namespace dasray {
namespace {

void require_finite(double value, const std::string& what) {
  if (!std::isfinite(value))
    throw Error(ErrorKind::argument, what + " is " + std::to_string(value) + ", expected a finite number");
}

// Calls fn(i, j, k, voxel) for every voxel of a float32 volume, x fastest.
template <class Fn>
void for_each_voxel(Volume& volume, Fn&& fn) {
  const Dims d = volume.dims();
  float* voxel = volume.data<float>();
  for (std::int64_t k = 0; k < d.z; ++k)
    for (std::int64_t j = 0; j < d.y; ++j)
      for (std::int64_t i = 0; i < d.x; ++i) fn(i, j, k, *voxel++);
}

}  // namespace

Volume make_sphere_distance(int n, double radius_voxels) {
  require_finite(radius_voxels, "sphere radius");
  const std::int64_t size = n;
  Volume volume({size, size, size}, ScalarType::float32);
  const double centre = 0.5 * static_cast<double>(size - 1);
  for_each_voxel(volume, [&](std::int64_t i, std::int64_t j, std::int64_t k, float& value) {
    const Vec3 offset{static_cast<double>(i) - centre, static_cast<double>(j) - centre,
                      static_cast<double>(k) - centre};
    value = static_cast<float>(length(offset) - radius_voxels);
  });
  volume.update_range();
  return volume;
}

Volume make_box(Dims dims, Dims lo, Dims hi) {
  Volume volume(dims, ScalarType::float32);
  // Clamp to the grid: a box that pokes out of the volume just loses the outside part.
  const std::int64_t x0 = std::max<std::int64_t>(lo.x, 0), x1 = std::min(hi.x, dims.x - 1);
  const std::int64_t y0 = std::max<std::int64_t>(lo.y, 0), y1 = std::min(hi.y, dims.y - 1);
  const std::int64_t z0 = std::max<std::int64_t>(lo.z, 0), z1 = std::min(hi.z, dims.z - 1);
  float* voxels = volume.data<float>();
  for (std::int64_t k = z0; k <= z1; ++k)
    for (std::int64_t j = y0; j <= y1; ++j)
      if (x0 <= x1) std::fill(voxels + volume.index(x0, j, k), voxels + volume.index(x1, j, k) + 1, 1.0f);
  volume.update_range();
  return volume;
}

Volume make_ramp(Dims dims, double a, Vec3 gradient_per_voxel) {
  require_finite(a, "ramp offset");
  for (int axis = 0; axis < 3; ++axis)
    require_finite(gradient_per_voxel[axis], std::string("ramp gradient ") + "xyz"[axis]);
  Volume volume(dims, ScalarType::float32);
  const Vec3 g = gradient_per_voxel;
  for_each_voxel(volume, [&](std::int64_t i, std::int64_t j, std::int64_t k, float& value) {
    value = static_cast<float>(a + g.x * static_cast<double>(i) + g.y * static_cast<double>(j) +
                               g.z * static_cast<double>(k));
  });
  volume.update_range();
  return volume;
}

Volume make_constant(Dims dims, double value) {
  require_finite(value, "constant value");
  Volume volume(dims, ScalarType::float32);
  float* voxels = volume.data<float>();
  std::fill(voxels, voxels + dims.voxel_count(), static_cast<float>(value));
  volume.update_range();
  return volume;
}

}  // namespace dasray
