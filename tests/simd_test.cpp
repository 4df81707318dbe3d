// The AVX2 sampling kernel against the scalar reference: bit-identical values along random
// rays, through the half-voxel border and outside the grid, for both 16-bit types; and a
// whole render that does not change when the kernels are switched off.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "dasray/phantom.h"
#include "dasray/render.h"
#include "render/simd/trilinear_run.h"

using namespace dasray;

namespace {

template <class T>
Volume random_volume(Dims d, std::uint32_t seed) {
  Volume v(d, scalar_type_of<T>());
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(std::is_signed_v<T> ? -32768 : 0, std::is_signed_v<T> ? 32767 : 65535);
  T* p = v.data<T>();
  for (std::int64_t i = 0; i < d.voxel_count(); ++i) p[i] = static_cast<T>(u(rng));
  v.update_range();
  return v;
}

template <class T>
void expect_runs_match(Dims d) {
  const Volume v = random_volume<T>(d, 7);
  const GridView<T> g(v);
  if (!simd::avx2_run_available(g)) GTEST_SKIP() << "this CPU has no AVX2+FMA: only the scalar path runs here";
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(-2.0f, float(d.x) + 2.0f), dir(-1.0f, 1.0f), frac(0.0f, 1.0f);
  int compared = 0;
  for (int ray = 0; ray < 500; ++ray) {
    simd::RunGeometry r{{pos(rng), pos(rng), pos(rng)}, {dir(rng), dir(rng), dir(rng)}, frac(rng) * 3, 0.1f + frac(rng), frac(rng),
                        std::int64_t(ray % 17), 1 + ray % 40};
    float a[64], b[64 + 8];
    simd::trilinear_run_scalar(g, r, a);
    simd::trilinear_run_avx2(g, r, b);
    for (int i = 0; i < r.count; ++i, ++compared) ASSERT_EQ(std::memcmp(&a[i], &b[i], 4), 0) << "ray " << ray << " sample " << i << ": " << a[i] << " vs " << b[i];
  }
  EXPECT_GT(compared, 10000);
}

}  // namespace

TEST(SimdTrilinear, Int16RunsAreBitIdenticalToScalar) { expect_runs_match<std::int16_t>({23, 17, 31}); }
TEST(SimdTrilinear, Uint16RunsAreBitIdenticalToScalar) { expect_runs_match<std::uint16_t>({31, 9, 12}); }

TEST(SimdTrilinear, RenderIsTheSameWithTheKernelsOff) {
  if (!simd_kernels_available()) GTEST_SKIP() << "this CPU has no AVX2+FMA: only the scalar path runs here";
  const Volume v = make_shepp_logan(64);  // int16 HU
  const TransferFunction tf = make_preset("ct-soft", v);
  RenderParams p;
  p.width = p.height = 80;
  p.camera.azimuth_deg = 33;
  p.camera.elevation_deg = 21;
  const RenderResult fast = render(v, tf, p);
  set_simd_kernels(false);
  const RenderResult scalar = render(v, tf, p);
  set_simd_kernels(true);
  ASSERT_EQ(fast.image.pixels.size(), scalar.image.pixels.size());
  EXPECT_EQ(std::memcmp(fast.image.pixels.data(), scalar.image.pixels.data(), fast.image.pixels.size() * 4), 0);
  EXPECT_EQ(fast.stats.samples, scalar.stats.samples);
}
