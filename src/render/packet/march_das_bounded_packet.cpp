// The bounded DAS rule in lanes (march_das_bounded_packet.h): one ray per lane, so the
// dependent loads of one ray's step chain (the value at the next position, the shading
// gradient of its piece) overlap those of the other W - 1 lanes instead of stalling alone.
// Written in march_das_bounded's operation order and compiled with contraction off, so it
// gives that march's image bit for bit.
//
// Per lane in scalar code (the same functions the scalar march calls): entering, the macrocell
// walk, the step rule (one block-bound read and the extinction-range queries), classifying a
// piece (a table entry), its optical depth and the transmittance,
// finishing and taking the next ray, and the rare steps that bracket a crossing (Algorithm 1
// and the two pieces it splits the step into). In SIMD: the next position, its value (four
// pair gathers), a plain piece's pre-integrated class (preintegration_lanes-inl.h: gathers
// from the float pair table), and the drawing of the pieces (gradient-table gathers,
// Blinn-Phong, "over").
#include <cmath>

#include "march_das_bounded_packet.h"
#include "../das_bounded_rule.h"
#include "../empty_space.h"
#include "../march.h"
#include "../shading.h"
#include "dasray/das.h"
#include "dasray/das_bounds.h"
#include "dasray/preintegration.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_das_bounded_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"
#include "render/packet/piece_draw-inl.h"
#include "render/packet/preintegration_lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

struct BoundedLanes {
  alignas(64) int ray[kMaxLanes], done[kMaxLanes], opaque[kMaxLanes];
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t1[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float t[kMaxLanes], v[kMaxLanes], tn[kMaxLanes], cell_end[kMaxLanes];
  alignas(64) float tau[kMaxLanes], transmittance[kMaxLanes], depth[kMaxLanes];
  alignas(64) float r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes];
  RayInverse inverse[kMaxLanes];
  BoundRay bound_ray[kMaxLanes];
  ChangeBound change[kMaxLanes];
};

template <class T>
class BoundedControl {
 public:
  BoundedControl(const FixedScene& sc, const RayBatch& batch, BatchOut* out, BoundedLanes* s)
      : ctx_(*sc.ctx), sc_(sc), grid_(*sc.volume), batch_(batch), out_(out), s_(s), bounds_(*ctx_.das_bounds),
        sigma_(*ctx_.sigma_range), pre_(ctx_.preintegration), vox_(ctx_.voxel_mm),
        d1_(ctx_.das_d1_mm / vox_), d2_(min_of(ctx_.das_d2_mm / vox_, DasBoundGrid::kReach)) {}

  float value(int l, float t) const { return sample_trilinear(grid_, ray(l).at(t)); }

  // Brings lane l to a step it must take (finishing rays and taking the tile's next ones),
  // then chooses where the step ends (s.tn), as march_das_bounded does before each step.
  void settle(int l) {
    BoundedLanes& s = *s_;
    for (;;) {
      if (s.ray[l] < 0) {
        if (next_ >= batch_.count) return idle(l);
        load(l, next_++);
        continue;
      }
      if (s.done[l] || !(s.t[l] < s.t1[l])) {
        finish(l);
        continue;
      }
      break;
    }
    const float t = s.t[l];
    const float run_end = skip_empty(l, t);
    s.change[l].advance(ray(l).at(t), t / vox_);
    const BoundedStepInput in{s.v[l], ctx_.isovalue, &s.change[l], s.transmittance[l], d1_, d2_, ctx_.das_tolerance,
                              !sc_.first_hit};
    const float step = bounded_das_step(in, sigma_) * vox_;
    s.tn[l] = min_of(run_end > t + step ? run_end : t + step, s.t1[l]);
  }

  // A step whose ends bracket the isovalue: Algorithm 1, then das-iso's surface or the two
  // pieces the crossing splits the step into, drawn here.
  void cross(int l, float tn, float vn) {
    BoundedLanes& s = *s_;
    const float iso = ctx_.isovalue;
    const float t = s.t[l], v = s.v[l];
    const auto f = [&](float x) { return value(l, x) - iso; };
    const Crossing c = bisect_crossing(f, t, v - iso, tn, vn - iso, ctx_.das_epsilon_mm, ctx_.das_max_iterations);
    out_->bisection_iterations += c.iterations;
    if (sc_.first_hit) {
      s.depth[l] = c.t;
      s.done[l] = s.opaque[l] = 1;
      const Rgba lit = shade(ctx_, ctx_.iso_color, surface_gradient(l, c.t), view(l));
      s.r[l] = lit.r, s.g[l] = lit.g, s.b[l] = lit.b, s.a[l] = 1.0f;
      return;
    }
    float alpha;
    SegmentClass cls;
    if (add_piece(l, t, c.t, v, iso, &alpha, &cls)) draw_now(l, cls, alpha, pre_ ? 0.5f * (t + c.t) : t);
    if (!s.done[l] && add_piece(l, c.t, tn, pre_ ? iso : vn, vn, &alpha, &cls)) draw_now(l, cls, alpha, c.t);
  }

