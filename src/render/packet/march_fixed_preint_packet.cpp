// Pre-integrated fixed steps in lanes (march_fixed_preint_packet.h): one ray per lane, each
// lane taking one sample a step, in march_fixed_preintegrated's operation order (compiled with
// contraction off), so it gives that march's image bit for bit.
//
// Per lane in scalar code: entering, the macrocell walk and its empty-run jumps, a segment's
// optical depth and opacity (one exp), finishing (the stretch after the last sample) and
// taking the next ray. In SIMD: the sample's value (pair gathers), the segment's
// pre-integrated class (preintegration_lanes-inl.h), the shading at its midpoint and "over".
#include <cmath>

#include "march_fixed_preint_packet.h"
#include "../empty_space.h"
#include "../march.h"
#include "../shading.h"
#include "dasray/preintegration.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_fixed_preint_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"
#include "render/packet/piece_draw-inl.h"
#include "render/packet/preintegration_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

struct PreintLanes {
  alignas(64) int ray[kMaxLanes], opaque[kMaxLanes], have_prev[kMaxLanes];
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t0[kMaxLanes], t1[kMaxLanes], off[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float t[kMaxLanes];  // this step's sample position
  alignas(64) float t_prev[kMaxLanes], v_prev[kMaxLanes], tau[kMaxLanes];
  alignas(64) float r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes];
  std::int64_t k[kMaxLanes], n[kMaxLanes], cell_end_k[kMaxLanes];
  bool closing[kMaxLanes];  // this sample closes the segment entering an empty run
  RayInverse inverse[kMaxLanes];
};

template <class T>
class PreintControl {
 public:
  PreintControl(const FixedScene& sc, const RayBatch& batch, BatchOut* out, PreintLanes* s)
      : ctx_(*sc.ctx), grid_(*sc.volume), batch_(batch), out_(out), s_(s), table_(*ctx_.table), dt_(ctx_.step_mm) {}

  // Brings lane l to its next sample (finishing rays and taking the tile's next ones): its
  // position s.t, and whether it closes a segment before an empty run (s.closing).
  void settle(int l) {
    PreintLanes& s = *s_;
    for (;;) {
      if (s.ray[l] < 0) {
        if (next_ >= batch_.count) return idle(l);
        load(l, next_++);
        continue;
      }
      if (s.opaque[l] || s.k[l] >= s.n[l]) {
        finish(l);
        continue;
      }
      const std::int64_t k = s.k[l], n = s.n[l];
      if (k >= s.cell_end_k[l]) {
        const IndexRay r = ray(l);
        const CellVisit cell = visit_cell(ctx_.skipper, r, s.inverse[l], position(l, k));
        const std::int64_t exit_k = first_sample_at_or_after(cell.t_exit, s.t0[l], dt_, s.off[l], n);
        std::int64_t end = exit_k > k ? exit_k : k + 1;
        // A run of empty cells is one jump: the samples at the cells' own exits are not needed.
        while (cell.empty && end < n) {
          const CellVisit next = visit_cell(ctx_.skipper, r, s.inverse[l], position(l, end));
          if (!next.empty) break;
          const std::int64_t next_k = first_sample_at_or_after(next.t_exit, s.t0[l], dt_, s.off[l], n);
          end = next_k > end ? next_k : end + 1;
        }
        s.cell_end_k[l] = end;
        if (cell.empty && end - 1 > k) {
          if (s.have_prev[l]) {  // close the segment that enters the run
            s.t[l] = position(l, k);
            s.closing[l] = true;
            return;
          }
          s.k[l] = end - 1;  // the chords inside the run are transparent
          continue;
        }
      }
      s.t[l] = position(l, k);
      s.closing[l] = false;
      return;
    }
  }

  // Lane l's sample v at s.t: the segment it ends (class `seg`, pre-integrated in lanes)
  // counted, for the caller to draw from `d`; the lane moves on.
  void sampled(int l, float v, const SegmentClass& seg, DrawLanes* d) {
    PreintLanes& s = *s_;
    ++out_->samples;
    const float t = s.t[l];
    d->draw[l] = 0;
    if (s.have_prev[l]) add(l, s.t_prev[l], t, seg, d);
    else if (s.k[l] == 0) add(l, s.t0[l], t, table_.entries[table_.index(v)], d);
    if (s.closing[l]) {
      s.have_prev[l] = 0;
      s.k[l] = s.cell_end_k[l] - 1;
      return;
    }
    s.have_prev[l] = 1;
    s.t_prev[l] = t, s.v_prev[l] = v;
    ++s.k[l];
  }

 private:
  IndexRay ray(int l) const { return lane_ray(*s_, l); }
  float position(int l, std::int64_t k) const {
    const PreintLanes& s = *s_;
    const float seg_start = s.t0[l] + static_cast<float>(k) * dt_;
    return seg_start + s.off[l] * min_of(dt_, s.t1[l] - seg_start);
  }

  // march_fixed_preintegrated's add for lane l: the stretch [ta, tb] classified as c.
  void add(int l, float ta, float tb, const SegmentClass& c, DrawLanes* d) {
    PreintLanes& s = *s_;
    const float length = tb - ta;
    if (!(c.a > 0.0f) || !(length > 0.0f)) return;
    s.tau[l] += c.a * length;
    d->draw[l] = -1;
    d->alpha[l] = 1.0f - std::exp(-c.a * length / ctx_.voxel_mm);
    d->cr[l] = c.r, d->cg[l] = c.g, d->cb[l] = c.b;
    d->at[l] = 0.5f * (ta + tb);
    if (s.tau[l] >= ctx_.termination_depth_mm) s.opaque[l] = 1;
  }

