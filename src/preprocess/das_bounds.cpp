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

// The per-axis maximum of two bounds (INFINITY stays INFINITY; the bounds hold no NaN).
Vec3f max_of(Vec3f a, Vec3f b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }

// One pass of a 3-wide running maximum along one axis of an nx * ny * nz grid.
void dilate_along(std::vector<Vec3f>* grid, int nx, int ny, int nz, int axis) {
  const std::size_t stride = axis == 0 ? 1 : (axis == 1 ? std::size_t(nx) : std::size_t(nx) * ny);
  const int n = axis == 0 ? nx : (axis == 1 ? ny : nz);
  const std::vector<Vec3f> in = *grid;
  parallel_for_each(0, nz, [&](int z) {
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const int i = axis == 0 ? x : (axis == 1 ? y : z);
        const std::size_t at = std::size_t(x) + std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * z);
        Vec3f m = in[at];
        if (i > 0) m = max_of(m, in[at - stride]);
        if (i + 1 < n) m = max_of(m, in[at + stride]);
        (*grid)[at] = m;
      }
  });
}

}  // namespace

DasBoundGrid::DasBoundGrid(const Volume& volume) : dims_(volume.dims()) {
  const Dims d = volume.dims();
  const int nbx = blocks_along(d.x), nby = blocks_along(d.y), nbz = blocks_along(d.z);
  max_x_ = float(d.x - 1), max_y_ = float(d.y - 1), max_z_ = float(d.z - 1);
  const std::size_t count = std::size_t(nbx) * nby * nbz;
  std::vector<Vec3f> raw(count);
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> g(volume);
    parallel_for_each(0, nbz, [&](int bz) {
      for (int by = 0; by < nby; ++by)
        for (int bx = 0; bx < nbx; ++bx)
          raw[std::size_t(bx) + std::size_t(nbx) * (std::size_t(by) + std::size_t(nby) * bz)] = block_bound(g, bx, by, bz);
    });
  });
  // Level k: the blocks grouped 2^k a side into superblocks, then each superblock's maxima
  // widened by its 26 neighbours.
  for (int k = 0; k < kLevels; ++k) {
    Level& l = levels_[k];
    l.shift = kBlockShift + k;
    l.nx = ((nbx - 1) >> k) + 1, l.ny = ((nby - 1) >> k) + 1, l.nz = ((nbz - 1) >> k) + 1;
    l.bounds.assign(std::size_t(l.nx) * l.ny * l.nz, Vec3f{0, 0, 0});
    for (int z = 0; z < nbz; ++z)
      for (int y = 0; y < nby; ++y)
        for (int x = 0; x < nbx; ++x) {
          Vec3f& m = l.bounds[std::size_t(x >> k) + std::size_t(l.nx) * (std::size_t(y >> k) + std::size_t(l.ny) * (z >> k))];
          m = max_of(m, raw[std::size_t(x) + std::size_t(nbx) * (std::size_t(y) + std::size_t(nby) * z)]);
        }
    for (int axis = 0; axis < 3; ++axis) dilate_along(&l.bounds, l.nx, l.ny, l.nz, axis);
  }
  bounds_ = std::move(raw);
}

}  // namespace dasray
