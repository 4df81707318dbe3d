// The fixed-step packet march (packet_batch.h), compiled once per SIMD target by Highway's
// foreach_target and chosen at run time (HWY_DYNAMIC_DISPATCH). Compiled with
// -ffp-contract=off and written in the scalar path's operation order (march.h, sampling.h,
// shading.h, GradientTable::trilinear), so each lane computes what march_fixed computes for
// its ray, bit for bit; tests/packet_core_test.cpp checks it on both widths.
//
// Per step, every busy lane takes one sample: position, trilinear value (four 32-bit gathers,
// each a pair of x-neighbours), classification (a gather of sigma), optical depth; the
// lanes whose sample is not transparent composite its opacity and queue it: W queued samples
// are shaded at a time (deferred_shading-inl.h: the colour ((r, g) pair, b), the 8 gradient
// codes (four pairs of x-neighbours), Blinn-Phong) and their colour added to their rays.
// The macrocell walk runs in lanes too (cell_walk-inl.h: the cell, its occupancy byte, its
// exit and the lattice sample past it, for every lane at a cell's end);
// entering, finishing and taking the next ray run per lane in scalar code, only for the
// lanes whose ray ended.
#include <cmath>
#include <optional>
#include <cstring>

#include "packet_batch.h"
#include "../empty_space.h"

// Packets pay off from AVX2 up; SSE4/SSSE3 machines keep the scalar path, and AVX3_DL adds
// nothing this code uses over AVX3, so neither is compiled (a third of the build time).
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_fixed_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"
#include "render/packet/cell_walk-inl.h"
#include "render/packet/deferred_shading-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// One lane's ray and its progress. A lane with ray < 0 is idle (for good when idle[l] is set);
// a lane whose k reached cell_end needs its control (the cell walk, or finish and refill)
// before the next step.
struct LaneState {
  alignas(64) int ray[kMaxLanes], k[kMaxLanes], n[kMaxLanes], cell_end[kMaxLanes], opaque[kMaxLanes], idle[kMaxLanes];
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t0[kMaxLanes], t1[kMaxLanes], off[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float tau[kMaxLanes], r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes];
  alignas(64) float ix[kMaxLanes], iy[kMaxLanes], iz[kMaxLanes];  // RayInverse, for the cell walk
  bool drew = false;  // some lane drew a sample in the last step
};

class Control {
 public:
  // `next` is the tile's next ray, shared by the packets that march the tile together.
  Control(const FixedScene& scene, const RayBatch& batch, BatchOut* out, LaneState* s, int* next)
      : ctx_(*scene.ctx), batch_(batch), out_(out), s_(s), mip_(scene.mip), next_(next) {}

  // Brings lane l to a ray it must march (k < n, not opaque), finishing its ray and taking
  // the tile's next ones as needed; leaves it idle for good when the tile has no ray left.
  // The cell walk is the caller's, in lanes (cell_walk-inl.h).
  void refill(int l) {
    LaneState& s = *s_;
    for (;;) {
      if (s.ray[l] < 0) {
        if (*next_ >= batch_.count) return idle(l);
        load(l, (*next_)++);
        continue;
      }
      if (s.opaque[l] || s.k[l] >= s.n[l]) {
        finish(l);
        continue;
      }
      return;
    }
  }

