// The viewer's 3D point pick (surface_pick.h) on a CT head at 1280x800, ct-soft, as `dasray
// serve` answers a ctrl-click: the pick on the clicked pixel's one ray (probe_pixel_ray) against
// what it replaced, rendering the whole view in the iso mode and reading the pixel's depth. The
// volume is DASRAY_BENCH_VOLUME (e.g. ../shared/data/ct_head_invesalius_0051/ct0051.nhdr), or
// the Shepp-Logan phantom with a visible note; prepared once, as the server keeps it.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "bench_volume.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/surface_pick.h"
#include "dasray/transfer_function.h"

using namespace dasray;

namespace {

const PreparedVolume& scene() {
  static const PreparedVolume s = [] {
    PreparedVolume prepared(bench_volume("pick_bench"));
    prepared.gradients(GradientFormat::compact);
    prepared.macrocells();
    return prepared;
  }();
  return s;
}

// Args: mode (0 fixed, 1 mip, 2 iso, 3 das), method (0: the whole view in the iso mode, unshaded,
// as the pick did before; 1: pick_surface, one ray).
void BM_Pick(benchmark::State& state) {
  const PreparedVolume& s = scene();
  const TransferFunction tf = make_preset("ct-soft", s.volume());
  RenderParams p;
  p.width = 1280, p.height = 800;
  p.mode = static_cast<RenderMode>(state.range(0));
  const bool one_ray = state.range(1) == 1;
  RenderParams whole = p;
  whole.mode = RenderMode::iso;
  whole.shading.enabled = false;
  for (auto _ : state) {
    if (one_ray) benchmark::DoNotOptimize(pick_surface(s, tf, p, 640, 380));
    else benchmark::DoNotOptimize(render(s, tf, whole).depth_mm[380 * 1280 + 640]);
  }
}

}  // namespace

BENCHMARK(BM_Pick)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();