  // The piece [t, tn] of a lane that does not cross: counted here, drawn by the caller in
  // SIMD from `d`; `known`: its pre-integrated class, classified in lanes (null: classify here).
  void plain(int l, float tn, float vn, const SegmentClass* known, DrawLanes* d) {
    const BoundedLanes& s = *s_;
    float alpha;
    SegmentClass cls;
    d->draw[l] = add_piece(l, s.t[l], tn, s.v[l], vn, &alpha, &cls, known) ? -1 : 0;
    if (!d->draw[l]) return;
    d->alpha[l] = alpha;
    d->cr[l] = cls.r, d->cg[l] = cls.g, d->cb[l] = cls.b;
    d->at[l] = pre_ ? 0.5f * (s.t[l] + tn) : s.t[l];
  }

 private:
  IndexRay ray(int l) const { return lane_ray(*s_, l); }
  ShadingRay view(int l) const { return {{s_->vx[l], s_->vy[l], s_->vz[l]}}; }
  Vec3f surface_gradient(int l, float t) const {
    return ctx_.shading_table ? ctx_.shading_table->trilinear(ray(l).at(t)) : Vec3f{};
  }

  // march_das_bounded's skip_empty: the end of the run of skippable cells holding t.
  float skip_empty(int l, float t) {
    BoundedLanes& s = *s_;
    if (!ctx_.skipper || t < s.cell_end[l]) return t;
    const IndexRay r = ray(l);
    while (t < s.t1[l]) {
      const CellVisit cell = visit_cell(ctx_.skipper, r, s.inverse[l], t);
      if (!cell.empty) {
        s.cell_end[l] = cell.t_exit;
        return t;
      }
      t = cell.t_exit > t ? cell.t_exit : t + 1e-3f * vox_;
    }
    return s.t1[l];
  }

  // march_das_bounded's add_piece for lane l: false when the piece is transparent or empty.
  bool add_piece(int l, float ta, float tb, float va, float vb, float* alpha, SegmentClass* cls,
                 const SegmentClass* known = nullptr) {
    BoundedLanes& s = *s_;
    const TfTable& table = *ctx_.table;
    const SegmentClass c = known ? *known : pre_ ? pre_->segment(va, vb) : table.entries[table.index(va)];
    if (!(c.a > 0.0f) || !(tb > ta)) return false;
    const float pass = std::exp(-c.a * (tb - ta) / vox_);
    s.tau[l] += c.a * (tb - ta);
    s.transmittance[l] *= pass;
    if (s.tau[l] >= ctx_.termination_depth_mm) s.opaque[l] = s.done[l] = 1;
    *alpha = 1.0f - pass;
    *cls = c;
    return true;
  }
  void draw_now(int l, const SegmentClass& cls, float alpha, float at) {
    BoundedLanes& s = *s_;
    Rgba acc{s.r[l], s.g[l], s.b[l], s.a[l]};
    composite_over(&acc, shade(ctx_, cls, surface_gradient(l, at), view(l)), alpha);
    s.r[l] = acc.r, s.g[l] = acc.g, s.b[l] = acc.b, s.a[l] = acc.a;
  }