 private:
  void load(int l, int i) {
    LaneState& s = *s_;
    s.ray[l] = i;
    take_ray(batch_, i, l, &s);
    const float n = std::ceil((s.t1[l] - s.t0[l]) / ctx_.step_mm);
    s.n[l] = n > 0 ? static_cast<int>(n) : 0;
    s.k[l] = 0;
    s.cell_end[l] = ctx_.skipper ? 0 : s.n[l];
    s.opaque[l] = 0;
    s.tau[l] = s.r[l] = s.g[l] = s.b[l] = s.a[l] = 0.0f;
    if (mip_) s.tau[l] = -INFINITY;  // the running maximum
  }
  void finish(int l) {
    LaneState& s = *s_;
    const int i = s.ray[l];
    if (mip_) {
      if (s.n[l] > 0) {  // march_mip's window
        float intensity = (s.tau[l] - ctx_.mip_lo) * ctx_.mip_scale;
        intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
        s.r[l] = s.g[l] = s.b[l] = s.a[l] = intensity;
      }
      out_->r[i] = s.r[l], out_->g[i] = s.g[l], out_->b[i] = s.b[l];
    }  // else the colour is DeferredShading's, added to out_ directly
    out_->a[i] = s.a[l];
    if (s.opaque[l]) ++out_->terminated_early;
    s.ray[l] = -1;
  }
  void idle(int l) {
    LaneState& s = *s_;
    s.ray[l] = -1;
    s.idle[l] = -1;
    s.k[l] = 0;
    s.cell_end[l] = -1;  // never busy
    s.n[l] = 0;
    s.opaque[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t0[l] = s.t1[l] = s.off[l] = 0.0f;
    s.ix[l] = s.iy[l] = s.iz[l] = 0.0f;
  }

  const RayContext& ctx_;
  const RayBatch& batch_;
  BatchOut* out_;
  LaneState* s_;
  bool mip_;
  int* next_;
};

#ifndef DASRAY_WALKS_PER_STEP
#define DASRAY_WALKS_PER_STEP 1
#endif
// Cell-walk passes per step: a lane still in empty cells after them takes no sample this
// step and walks on in the next, while the other lanes sample, instead of every lane waiting
// for the longest chain of empty cells (native Cranium, fixed 0.5 + skipping: +15 % samples
// per core with 1 pass, +11 % with 2; lane use falls to 81 %, since a walking lane counts idle).
constexpr int kWalksPerStep = DASRAY_WALKS_PER_STEP;

// Brings every lane to a sample it must take: finishing and refilling in scalar code for the
// lanes whose ray ended, and for the others march_fixed's cell walk in lanes -- a lane in an
// empty cell jumps to the first lattice sample past it and looks again, a lane in an occupied
// one marches until that cell's exit sample.
HWY_INLINE void settle_lanes(Control& control, const CellWalk& walk, LaneState& s, int W, VF dt) {
  const DF df;
  const DI di;
  for (int walks = 0; walks < kWalksPerStep;) {
    const VI k = hn::Load(di, s.k), cell_end = hn::Load(di, s.cell_end), n = hn::Load(di, s.n);
    const auto need = hn::AndNot(hn::Ne(hn::Load(di, s.idle), hn::Zero(di)), hn::Not(hn::Lt(k, cell_end)));
    if (hn::AllFalse(di, need)) return;
    const auto ended = hn::Or(hn::Lt(hn::Load(di, s.ray), hn::Zero(di)),
                              hn::Or(hn::Ne(hn::Load(di, s.opaque), hn::Zero(di)), hn::Not(hn::Lt(k, n))));
    const auto refill = hn::And(need, ended);
    if (!hn::AllFalse(di, refill)) {
      alignas(64) std::int32_t r[kMaxLanes];
      hn::Store(hn::VecFromMask(di, refill), di, r);
      for (int l = 0; l < W; ++l)
        if (r[l]) control.refill(l);
      continue;
    }
    // Every lane left needs a cell visit at its sample k (only with skipping: without it
    // cell_end is n, so such a lane has ended).
    const VF t0 = hn::Load(df, s.t0), off = hn::Load(df, s.off);
    const VF seg = hn::Add(t0, hn::Mul(hn::ConvertTo(df, k), dt));
    const VF t = hn::Add(seg, hn::Mul(off, hn::Min(dt, hn::Sub(hn::Load(df, s.t1), seg))));
    const VF o[3] = {hn::Load(df, s.ox), hn::Load(df, s.oy), hn::Load(df, s.oz)};
    const VF d[3] = {hn::Load(df, s.dx), hn::Load(df, s.dy), hn::Load(df, s.dz)};
    const VF inv[3] = {hn::Load(df, s.ix), hn::Load(df, s.iy), hn::Load(df, s.iz)};
    const LaneCell cell = walk.visit_crossing(o, d, inv, t);
    ++walks;
    const VI exit_k = lane_first_sample(cell.t_exit, t0, hn::GetLane(dt), off, n);
    const VI next = hn::IfThenElse(hn::Gt(exit_k, k), exit_k, hn::Add(k, hn::Set(di, 1)));
    const auto empty = hn::RebindMask(di, cell.empty);
    hn::Store(hn::IfThenElse(hn::And(need, empty), next, k), di, s.k);
    hn::Store(hn::IfThenElse(hn::AndNot(empty, need), next, cell_end), di, s.cell_end);
  }
}

#ifndef DASRAY_FIXED_PACKETS
#define DASRAY_FIXED_PACKETS 2
#endif
// Packets that march a tile together, stepped in turn (as in march_das_packet.cpp).
constexpr int kFixedPackets = DASRAY_FIXED_PACKETS;

template <class T, bool Mip>
void MarchT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const RayContext& ctx = *sc.ctx;
  const TfTable& table = *ctx.table;
  // MIP: one packet (two measured 0.88-0.92x its samples per core: no gather chain to overlap).
  constexpr int kPackets = Mip ? 1 : kFixedPackets;
  LaneState lanes[kPackets];  // every lane idle and zeroed until refill loads a ray
  int next = 0;
  std::optional<Control> controls[kPackets];
  for (int q = 0; q < kPackets; ++q) {
    controls[q].emplace(sc, batch, out, &lanes[q], &next);
    LaneState& s = lanes[q];
    s = LaneState{};
    for (int l = 0; l < W; ++l) s.ray[l] = -1;
  }
  for (int i = 0; i < batch.count; ++i) {
    out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;
    out->depth_mm[i] = INFINITY;
  }

