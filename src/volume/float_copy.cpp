#include "dasray/float_copy.h"

#include "../util/parallel.h"

namespace dasray {

Volume float32_copy(const Volume& volume) {
  const Dims d = volume.dims();
  Volume out(d, ScalarType::float32, volume.spacing_mm(), volume.origin_mm());
  out.set_direction(volume.direction());
  float* a = out.data<float>();
  visit_scalar(volume.type(), [&](auto tag) {
    const auto* v = volume.data<decltype(tag)>();
    parallel_ranges<std::int64_t>(0, d.voxel_count(), [&](std::int64_t lo, std::int64_t hi) {
      for (std::int64_t i = lo; i < hi; ++i) a[i] = static_cast<float>(v[i]);
    }, 0, std::int64_t(1) << 16);
  });
  return out;
}

}  // namespace dasray
