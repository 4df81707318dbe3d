// First-hit isosurfaces in lanes (packet_batch.h, march_iso): each lane steps its own ray on
// march_iso's lattice (t0 + (k + offset) dt, then t1), with its own macrocell walk, until the
// value crosses the isovalue. A lane that meets a crossing queues its bracket and takes the
// tile's next ray; at the tile's end the queued crossings are refined (Algorithm 1) and
// shaded W at a time in lanes too, so the refinement's samples are gathers like the march's
// rather than one scalar sample after another. Written in march_iso's operation order and
// compiled with contraction off, so the image, the depth map and the sample counts are
// march_iso's bit for bit (tests/packet_core_test.cpp).
#include <cmath>

#include "packet_batch.h"
#include "../empty_space.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_iso_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"
#include "render/packet/cell_walk-inl.h"
#include "render/packet/hit_queue-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// One lane's ray: the lattice index k of its next sample, the last sample taken (t_prev,
// f_prev = value - isovalue) and the exit of the occupied cell it is in. ray < 0: no ray.
// fresh (all bits set): the lane's next step takes march_iso's first sample, at t0, beside the
// other lanes' lattice samples rather than as a scalar sample of its own.
struct IsoLanes {
  alignas(64) int ray[kMaxLanes], k[kMaxLanes], n[kMaxLanes];
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t0[kMaxLanes], t1[kMaxLanes], off[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float t_prev[kMaxLanes], f_prev[kMaxLanes], cell_end[kMaxLanes];
  alignas(64) int fresh[kMaxLanes];
  alignas(64) int parked[kMaxLanes];  // no ray and none left in the tile: never settled again
  alignas(64) float ix[kMaxLanes], iy[kMaxLanes], iz[kMaxLanes];  // RayInverse, for the cell walk
};

template <class T>
class IsoControl {
 public:
  IsoControl(const FixedScene& sc, const RayBatch& batch, BatchOut* out, IsoLanes* s, HitQueue* hits)
      : ctx_(*sc.ctx), batch_(batch), out_(out), s_(s), hits_(hits) {}

  // Brings lane l to a ray with samples left (finishing the rays that ran out, taking the
  // tile's next ones); leaves it without a ray when the tile has none left.
  void settle(int l) {
    IsoLanes& s = *s_;
    for (;;) {
      if (s.ray[l] >= 0 && s.t_prev[l] < s.t1[l]) return;
      if (s.ray[l] >= 0) s.ray[l] = -1;  // ran out without a crossing: stays transparent
      if (next_ >= batch_.count) return idle(l);
      load(l, next_++);
    }
  }

  // The crossing bracketed by the lane's last sample and (t, f) joins the queue refine_hits
  // works through; the lane's ray is done.
  void hit(int l, float t, float f) { hits_->push(s_, l, s_->t_prev[l], s_->f_prev[l], t, f); }

 private:
  void load(int l, int i) {
    IsoLanes& s = *s_;
    s.ray[l] = i;
    take_ray(batch_, i, l, &s);
    s.n[l] = static_cast<int>(static_cast<std::int64_t>(std::ceil((s.t1[l] - s.t0[l]) / ctx_.step_mm)));
    s.k[l] = 0;
    s.t_prev[l] = s.t0[l];
    s.f_prev[l] = 0.0f;
    s.cell_end[l] = -INFINITY;
    // A ray with no lattice samples still counts march_iso's first one, which it never reads.
    s.fresh[l] = s.t0[l] < s.t1[l] ? -1 : 0;
    if (!s.fresh[l]) ++out_->samples;
  }
  void idle(int l) {
    IsoLanes& s = *s_;
    s.ray[l] = -1;
    s.k[l] = s.n[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t0[l] = s.t1[l] = s.off[l] = s.t_prev[l] = s.f_prev[l] = 0.0f;
    s.ix[l] = s.iy[l] = s.iz[l] = 0.0f;
    s.cell_end[l] = INFINITY;
    s.fresh[l] = 0;
    s.parked[l] = -1;
  }

  const RayContext& ctx_;
  const RayBatch& batch_;
  BatchOut* out_;
  IsoLanes* s_;
  HitQueue* hits_;
  int next_ = 0;
};

template <class T>
void MarchIsoT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const RayContext& ctx = *sc.ctx;
  IsoLanes s{};
  HitQueue hits;
  IsoControl<T> control(sc, batch, out, &s, &hits);
  for (int l = 0; l < W; ++l) s.ray[l] = -1;
  for (int i = 0; i < batch.count; ++i) {
    out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;
    out->depth_mm[i] = INFINITY;
  }
  const Grid grid(sc);
  const bool skip = static_cast<bool>(ctx.skipper);
  const CellWalk walk(ctx.skipper);
  const float dt_s = ctx.step_mm;
  const VF dt = hn::Set(df, dt_s), iso = hn::Set(df, ctx.isovalue), zero = hn::Zero(df);
  const VI one = hn::Set(di, 1);
  alignas(64) float t_l[kMaxLanes], f_l[kMaxLanes];