  const Grid grid(sc);
  const Shader shader(ctx);
  const CellWalk walk(ctx.skipper);
  const VF dt = hn::Set(df, ctx.step_mm), zero = hn::Zero(df);
  const float* entries = reinterpret_cast<const float*>(table.entries.data());
  DeferredShading shading(grid, shader, entries, sc.shaded, out);
  const VF term = hn::Set(df, ctx.termination_depth_mm);
  const bool shaded = sc.shaded;
  // Without skipping, settling only finishes and refills: at the step's start, as it measured
  // faster there (1.03-1.06x a frame's CPU time at the end).
  const bool walk_last = static_cast<bool>(ctx.skipper);

  // One step of every busy lane of a packet, then (with skipping) the walk for the lanes
  // whose interval that step ended; false once the packet has no ray left. The walk comes last
  // so its results (gathers, a division in double) are first read in the packet's next step,
  // after the other packets' steps, instead of at once by this step's sample positions: a
  // frame's CPU time fell 11-12 % (native and 256^3 Cranium, fixed 0.5 + skipping) for the same
  // lanes and passes.
  const auto step = [&](LaneState& s, Control& control) HWY_ATTR -> bool {
    if (!walk_last) settle_lanes(control, walk, s, W, dt);
    const VI kk = hn::Load(di, s.k);
    const auto busy_i = hn::Lt(kk, hn::Load(di, s.cell_end));
    if (hn::AllFalse(di, busy_i)) {  // every lane idle (the packet is done), or still walking
      if (walk_last) settle_lanes(control, walk, s, W, dt);
      return !hn::AllFalse(di, hn::Eq(hn::Load(di, s.idle), hn::Zero(di)));
    }
    const MF busy = hn::RebindMask(df, busy_i);
    const std::size_t busy_count = hn::CountTrue(df, busy);
    out->samples += static_cast<std::int64_t>(busy_count);
    out->lane_steps += W;
    out->busy_lane_steps += static_cast<std::int64_t>(busy_count);

    // Position of each lane's sample k (march_fixed's position and segment_length).
    const VF seg = hn::Add(hn::Load(df, s.t0), hn::Mul(hn::ConvertTo(df, kk), dt));
    const VF len = hn::Min(dt, hn::Sub(hn::Load(df, s.t1), seg));
    const VF t = hn::Add(seg, hn::Mul(hn::Load(df, s.off), len));
    const VF px = hn::Add(hn::Load(df, s.ox), hn::Mul(hn::Load(df, s.dx), t));
    const VF py = hn::Add(hn::Load(df, s.oy), hn::Mul(hn::Load(df, s.dy), t));
    const VF pz = hn::Add(hn::Load(df, s.oz), hn::Mul(hn::Load(df, s.dz), t));

    const Cell cell = grid.locate(px, py, pz);
    const VF value = grid.value<T>(cell);
    if (shaded && s.drew) {
      // A packet that drew last step likely draws again: prefetch the codes the next sample
      // (one step on, near enough) shades from, while this step's gathers wait.
      const VF ddx = hn::Mul(hn::Load(df, s.dx), dt), ddy = hn::Mul(hn::Load(df, s.dy), dt);
      const VF ddz = hn::Mul(hn::Load(df, s.dz), dt);
      grid.prefetch_gradient(grid.locate(hn::Add(px, ddx), hn::Add(py, ddy), hn::Add(pz, ddz)));
    }

    if constexpr (Mip) {  // march_mip: the running maximum, nothing else
      const VF v_max = hn::Load(df, s.tau);
      hn::Store(hn::IfThenElse(hn::And(busy, hn::Gt(value, v_max)), value, v_max), df, s.tau);
      hn::Store(hn::IfThenElse(hn::RebindMask(di, busy), hn::Add(kk, hn::Set(di, 1)), kk), di, s.k);
      if (walk_last) settle_lanes(control, walk, s, W, dt);
      return true;
    }

    // Classification and optical depth.
    const VI entry = table_index(table, value);
    const VI entry4 = hn::ShiftLeft<2>(entry);
    const VF sigma = entry_sigma(entries, entry4);
    const VF tau_old = hn::Load(df, s.tau);
    const VF tau = hn::Add(tau_old, hn::Mul(sigma, len));
    hn::Store(hn::IfThenElse(busy, tau, tau_old), df, s.tau);
    const MF opaque = hn::And(busy, hn::Ge(tau, term));

    const MF draw = hn::And(busy, hn::Gt(sigma, zero));
    s.drew = !hn::AllFalse(df, draw);
    if (s.drew) {
      VF alpha = hn::GatherIndex(df, ctx.nominal_alpha.data(), entry);
      const MF short_segment = hn::AndNot(hn::Eq(len, dt), draw);
      if (!hn::AllFalse(df, short_segment)) {  // the clipped last segment: exp, per lane
        // Zeroed only so GCC sees every lane written (the stores fill W of kMaxLanes); this
        // runs once a ray, at its clipped last segment.
        alignas(64) float al[kMaxLanes] = {}, sg[kMaxLanes] = {}, ln[kMaxLanes] = {};
        alignas(64) std::int32_t is_short[kMaxLanes] = {};
        hn::Store(alpha, df, al);
        hn::Store(sigma, df, sg);
        hn::Store(len, df, ln);
        hn::Store(hn::VecFromMask(di, hn::RebindMask(di, short_segment)), di, is_short);
        for (int l = 0; l < W; ++l)
          if (is_short[l]) al[l] = 1.0f - std::exp(-sg[l] * ln[l] / ctx.voxel_mm);
        alpha = hn::Load(df, al);
      }
      shading.draw(draw, alpha, hn::Load(di, s.ray), cell, entry4, hn::Load(df, s.vx), hn::Load(df, s.vy),
                   hn::Load(df, s.vz), s.a);
    }
    // Advance; a lane that turned opaque or ran out of samples goes to its control next step.
    const VI opaque_i = hn::VecFromMask(di, hn::RebindMask(di, opaque));
    hn::Store(hn::IfThenElse(hn::RebindMask(di, busy), hn::Add(kk, hn::Set(di, 1)), kk), di, s.k);
    hn::Store(hn::Or(hn::Load(di, s.opaque), opaque_i), di, s.opaque);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, opaque), hn::Set(di, -1), hn::Load(di, s.cell_end)), di, s.cell_end);
    if (walk_last) settle_lanes(control, walk, s, W, dt);
    return true;
  };
  int busy = kPackets;
  bool running[kPackets];
  for (bool& r : running) r = true;
  while (busy > 0)
    for (int q = 0; q < kPackets; ++q)
      if (running[q] && !(running[q] = step(lanes[q], *controls[q]))) --busy;
  shading.flush();
}

