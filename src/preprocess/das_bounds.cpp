#include "dasray/das_bounds.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dasray/sampling.h"
#include "util/parallel.h"

namespace dasray {
namespace {

int blocks_along(std::int64_t voxels) { return static_cast<int>(((voxels - 1) >> DasBoundGrid::kBlockShift) + 1); }

// Largest forward difference along each axis over the cells whose lower corner lies in the
// block (each cell's 4 edges per axis), clamped to the grid like the sampling.
template <class T>
Vec3f block_bound(const GridView<T>& g, int bx, int by, int bz) {
  constexpr int s = DasBoundGrid::kBlock;
  const int x0 = bx * s, y0 = by * s, z0 = bz * s;
  const int cx1 = std::min(x0 + s - 1, std::max(g.nx - 2, 0));
  const int cy1 = std::min(y0 + s - 1, std::max(g.ny - 2, 0));
  const int cz1 = std::min(z0 + s - 1, std::max(g.nz - 2, 0));
  float d[3] = {0, 0, 0};
  bool nan = false;
  auto at = [&](int i, int j, int k) {
    return g.at(std::min(i, g.nx - 1), std::min(j, g.ny - 1), std::min(k, g.nz - 1));
  };
  for (int k = z0; k <= std::min(cz1 + 1, g.nz - 1); ++k)
    for (int j = y0; j <= std::min(cy1 + 1, g.ny - 1); ++j)
      for (int i = x0; i <= std::min(cx1 + 1, g.nx - 1); ++i) {
        const float v = at(i, j, k);
        const float dx = i <= cx1 ? std::fabs(at(i + 1, j, k) - v) : 0.0f;
        const float dy = j <= cy1 ? std::fabs(at(i, j + 1, k) - v) : 0.0f;
        const float dz = k <= cz1 ? std::fabs(at(i, j, k + 1) - v) : 0.0f;
        nan |= std::isnan(dx) || std::isnan(dy) || std::isnan(dz);
        d[0] = std::max(d[0], dx);
        d[1] = std::max(d[1], dy);
        d[2] = std::max(d[2], dz);
      }
  if (nan) return {INFINITY, INFINITY, INFINITY};
  // Rounded up by a hair so float rounding in the callers never undercuts the true bound.
  return {d[0] * 1.0001f, d[1] * 1.0001f, d[2] * 1.0001f};
}

}  // namespace

DasBoundGrid::DasBoundGrid(const Volume& volume) : dims_(volume.dims()) {
  const Dims d = volume.dims();
  bx_ = blocks_along(d.x), by_ = blocks_along(d.y), bz_ = blocks_along(d.z);
  max_x_ = float(d.x - 1), max_y_ = float(d.y - 1), max_z_ = float(d.z - 1);
  const std::size_t count = std::size_t(bx_) * by_ * bz_;
  std::vector<Vec3f> raw(count);
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> g(volume);
    parallel_for_each(0, bz_, [&](int bz) {
      for (int by = 0; by < by_; ++by)
        for (int bx = 0; bx < bx_; ++bx)
          raw[std::size_t(bx) + std::size_t(bx_) * (std::size_t(by) + std::size_t(by_) * bz)] = block_bound(g, bx, by, bz);
    });
  });
  bounds_ = std::move(raw);
}

}  // namespace dasray
