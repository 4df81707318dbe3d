#include "dasray/gradient_table.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "dasray/error.h"

namespace dasray {
namespace {

// Eq. 10 on the raw grid, one-sided where a neighbour falls outside.
template <class T>
Vec3f central_difference(const GridView<T>& g, int i, int j, int k) {
  auto diff = [](float hi, float lo, int span) { return span > 0 ? (hi - lo) / float(span) : 0.0f; };
  const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, g.nx - 1);
  const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, g.ny - 1);
  const int k0 = std::max(k - 1, 0), k1 = std::min(k + 1, g.nz - 1);
  return {diff(g.at(i1, j, k), g.at(i0, j, k), i1 - i0), diff(g.at(i, j1, k), g.at(i, j0, k), j1 - j0),
          diff(g.at(i, j, k1), g.at(i, j, k0), k1 - k0)};
}

// Round half away from zero; |x| <= 32767 by the choice of scale. (std::lround is a libm
// call and dominated the table build.)
inline std::int16_t quantize(float x) { return static_cast<std::int16_t>(x + (x >= 0 ? 0.5f : -0.5f)); }

// 2 MiB-aligned storage the kernel may back with huge pages; nullptr if allocation fails.
std::int16_t* allocate_table(std::size_t count) {
  constexpr std::size_t kHugePage = std::size_t(2) << 20;
  const std::size_t bytes = (count * sizeof(std::int16_t) + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, bytes);
  if (p) ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure is harmless
  return static_cast<std::int16_t*>(p);
}

}  // namespace

void GradientTable::FreeDeleter::operator()(std::int16_t* p) const { std::free(p); }

GradientTable::GradientTable(const Volume& volume)
    : nx_(int(volume.dims().x)), ny_(int(volume.dims().y)), nz_(int(volume.dims().z)) {
  const std::size_t voxels = static_cast<std::size_t>(volume.dims().voxel_count());
  if (voxels * 3 * sizeof(std::int16_t) > available_memory_bytes())
    throw Error(ErrorKind::memory, "gradient table needs " + std::to_string(voxels * 6 >> 20) + " MiB");
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> grid(volume);
    // The largest difference of neighbours bounds every component, so one pass over the data
    // range gives the quantisation scale: |grad| <= (max - min) per voxel.
    const double range = volume.value_max() - volume.value_min();
    scale_ = range > 0 ? static_cast<float>(range / 32767.0) : 1.0f;
    const float inv = 1.0f / scale_;
    count_ = voxels * 3;
    grad_.reset(allocate_table(count_));
    if (!grad_) throw Error(ErrorKind::memory, "gradient table: allocation of " + std::to_string(count_ * 2 >> 20) + " MiB failed");
    tbb::parallel_for(0, nz_, [&](int k) {
      for (int j = 0; j < ny_; ++j) {
        for (int i = 0; i < nx_; ++i) {
          const Vec3f g = central_difference(grid, i, j, k);
          std::int16_t* out = &grad_[3 * (std::size_t(i) + std::size_t(nx_) * (j + std::size_t(ny_) * k))];
          out[0] = quantize(g.x * inv);
          out[1] = quantize(g.y * inv);
          out[2] = quantize(g.z * inv);
        }
      }
    });
  });
}

}  // namespace dasray