template <bool Mip>
void MarchVoxels(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.voxel_bytes == 1) MarchT<std::uint8_t, Mip>(scene, batch, out);
  else if (scene.is_signed) MarchT<std::int16_t, Mip>(scene, batch, out);
  else MarchT<std::uint16_t, Mip>(scene, batch, out);
}

void March(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.mip) MarchVoxels<true>(scene, batch, out);
  else MarchVoxels<false>(scene, batch, out);
}

int LaneCount() { return static_cast<int>(hn::Lanes(DF())); }

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(March);
HWY_EXPORT(LaneCount);

namespace {
// The targets worth a packet: narrower ones leave rendering to the scalar per-ray path.
constexpr std::int64_t kPacketTargets = HWY_AVX2 | HWY_AVX3;

std::int64_t best_packet_target() {
  const std::int64_t t = hwy::SupportedTargets() & kPacketTargets;
  return t & -t;  // lowest bit = best target
}
}  // namespace

bool fixed_available() { return best_packet_target() != 0; }

int lanes() { return fixed_available() ? HWY_DYNAMIC_DISPATCH(LaneCount)() : 0; }

const char* target_name() {
  const std::int64_t t = best_packet_target();
  return t == HWY_AVX3 ? "AVX3" : (t == HWY_AVX2 ? "AVX2" : "none");
}

bool force_target(const char* name) {
  if (std::strcmp(name, "auto") == 0) {
    hwy::SetSupportedTargetsForTest(0);
    return true;
  }
  const std::int64_t want = std::strcmp(name, "avx2") == 0 ? HWY_AVX2 : (std::strcmp(name, "avx512") == 0 ? HWY_AVX3 : 0);
  hwy::SetSupportedTargetsForTest(0);
  if (want == 0 || (hwy::SupportedTargets() & want) == 0) return false;
  hwy::SetSupportedTargetsForTest(want | HWY_SCALAR);
  return true;
}

void march(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(March)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
