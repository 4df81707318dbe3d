// Run-time choice of the sampling kernels (the library is built for baseline x86-64).
#include <atomic>

#include "dasray/render.h"
#include "trilinear_run.h"

namespace dasray {

namespace simd {
namespace {

std::atomic<bool> g_enabled{true};

bool cpu_has_avx2_fma() {
#if defined(__x86_64__) && !defined(DASRAY_NO_SIMD)
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
#else
  return false;
#endif
}

template <class T>
bool fits(const GridView<T>& g) {
  const std::int64_t voxels = g.stride_z * g.nz;
  return g.nx >= 2 && voxels < (std::int64_t(1) << 30);
}

}  // namespace

template <class T>
bool avx2_run_available(const GridView<T>& g) {
  if constexpr (sizeof(T) == 2) return g_enabled.load(std::memory_order_relaxed) && cpu_has_avx2_fma() && fits(g);
  else return false;
}

template bool avx2_run_available(const GridView<std::uint8_t>&);
template bool avx2_run_available(const GridView<std::int16_t>&);
template bool avx2_run_available(const GridView<std::uint16_t>&);
template bool avx2_run_available(const GridView<float>&);

}  // namespace simd

void set_simd_kernels(bool enabled) { simd::g_enabled = enabled; }
bool simd_kernels_available() { return simd::cpu_has_avx2_fma(); }

}  // namespace dasray