  void load(int l, int i) {
    PreintLanes& s = *s_;
    s.ray[l] = i;
    take_ray_path(batch_, i, l, s_);
    s.t0[l] = batch_.t0[i], s.off[l] = batch_.offset[i];
    s.inverse[l] = RayInverse(ray(l));
    s.n[l] = static_cast<std::int64_t>(std::ceil((s.t1[l] - s.t0[l]) / dt_));
    s.k[l] = 0;
    s.cell_end_k[l] = ctx_.skipper ? 0 : s.n[l];
    s.opaque[l] = s.have_prev[l] = 0;
    s.tau[l] = s.r[l] = s.g[l] = s.b[l] = s.a[l] = 0.0f;
  }
  // The stretch after the last sample keeps its value; then the ray's colour goes back.
  void finish(int l) {
    PreintLanes& s = *s_;
    if (!s.opaque[l] && s.have_prev[l] && s.k[l] == s.n[l] && s.n[l] > 0) {
      const SegmentClass& c = table_.entries[table_.index(s.v_prev[l])];
      const float length = s.t1[l] - s.t_prev[l];
      if (c.a > 0.0f && length > 0.0f) {
        s.tau[l] += c.a * length;
        const float alpha = 1.0f - std::exp(-c.a * length / ctx_.voxel_mm);
        const Vec3f p = ray(l).at(0.5f * (s.t_prev[l] + s.t1[l]));
        const Vec3f gradient = ctx_.shading_table ? ctx_.shading_table->trilinear(p) : Vec3f{};
        Rgba acc{s.r[l], s.g[l], s.b[l], s.a[l]};
        composite_over(&acc, shade(ctx_, c, gradient, ShadingRay{{s.vx[l], s.vy[l], s.vz[l]}}), alpha);
        s.r[l] = acc.r, s.g[l] = acc.g, s.b[l] = acc.b, s.a[l] = acc.a;
        if (s.tau[l] >= ctx_.termination_depth_mm) s.opaque[l] = 1;
      }
    }
    const int i = s.ray[l];
    out_->r[i] = s.r[l], out_->g[i] = s.g[l], out_->b[i] = s.b[l], out_->a[i] = s.a[l];
    if (s.opaque[l]) ++out_->terminated_early;
    s.ray[l] = -1;
  }
  void idle(int l) {
    PreintLanes& s = *s_;
    s.ray[l] = -1;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t[l] = s.v_prev[l] = s.t_prev[l] = 0.0f;
  }

  const RayContext& ctx_;
  GridView<T> grid_;
  const RayBatch& batch_;
  BatchOut* out_;
  PreintLanes* s_;
  const TfTable& table_;
  float dt_;
  int next_ = 0;
};

template <class T>
void MarchFixedPreintT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  PreintLanes s;
  DrawLanes d;
  PreintControl<T> control(sc, batch, out, &s);
  for (int l = 0; l < W; ++l) {
    s.ray[l] = -1;
    s.t[l] = s.v_prev[l] = s.t_prev[l] = 0.0f;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;
  }
  for (int i = 0; i < batch.count; ++i) {
    out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;
    out->depth_mm[i] = INFINITY;
  }
  const Grid grid(sc);
  const Shader shader(*sc.ctx);
  const PreintegrationTable& pre = *sc.ctx->preintegration;
  alignas(64) float v_l[kMaxLanes], seg_r[kMaxLanes], seg_g[kMaxLanes], seg_b[kMaxLanes], seg_a[kMaxLanes];

  for (;;) {
    for (int l = 0; l < W; ++l) control.settle(l);
    const MF busy = hn::RebindMask(df, hn::Not(hn::Lt(hn::Load(di, s.ray), hn::Zero(di))));
    if (hn::AllFalse(df, busy)) break;
    out->lane_steps += W;
    out->busy_lane_steps += static_cast<std::int64_t>(hn::CountTrue(df, busy));

    // Every lane's sample and the pre-integrated class of the segment it ends.
    const VF ox = hn::Load(df, s.ox), oy = hn::Load(df, s.oy), oz = hn::Load(df, s.oz);
    const VF dx = hn::Load(df, s.dx), dy = hn::Load(df, s.dy), dz = hn::Load(df, s.dz);
    const VF t = hn::Load(df, s.t);
    const VF v = grid.value<T>(
        grid.locate(hn::Add(ox, hn::Mul(dx, t)), hn::Add(oy, hn::Mul(dy, t)), hn::Add(oz, hn::Mul(dz, t))));
    hn::Store(v, df, v_l);
    const SegmentLanes seg = segment_lanes(pre, hn::Load(df, s.v_prev), v);
    hn::Store(seg.r, df, seg_r), hn::Store(seg.g, df, seg_g), hn::Store(seg.b, df, seg_b);
    hn::Store(seg.a, df, seg_a);

    bool any_draw = false;
    for (int l = 0; l < W; ++l) {
      d.draw[l] = 0;
      if (s.ray[l] < 0) continue;
      control.sampled(l, v_l[l], SegmentClass{seg_r[l], seg_g[l], seg_b[l], seg_a[l]}, &d);
      any_draw |= d.draw[l] != 0;
    }
    if (!any_draw) continue;
    draw_pieces(grid, shader, sc.shaded, d, ox, oy, oz, dx, dy, dz, &s);
  }
}

void MarchFixedPreint(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.voxel_bytes == 1) MarchFixedPreintT<std::uint8_t>(scene, batch, out);
  else if (scene.is_signed) MarchFixedPreintT<std::int16_t>(scene, batch, out);
  else MarchFixedPreintT<std::uint16_t>(scene, batch, out);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(MarchFixedPreint);

void march_fixed_preintegrated(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(MarchFixedPreint)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
