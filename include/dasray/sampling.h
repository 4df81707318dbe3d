#pragma once
// Reconstruction filters over a voxel grid, in index space (voxel centres at integers).
// Positions outside [0, n-1] clamp to the edge voxel: the half-voxel border of the box
// [-0.5, n-0.5] repeats the boundary value instead of fading to zero.
#include <cstdint>

#include "dasray/volume.h"

namespace dasray {

struct Vec3f {
  float x = 0, y = 0, z = 0;
};

// cubic: the interpolating tricubic B-spline (bspline.h); the renderer samples it from a
// coefficient volume, so the per-voxel sample<T, F>() below knows only the other two.
enum class Filter { nearest, trilinear, cubic };

// Non-owning view of a volume's voxels of type T with precomputed strides.
template <class T>
struct GridView {
  const T* voxels = nullptr;
  int nx = 0, ny = 0, nz = 0;
  std::int64_t stride_y = 0, stride_z = 0;

  explicit GridView(const Volume& volume)
      : voxels(volume.data<T>()),
        nx(static_cast<int>(volume.dims().x)),
        ny(static_cast<int>(volume.dims().y)),
        nz(static_cast<int>(volume.dims().z)),
        stride_y(volume.dims().x),
        stride_z(volume.dims().x * volume.dims().y) {}

  float at(int i, int j, int k) const { return static_cast<float>(voxels[i + stride_y * j + stride_z * k]); }
};

namespace detail {
inline float clampf(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }
// Splits a coordinate, clamped to [0, n-1], into the lower cell index, the offset (0 or 1)
// to the upper corner, and the fraction within the cell.
[[gnu::always_inline]] inline void split(float x, int n, int* i0, int* step, float* frac) {
  x = clampf(x, 0.0f, static_cast<float>(n - 1));
  int i = static_cast<int>(x);
  if (i > n - 2) i = n > 1 ? n - 2 : 0;
  *i0 = i;
  *step = n > 1 ? 1 : 0;
  *frac = x - static_cast<float>(i);
}
}  // namespace detail

template <class T>
[[gnu::always_inline]] inline float sample_nearest(const GridView<T>& g, Vec3f p) {
  // +0.5 then truncate: round half up, clamped (positions are >= -0.5 inside the box).
  const int i = static_cast<int>(detail::clampf(p.x, 0.0f, float(g.nx - 1)) + 0.5f);
  const int j = static_cast<int>(detail::clampf(p.y, 0.0f, float(g.ny - 1)) + 0.5f);
  const int k = static_cast<int>(detail::clampf(p.z, 0.0f, float(g.nz - 1)) + 0.5f);
  return g.at(i, j, k);
}

// The paper's eq. 11: weights (1-u)(1-v)(1-w) ... u v w over the eight corners of the cell,
// evaluated as seven lerps from one base pointer.
template <class T>
[[gnu::always_inline]] inline float sample_trilinear(const GridView<T>& g, Vec3f p) {
  int i, j, k, si, sj, sk;
  float u, v, w;
  detail::split(p.x, g.nx, &i, &si, &u);
  detail::split(p.y, g.ny, &j, &sj, &v);
  detail::split(p.z, g.nz, &k, &sk, &w);
  const T* c = g.voxels + i + g.stride_y * j + g.stride_z * k;
  const std::int64_t ox = si, oy = g.stride_y * sj, oz = g.stride_z * sk;
  const auto at = [c](std::int64_t offset) { return static_cast<float>(c[offset]); };
  const float c00 = at(0) + (at(ox) - at(0)) * u;
  const float c10 = at(oy) + (at(ox + oy) - at(oy)) * u;
  const float c01 = at(oz) + (at(ox + oz) - at(oz)) * u;
  const float c11 = at(oy + oz) + (at(ox + oy + oz) - at(oy + oz)) * u;
  const float c0 = c00 + (c10 - c00) * v;
  const float c1 = c01 + (c11 - c01) * v;
  return c0 + (c1 - c0) * w;
}

template <class T, Filter F>
[[gnu::always_inline]] inline float sample(const GridView<T>& g, Vec3f p) {
  static_assert(F != Filter::cubic, "cubic samples a coefficient grid: sample_bspline() (bspline.h)");
  if constexpr (F == Filter::nearest) return sample_nearest(g, p);
  else return sample_trilinear(g, p);
}

// Central-difference gradient of the reconstructed field at p (index units: value per voxel),
// the paper's eq. 10 evaluated at an arbitrary point; exact for a linear ramp.
// p is first clamped to the grid's extent [0, n-1], as every sample is, so in the half-voxel
// border the gradient is the one at the nearest face point (and equals the trilinear lookup of
// the gradient table everywhere).
template <class T, Filter F>
Vec3f gradient_central(const GridView<T>& g, Vec3f p) {
  p = {detail::clampf(p.x, 0.0f, float(g.nx - 1)), detail::clampf(p.y, 0.0f, float(g.ny - 1)),
       detail::clampf(p.z, 0.0f, float(g.nz - 1))};
  return {0.5f * (sample<T, F>(g, {p.x + 1, p.y, p.z}) - sample<T, F>(g, {p.x - 1, p.y, p.z})),
          0.5f * (sample<T, F>(g, {p.x, p.y + 1, p.z}) - sample<T, F>(g, {p.x, p.y - 1, p.z})),
          0.5f * (sample<T, F>(g, {p.x, p.y, p.z + 1}) - sample<T, F>(g, {p.x, p.y, p.z - 1}))};
}

// Eq. 10 at a voxel: central differences (index units), with the neighbour past a face
// clamped to the edge voxel, i.e. (f[i+1] - f[i-1]) / 2 with indices clamped to the grid.
// Trilinear interpolation of these is then exactly gradient_central() of the trilinear field,
// faces included.
Vec3 voxel_gradient(const Volume& volume, std::int64_t i, std::int64_t j, std::int64_t k);

}  // namespace dasray
