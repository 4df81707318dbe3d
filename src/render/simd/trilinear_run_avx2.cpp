// Compiled with -mavx2 -mfma -ffp-contract=off (CMakeLists.txt); only called after
// avx2_run_available() said yes, so the rest of the library stays baseline x86-64.
#include <immintrin.h>

#include "trilinear_run.h"

namespace dasray::simd {
namespace {

struct Axis {
  __m256 hi;         // n - 1 (positions clamp to [0, n - 1])
  __m256i last_cell; // n - 2: the lower corner never passes it
  int step;          // 1, or 0 on a one-voxel axis
};

Axis make_axis(int n) {
  return {_mm256_set1_ps(static_cast<float>(n - 1)), _mm256_set1_epi32(n > 1 ? n - 2 : 0), n > 1 ? 1 : 0};
}

// detail::split for eight coordinates: lower cell index and fraction.
inline void split8(__m256 x, const Axis& a, __m256i* i, __m256* frac) {
  x = _mm256_max_ps(x, _mm256_setzero_ps());
  x = _mm256_min_ps(x, a.hi);
  __m256i c = _mm256_cvttps_epi32(x);
  c = _mm256_min_epi32(c, a.last_cell);
  *i = c;
  *frac = _mm256_sub_ps(x, _mm256_cvtepi32_ps(c));
}

inline __m256 lerp(__m256 a, __m256 b, __m256 t) { return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t)); }

template <bool Signed>
inline void unpack_pair(__m256i pair, __m256* lo, __m256* hi) {
  if constexpr (Signed) {
    *lo = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(pair, 16), 16));
    *hi = _mm256_cvtepi32_ps(_mm256_srai_epi32(pair, 16));
  } else {
    *lo = _mm256_cvtepi32_ps(_mm256_and_si256(pair, _mm256_set1_epi32(0xffff)));
    *hi = _mm256_cvtepi32_ps(_mm256_srli_epi32(pair, 16));
  }
}

template <class T>
void run(const GridView<T>& g, const RunGeometry& r, float* out) {
  constexpr bool kSigned = std::is_signed_v<T>;
  const Axis ax = make_axis(g.nx), ay = make_axis(g.ny), az = make_axis(g.nz);
  const __m256i stride_y = _mm256_set1_epi32(static_cast<int>(g.stride_y));
  const __m256i stride_z = _mm256_set1_epi32(static_cast<int>(g.stride_z));
  const __m256i oy = _mm256_set1_epi32(ay.step * static_cast<int>(g.stride_y));
  const __m256i oz = _mm256_set1_epi32(az.step * static_cast<int>(g.stride_z));
  const int* base = reinterpret_cast<const int*>(g.voxels);
  const __m256 lane = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  // Whole vectors only: the lanes past `count` are computed too (positions clamp into the
  // grid, so their gathers stay in bounds) and land in the caller's padding.
  for (int i = 0; i < r.count; i += 8) {
    // k + i as float, exactly as the scalar float(k + i) (indices stay below 2^24).
    const __m256 kf = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(r.k + i)), lane);
    const __m256 t = _mm256_add_ps(_mm256_add_ps(_mm256_set1_ps(r.t0), _mm256_mul_ps(kf, _mm256_set1_ps(r.dt))),
                                   _mm256_set1_ps(r.offset * r.dt));
    const __m256 px = _mm256_add_ps(_mm256_set1_ps(r.origin.x), _mm256_mul_ps(_mm256_set1_ps(r.direction.x), t));
    const __m256 py = _mm256_add_ps(_mm256_set1_ps(r.origin.y), _mm256_mul_ps(_mm256_set1_ps(r.direction.y), t));
    const __m256 pz = _mm256_add_ps(_mm256_set1_ps(r.origin.z), _mm256_mul_ps(_mm256_set1_ps(r.direction.z), t));
    __m256i ix, iy, iz;
    __m256 u, v, w;
    split8(px, ax, &ix, &u);
    split8(py, ay, &iy, &v);
    split8(pz, az, &iz, &w);
    const __m256i idx = _mm256_add_epi32(ix, _mm256_add_epi32(_mm256_mullo_epi32(iy, stride_y), _mm256_mullo_epi32(iz, stride_z)));
    // Each 32-bit gather at voxel idx reads voxels idx and idx + 1: the cell's two x corners.
    __m256 a0, a1, b0, b1, c0, c1, d0, d1;
    unpack_pair<kSigned>(_mm256_i32gather_epi32(base, idx, 2), &a0, &a1);
    unpack_pair<kSigned>(_mm256_i32gather_epi32(base, _mm256_add_epi32(idx, oy), 2), &b0, &b1);
    unpack_pair<kSigned>(_mm256_i32gather_epi32(base, _mm256_add_epi32(idx, oz), 2), &c0, &c1);
    unpack_pair<kSigned>(_mm256_i32gather_epi32(base, _mm256_add_epi32(idx, _mm256_add_epi32(oy, oz)), 2), &d0, &d1);
    const __m256 c00 = lerp(a0, a1, u), c10 = lerp(b0, b1, u), c01 = lerp(c0, c1, u), c11 = lerp(d0, d1, u);
    _mm256_storeu_ps(out + i, lerp(lerp(c00, c10, v), lerp(c01, c11, v), w));
  }
}

}  // namespace

void trilinear_run_avx2(const GridView<std::int16_t>& g, const RunGeometry& r, float* out) { run(g, r, out); }
void trilinear_run_avx2(const GridView<std::uint16_t>& g, const RunGeometry& r, float* out) { run(g, r, out); }

}  // namespace dasray::simd
