#include "dasray/resample.h"


#include "dasray/sampling.h"
#include "util/parallel.h"

namespace dasray {

Volume resample(const Volume& source, Dims dims) {
  const Dims n = source.dims();
  const Vec3 ratio{double(n.x) / double(dims.x), double(n.y) / double(dims.y), double(n.z) / double(dims.z)};
  const Vec3 s = source.spacing_mm();
  Volume out(dims, source.type(), {s.x * ratio.x, s.y * ratio.y, s.z * ratio.z});
  // Where the new voxel 0 sits in the source's index space, per axis.
  const Vec3 first{0.5 * ratio.x - 0.5, 0.5 * ratio.y - 0.5, 0.5 * ratio.z - 0.5};
  out.set_direction(source.direction());
  out.set_origin_mm(source.origin_mm() + source.direction() * Vec3{first.x * s.x, first.y * s.y, first.z * s.z});
  visit_scalar(source.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> grid(source);
    T* dst = out.data<T>();
    parallel_for_each(std::int64_t(0), dims.z, [&](std::int64_t k) {
      for (std::int64_t j = 0; j < dims.y; ++j)
        for (std::int64_t i = 0; i < dims.x; ++i) {
          const Vec3f p{float(first.x + double(i) * ratio.x), float(first.y + double(j) * ratio.y),
                        float(first.z + double(k) * ratio.z)};
          dst[out.index(i, j, k)] = to_voxel<T>(sample_trilinear(grid, p));
        }
    });
  });
  out.update_range();
  return out;
}

}  // namespace dasray