  void load(int l, int i) {
    BoundedLanes& s = *s_;
    s.ray[l] = i;
    take_ray_path(batch_, i, l, s_);
    s.inverse[l] = RayInverse(ray(l));
    s.bound_ray[l] = BoundRay({s.dx[l] * vox_, s.dy[l] * vox_, s.dz[l] * vox_});
    s.change[l] = ChangeBound(bounds_, s.bound_ray[l]);
    s.done[l] = s.opaque[l] = 0;
    s.cell_end[l] = -INFINITY;
    s.tau[l] = s.r[l] = s.g[l] = s.b[l] = s.a[l] = 0.0f;
    s.transmittance[l] = 1.0f;
    s.depth[l] = INFINITY;
    // A ray that starts in a run of empty cells is first sampled where the run ends.
    s.t[l] = skip_empty(l, min_of(batch_.t0[i] + batch_.offset[i] * ctx_.das_d1_mm, s.t1[l]));
    if (s.t[l] < s.t1[l]) {
      s.v[l] = value(l, s.t[l]);
      ++out_->samples;
    }
  }
  void finish(int l) { hand_back_ray(l, s_, out_); }
  void idle(int l) {
    BoundedLanes& s = *s_;
    s.ray[l] = -1;
    s.done[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t[l] = s.t1[l] = s.v[l] = s.tn[l] = 0.0f;
  }

  const RayContext& ctx_;
  const FixedScene& sc_;
  GridView<T> grid_;
  const RayBatch& batch_;
  BatchOut* out_;
  BoundedLanes* s_;
  const DasBoundGrid& bounds_;
  const SigmaRange& sigma_;
  const PreintegrationTable* pre_;
  float vox_, d1_, d2_;
  int next_ = 0;
};

template <class T>
void MarchDasBoundedT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const float iso = sc.ctx->isovalue;
  BoundedLanes s;
  DrawLanes d;
  BoundedControl<T> control(sc, batch, out, &s);
  for (int l = 0; l < W; ++l) {
    s.ray[l] = -1;
    s.done[l] = 0;
    s.t[l] = s.t1[l] = 0.0f;
  }
  for (int i = 0; i < batch.count; ++i) {
    out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;
    out->depth_mm[i] = INFINITY;
  }
  const Grid grid(sc);
  const Shader shader(*sc.ctx);
  alignas(64) float vn_l[kMaxLanes];
  // The pre-integrated class of every lane's piece [t, tn], for the lanes that do not cross.
  alignas(64) float seg_r[kMaxLanes], seg_g[kMaxLanes], seg_b[kMaxLanes], seg_a[kMaxLanes];
  const PreintegrationTable* pre = sc.first_hit ? nullptr : sc.ctx->preintegration;

  for (;;) {
    // Scalar control: every lane's step rule, and the lanes that finish or start.
    for (int l = 0; l < W; ++l) control.settle(l);
    const MF busy = hn::RebindMask(df, hn::Not(hn::Lt(hn::Load(di, s.ray), hn::Zero(di))));
    if (hn::AllFalse(df, busy)) break;
    const std::size_t busy_count = hn::CountTrue(df, busy);
    out->samples += static_cast<std::int64_t>(busy_count);
    out->lane_steps += W;
    out->busy_lane_steps += static_cast<std::int64_t>(busy_count);

    // The next sample's value, for every lane at once.
    const VF ox = hn::Load(df, s.ox), oy = hn::Load(df, s.oy), oz = hn::Load(df, s.oz);
    const VF dx = hn::Load(df, s.dx), dy = hn::Load(df, s.dy), dz = hn::Load(df, s.dz);
    const VF tn = hn::Load(df, s.tn);
    hn::Store(grid.value<T>(grid.locate(hn::Add(ox, hn::Mul(dx, tn)), hn::Add(oy, hn::Mul(dy, tn)),
                                        hn::Add(oz, hn::Mul(dz, tn)))),
              df, vn_l);

    if (pre) {
      const SegmentLanes seg = segment_lanes(*pre, hn::Load(df, s.v), hn::Load(df, vn_l));
      hn::Store(seg.r, df, seg_r), hn::Store(seg.g, df, seg_g), hn::Store(seg.b, df, seg_b);
      hn::Store(seg.a, df, seg_a);
    }

    // Each lane's piece: a crossing is refined and drawn in scalar code, a plain piece is
    // counted there and drawn below.
    bool any_draw = false;
    for (int l = 0; l < W; ++l) {
      d.draw[l] = 0;
      if (s.ray[l] < 0) continue;
      if ((s.v[l] < iso) != (vn_l[l] < iso)) {
        control.cross(l, s.tn[l], vn_l[l]);
      } else if (!sc.first_hit) {
        if (pre) {
          const SegmentClass known{seg_r[l], seg_g[l], seg_b[l], seg_a[l]};
          control.plain(l, s.tn[l], vn_l[l], &known, &d);
        } else {
          control.plain(l, s.tn[l], vn_l[l], nullptr, &d);
        }
        any_draw |= d.draw[l] != 0;
      }
      s.t[l] = s.tn[l];
      s.v[l] = vn_l[l];
    }
    if (!any_draw) continue;
    draw_pieces(grid, shader, sc.shaded, d, ox, oy, oz, dx, dy, dz, &s);
  }
}

void MarchDasBounded(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.voxel_bytes == 1) MarchDasBoundedT<std::uint8_t>(scene, batch, out);
  else if (scene.is_signed) MarchDasBoundedT<std::int16_t>(scene, batch, out);
  else MarchDasBoundedT<std::uint16_t>(scene, batch, out);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(MarchDasBounded);

void march_das_bounded(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(MarchDasBounded)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
