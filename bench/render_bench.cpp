// Micro-benchmarks of the baseline: trilinear sampling throughput and whole renders of the
// Shepp–Logan phantom. Reports samples/s (items) so runs on different volumes compare.
#include <benchmark/benchmark.h>

#include <random>

#include "dasray/gradient_table.h"
#include "dasray/phantom.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"

using namespace dasray;

static const Volume& phantom(int n) {
  static Volume v128 = make_shepp_logan(128);
  static Volume v256 = make_shepp_logan(256);
  return n == 128 ? v128 : v256;
}

template <Filter F>
static void BM_Sample(benchmark::State& state) {
  const Volume& v = phantom(256);
  const GridView<std::int16_t> grid(v);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  std::vector<Vec3f> points(4096);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  for (auto _ : state) {
    float sum = 0;
    for (const Vec3f& p : points) sum += sample<std::int16_t, F>(grid, p);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_Sample<Filter::nearest>);
BENCHMARK(BM_Sample<Filter::trilinear>);

// The preprocessing DAS adds: eq. 10 over every voxel into the int16x3 table.
static void BM_GradientTable(benchmark::State& state) {
  const Volume& v = phantom(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    GradientTable table(v);
    benchmark::DoNotOptimize(table.bytes());
  }
  state.SetItemsProcessed(state.iterations() * v.dims().voxel_count());
  state.SetBytesProcessed(state.iterations() * v.dims().voxel_count() * 6);
}
BENCHMARK(BM_GradientTable)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

// Args: phantom size, step x 100, mode (0 fixed, 1 mip, 2 iso, 3 das, 4 das-iso), threads.
// DAS renders reuse one prepared volume (gradient table, macrocells), as an interactive viewer
// would; the others prepare theirs in each render.
static void BM_Render(benchmark::State& state) {
  const Volume& v = phantom(static_cast<int>(state.range(0)));
  const TransferFunction tf = make_preset("ct-bone", v);
  RenderParams p;
  p.width = p.height = 256;
  p.step_voxels = state.range(1) / 100.0;
  p.mode = static_cast<RenderMode>(state.range(2));
  p.threads = static_cast<int>(state.range(3));
  p.camera.azimuth_deg = 30;
  p.camera.elevation_deg = 20;
  p.isovalue = 150;
  const bool keep = p.mode >= RenderMode::das;
  const PreparedVolume prepared = PreparedVolume::borrow(v);
  if (keep) prepared.gradients();
  std::int64_t samples = 0, rays = 0;
  for (auto _ : state) {
    const RenderResult r = keep ? render(prepared, tf, p) : render(v, tf, p);
    samples += r.stats.samples;
    rays += r.stats.rays;
  }
  state.SetItemsProcessed(samples);
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)
    ->ArgNames({"n", "step100", "mode", "threads"})
    ->Args({128, 50, 0, 1})
    ->Args({128, 100, 0, 1})
    ->Args({256, 50, 0, 1})
    ->Args({256, 50, 0, 2})
    ->Args({256, 50, 1, 2})
    ->Args({256, 50, 2, 2})
    ->Args({256, 50, 3, 1})
    ->Args({256, 50, 3, 2})
    ->Args({256, 50, 4, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
