// Frame times of the issue-7 targets: a CT head at 512x512, ct-bone, shading on, over a
// rotating set of 12 views, with the per-render preprocessing (gradient table, macrocell
// grid) prepared once, as a viewer keeps it. The volume is DASRAY_BENCH_VOLUME (any readable file,
// e.g. the Cranium CT resampled with `dasray convert --resample 256,256,256`), or the
// Shepp–Logan phantom with a visible note.
//
// Counters: samples_per_core_s divides the real samples by the process CPU time, so it is
// the per-core throughput even on a shared machine; real time per frame is the frame time;
// bisections_per_frame counts Algorithm 1's field evaluations at crossings.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>
#include <cstdio>
#include <cstdlib>

#include "dasray/octant_ranges.h"
#include "bench_volume.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"

using namespace dasray;

namespace {

// The volume prepared once, with both gradient formats, the macrocells and their octants built before any
// timed frame, as a viewer keeps them.
const PreparedVolume& scene() {
  static const PreparedVolume s = [] {
    PreparedVolume prepared(bench_volume("frame_bench"));
    prepared.gradients(GradientFormat::exact);
    prepared.gradients(GradientFormat::compact);
    prepared.macrocells();
    prepared.octant_ranges();
    return prepared;
  }();
  return s;
}

double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Args: mode (0 fixed, 1 mip, 2 iso, 3 das, 4 das-iso), step x 100, empty-space skipping, threads, size,
// SIMD (0: scalar; 1: the AVX2 trilinear run kernel, the per-ray path before the packet core;
// 2: the packet core on the best target, AVX-512 where present; 3: the packet core on AVX2),
// shading from the gradient table (0: central differences per sample; 1: the exact int16 x 3
// table; 2: the compact 3-byte table, render()'s default). The packet core runs only what it knows
// (fixed, mip, iso, das, das-iso); other cases take the per-ray path whatever this says.
void BM_Frame(benchmark::State& state) {
  const PreparedVolume& s = scene();
  const TransferFunction tf = make_preset("ct-bone", s.volume());
  RenderParams p;
  p.mode = static_cast<RenderMode>(state.range(0));
  p.step_voxels = double(state.range(1)) / 100.0;
  p.empty_space_skipping = state.range(2) != 0;
  p.threads = static_cast<int>(state.range(3));
  p.width = p.height = static_cast<int>(state.range(4));
  set_simd_kernels(state.range(5) != 0);
  set_packet_core(state.range(5) >= 2);
  if (state.range(5) == 3 && !set_packet_target("avx2")) state.SkipWithError("no AVX2");
  p.shade_from_table = state.range(6) != 0;
  p.exact_gradients = state.range(6) != 2;  // DAS steps with the exact table when not shading from one
  std::int64_t bisections = 0, samples = 0, frames = 0, lane_steps = 0, busy_lane_steps = 0;
  double cpu = 0;
  std::vector<double> frame_ms;
  for (auto _ : state) {
    p.camera.azimuth_deg = 30.0 * double(frames % 12);
    p.camera.elevation_deg = 15.0;
    const double c0 = process_cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    const RenderResult r = render(s, tf, p);
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count());
    cpu += process_cpu_seconds() - c0;
    samples += r.stats.samples;
    bisections += r.stats.bisection_iterations;
    lane_steps += r.stats.packet_lane_steps;
    busy_lane_steps += r.stats.packet_busy_lane_steps;
    ++frames;
  }
  set_simd_kernels(true);
  set_packet_core(true);
  set_packet_target("auto");
  state.counters["lane_use"] = lane_steps > 0 ? double(busy_lane_steps) / double(lane_steps) : 0.0;
  state.counters["samples_per_core_s"] = cpu > 0 ? double(samples) / cpu : 0.0;
  state.counters["bisections_per_frame"] = double(bisections) / double(frames);
  state.counters["samples_per_frame"] = double(samples) / double(frames);
  std::sort(frame_ms.begin(), frame_ms.end());
  state.counters["median_ms"] = frame_ms[frame_ms.size() / 2];
}

}  // namespace

BENCHMARK(BM_Frame)
    ->ArgNames({"mode", "step100", "skip", "threads", "size", "simd", "table"})
    ->Args({3, 50, 1, 2, 512, 2, 2})   // DAS (safe), packet core (best target), compact gradients
    ->Args({3, 50, 1, 2, 512, 2, 1})   // ... exact gradients
    ->Args({3, 50, 1, 2, 512, 3, 1})   // ... packet core on AVX2
    ->Args({3, 50, 1, 2, 512, 3, 2})   // ... packet core on AVX2, compact
    ->Args({3, 50, 1, 2, 512, 1, 1})   // ... the per-ray path (before the packet core)
    ->Args({3, 50, 0, 2, 512, 1, 1})   // DAS, the paper's rule alone
    ->Args({3, 50, 0, 2, 512, 1, 0})   // DAS before issue 7: no skipping, shading per sample
    ->Args({0, 50, 1, 2, 512, 2, 2})   // fixed 0.5 + ESS + ERT, packet core (best target), compact
    ->Args({0, 50, 1, 2, 512, 2, 1})   // ... exact gradients
    ->Args({0, 50, 1, 2, 512, 3, 1})   // ... packet core on AVX2
    ->Args({0, 50, 1, 2, 512, 3, 2})   // ... packet core on AVX2, compact
    ->Args({0, 50, 1, 2, 512, 1, 1})   // ... the per-ray path (before the packet core)
    ->Args({0, 50, 0, 2, 512, 2, 2})   // fixed 0.5 + ERT, no skipping, packet core, compact
    ->Args({0, 50, 0, 2, 512, 2, 1})   // ... exact gradients
    ->Args({0, 50, 0, 2, 512, 3, 1})   // ... packet core on AVX2
    ->Args({0, 50, 0, 2, 512, 3, 2})   // ... packet core on AVX2, compact
    ->Args({0, 50, 0, 2, 512, 1, 1})   // ... the per-ray path
    ->Args({0, 50, 0, 2, 512, 0, 1})   // the same, scalar sampling
    ->Args({0, 50, 1, 2, 512, 0, 1})   // fixed 0.5 + ESS + ERT, scalar sampling
    ->Args({0, 50, 1, 2, 512, 0, 0})   // ... and shading from central differences per sample
    ->Args({0, 50, 0, 2, 512, 0, 0})   // the baseline before issue 7: no ESS, scalar, no table
    ->Args({4, 50, 1, 2, 512, 2, 2})   // das-iso, packet core, compact
    ->Args({4, 50, 1, 2, 512, 2, 1})   // ... exact gradients
    ->Args({4, 50, 1, 2, 512, 3, 1})   // ... packet core on AVX2
    ->Args({4, 50, 1, 2, 512, 1, 1})   // ... the per-ray path
    ->Args({2, 50, 1, 2, 512, 2, 2})   // iso (first hit, fixed 0.5 lattice), packet core, compact
    ->Args({2, 50, 1, 2, 512, 1, 2})   // ... the per-ray path
    ->Args({1, 50, 0, 2, 512, 2, 1})   // mip, packet core
    ->Args({1, 50, 0, 2, 512, 1, 1})   // ... the per-ray path
    ->Args({4, 50, 0, 2, 512, 1, 0})   // das-iso before issue 7
    ->Args({0, 50, 1, 1, 512, 2, 1})   // scaling: one thread
    ->Args({0, 50, 1, 2, 256, 2, 1})   // scaling: a quarter of the pixels
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(12);