  for (;;) {
    {
      const MF ended = hn::AndNot(hn::RebindMask(df, hn::Ne(hn::Load(di, s.parked), hn::Zero(di))),
                                  hn::Or(hn::RebindMask(df, hn::Lt(hn::Load(di, s.ray), hn::Zero(di))),
                                         hn::Not(hn::Lt(hn::Load(df, s.t_prev), hn::Load(df, s.t1)))));
      if (!hn::AllFalse(df, ended)) for_each_lane(df, ended, [&](int l) { control.settle(l); });
    }
    const auto busy_i = hn::Not(hn::Lt(hn::Load(di, s.ray), hn::Zero(di)));
    if (hn::AllFalse(di, busy_i)) break;
    const MF busy = hn::RebindMask(df, busy_i);
    const std::size_t busy_count = hn::CountTrue(df, busy);
    out->lane_steps += W;
    out->busy_lane_steps += static_cast<std::int64_t>(busy_count);

    // march_iso's next lattice position, min(t0 + (k + offset) dt, t1); a lane whose
    // position does not pass its last sample only advances k. A fresh lane samples t0 and
    // keeps k.
    const VI k = hn::Load(di, s.k), fresh_i = hn::Load(di, s.fresh);
    const MF fresh = hn::RebindMask(df, hn::Ne(fresh_i, hn::Zero(di)));
    const VF t0 = hn::Load(df, s.t0), t1 = hn::Load(df, s.t1), t_prev = hn::Load(df, s.t_prev);
    const VF a = hn::Add(t0, hn::Mul(hn::Add(hn::ConvertTo(df, k), hn::Load(df, s.off)), dt));
    const VF t = hn::IfThenElse(fresh, t0, hn::IfThenElse(hn::Lt(a, t1), a, t1));
    VI k_next = hn::IfThenElse(hn::AndNot(hn::RebindMask(di, fresh), busy_i), hn::Add(k, one), k);
    hn::Store(hn::Zero(di), di, s.fresh);
    const MF take = hn::And(busy, hn::Or(fresh, hn::Gt(t, t_prev)));
    if (hn::AllFalse(df, take)) {
      hn::Store(k_next, di, s.k);
      continue;
    }
    out->samples += static_cast<std::int64_t>(hn::CountTrue(df, take));
    const VF o[3] = {hn::Load(df, s.ox), hn::Load(df, s.oy), hn::Load(df, s.oz)};
    const VF d[3] = {hn::Load(df, s.dx), hn::Load(df, s.dy), hn::Load(df, s.dz)};
    const VF px = hn::Add(o[0], hn::Mul(d[0], t)), py = hn::Add(o[1], hn::Mul(d[1], t)), pz = hn::Add(o[2], hn::Mul(d[2], t));
    const VF f = hn::Sub(grid.value<T>(grid.locate(px, py, pz)), iso);
    const VF f_prev = hn::Load(df, s.f_prev);
    const MF crossing = hn::AndNot(fresh, hn::And(take, hn::Xor(hn::Lt(f, zero), hn::Lt(f_prev, zero))));
    const MF moved = hn::AndNot(crossing, take);
    hn::Store(hn::IfThenElse(moved, t, t_prev), df, s.t_prev);
    hn::Store(hn::IfThenElse(moved, f, f_prev), df, s.f_prev);

    // A lane that moved and passed its cell's exit looks at the cell (or, in an occupied cell,
    // the octant) it is in now: an empty one sends it to the first lattice sample past the
    // exit, an occupied one becomes its cell.
    if (skip) {
      const VF cell_end = hn::Load(df, s.cell_end);
      const MF visit = hn::AndNot(fresh, hn::And(moved, hn::Ge(t, cell_end)));
      if (!hn::AllFalse(df, visit)) {
        const VF inv[3] = {hn::Load(df, s.ix), hn::Load(df, s.iy), hn::Load(df, s.iz)};
        const LaneCell cell = walk.visit_crossing(o, d, inv, t);
        const VI next = lane_first_sample(cell.t_exit, hn::Load(df, s.t0), dt_s, hn::Load(df, s.off), hn::Load(di, s.n));
        const auto jump = hn::RebindMask(di, hn::And(visit, cell.empty));
        k_next = hn::IfThenElse(hn::And(jump, hn::Gt(next, k_next)), next, k_next);
        hn::Store(hn::IfThenElse(hn::AndNot(cell.empty, visit), cell.t_exit, cell_end), df, s.cell_end);
      }
    }
    hn::Store(k_next, di, s.k);

    if (!hn::AllFalse(df, crossing)) {
      hn::Store(t, df, t_l);
      hn::Store(f, df, f_l);
      for_each_lane(df, crossing, [&](int l) { control.hit(l, t_l[l], f_l[l]); });
    }
  }
  refine_hits<T>(sc, grid, ctx.shading.enabled, 0.0f, ctx.iso_refine_iterations, &hits, out);
}

void MarchIso(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.voxel_bytes == 1) MarchIsoT<std::uint8_t>(scene, batch, out);
  else if (scene.is_signed) MarchIsoT<std::int16_t>(scene, batch, out);
  else MarchIsoT<std::uint16_t>(scene, batch, out);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(MarchIso);

void march_iso(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(MarchIso)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
