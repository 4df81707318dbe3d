#pragma once
// A run of trilinear samples along one ray, the fixed-step sampling stage's inner loop:
// out[i] = trilinear(origin + direction * t_i), t_i = (t0 + (k + i) dt) + offset dt.
// The AVX2 + FMA version (trilinear_run_avx2.cpp, compiled for that target alone and chosen
// at run time) takes eight samples at once with four 32-bit gathers, each fetching a pair of
// x-neighbours. It performs the scalar path's operations in the same order with contraction
// off, so both give bit-identical values; tests/simd_test.cpp checks it.
#include <cstdint>

#include "dasray/sampling.h"

namespace dasray::simd {

struct RunGeometry {
  Vec3f origin, direction;  // index space, per mm of t
  float t0, dt, offset;
  std::int64_t k;  // first sample index
  int count;
};

// The reference: exactly what march_fixed computes one sample at a time.
template <class T>
void trilinear_run_scalar(const GridView<T>& g, const RunGeometry& r, float* out) {
  for (int i = 0; i < r.count; ++i) {
    const float t = (r.t0 + static_cast<float>(r.k + i) * r.dt) + r.offset * r.dt;
    const Vec3f p{r.origin.x + r.direction.x * t, r.origin.y + r.direction.y * t, r.origin.z + r.direction.z * t};
    out[i] = sample_trilinear(g, p);
  }
}

// Whether the AVX2 path can run here: the CPU has AVX2 and FMA, T is a 16-bit type, and the
// grid is addressable with 32-bit gather indices and at least 2 voxels along x (a pair fetch
// never leaves the array).
template <class T>
bool avx2_run_available(const GridView<T>& g);

// `out` must have room for `count` rounded up to a multiple of 8 (the lanes past `count`
// hold values of no use).
void trilinear_run_avx2(const GridView<std::int16_t>& g, const RunGeometry& r, float* out);
void trilinear_run_avx2(const GridView<std::uint16_t>& g, const RunGeometry& r, float* out);

}  // namespace dasray::simd
