// DAS in lanes (packet_batch.h, march_das): one ray per lane, each with its own position,
// value, step-gradient and macrocell, so the dependent loads of one ray's step chain
// (value and gradient at the next position, which the step after needs) overlap those of
// the other W - 1 lanes instead of stalling alone. Written in march_das's operation order
// and compiled with contraction off, so it gives march_das's image bit for bit.
//
// Per step, in SIMD: the macrocell walk (cell_walk-inl.h), eq. 8's derivative, eq. 9's clamp,
// the material cap (from the table's absorbing runs, no gather), the next position, its value
// (four pair gathers) and nearest gradient, and the piece up to it (classification, optical
// depth, Blinn-Phong from the gradient table, the length-corrected opacity with std::exp's
// bits (das_alpha-inl.h), "over"). Per lane in scalar code, only for the lanes a mask names:
// entering, finishing, resuming and taking the next ray. A step that brackets a crossing
// hands its ray on (das-iso: hit_queue-inl.h; composite: suspended, das_crossings-inl.h), and
// the crossings are refined (Algorithm 1) and drawn W at a time in lanes too.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "das_alpha.h"
#include "packet_batch.h"
#include "../empty_space.h"
#include "../march.h"
#include "dasray/das.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_das_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"
#include "render/packet/cell_walk-inl.h"
#include "render/packet/das_crossings-inl.h"
#include "render/packet/hit_queue-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

class DasControl {
 public:
  // `next` is the tile's next ray, `slots` its suspended composite rays, `hits` its das-iso
  // hits: all three shared by the packets that march the tile together.
  DasControl(const FixedScene& sc, const RayBatch& batch, BatchOut* out, DasLanes* s, int* next, DasSlots* slots,
             HitQueue* hits)
      : ctx_(*sc.ctx), sc_(sc), batch_(batch), out_(out), s_(s), next_(next), slots_(slots), hits_(hits) {}

  IndexRay ray(int l) const { return lane_ray(*s_, l); }

  // Brings lane l to a step it must take (finishing rays, resuming refined ones and taking the
  // tile's next ones); march_das's macrocell walk before the step is the caller's, in lanes.
  void settle(int l) {
    DasLanes& s = *s_;
    for (;;) {
      if (s.ray[l] < 0) {
        if (slots_->ready_count > 0) {
          slots_->resume(s_, l);
          continue;
        }
        if (*next_ >= batch_.count) return idle(l);
        load(l, (*next_)++);
        continue;
      }
      if (s.done[l] || !(s.t[l] < s.t1[l])) {
        finish(l);
        continue;
      }
      return;
    }
  }

  // A step from (t, v) to the lane's (t, v) now that brackets the isovalue: das-iso's first hit
  // waits in `hits`, a composite ray in `slots` (das_crossings-inl.h); the lane is free.
  void cross(int l, float t, float v) {
    if (sc_.first_hit) hits_->push(s_, l, t, v - ctx_.isovalue, s_->t[l], s_->v[l] - ctx_.isovalue);
    else slots_->suspend(s_, l, t, v);
  }

 private:
  void load(int l, int i) {
    DasLanes& s = *s_;
    s.ray[l] = i;
    take_ray_path(batch_, i, l, s_);
    const RayInverse inverse(ray(l));
    s.ix[l] = inverse.inv.x, s.iy[l] = inverse.inv.y, s.iz[l] = inverse.inv.z;
    s.t[l] = min_of(batch_.t0[i] + batch_.offset[i] * ctx_.das_d1_mm, s.t1[l]);
    s.v[l] = s.gx[l] = s.gy[l] = s.gz[l] = 0.0f;
    s.fresh[l] = -1;  // the first sample, at t, is the lane's next vector step
    ++out_->samples;
    s.done[l] = s.opaque[l] = 0;
    s.cell_end[l] = -INFINITY;
    s.jump[l] = -INFINITY;
    s.tau[l] = s.r[l] = s.g[l] = s.b[l] = s.a[l] = 0.0f;
    s.depth[l] = INFINITY;
  }
  void finish(int l) { hand_back_ray(l, s_, out_); }
  void idle(int l) {
    DasLanes& s = *s_;
    s.ray[l] = -1;
    s.done[l] = 0;
    s.parked[l] = -1;
    s.fresh[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t[l] = s.t1[l] = s.v[l] = s.gx[l] = s.gy[l] = s.gz[l] = 0.0f;
    s.ix[l] = s.iy[l] = s.iz[l] = 0.0f;
    s.jump[l] = -INFINITY;
  }

  const RayContext& ctx_;
  const FixedScene& sc_;
  const RayBatch& batch_;
  BatchOut* out_;
  DasLanes* s_;
  int* next_;
  DasSlots* slots_;
  HitQueue* hits_;
};

// das_step() (eq. 8-9) for a vector, its rules applied from the weakest to the strongest.
HWY_INLINE VF das_step_lanes(VF T, VF v, VF derivative, VF d1, VF d2) {
  const DF df;
  const VF x = hn::Div(hn::Sub(T, v), derivative);
  VF r = hn::IfThenElse(hn::Le(x, d1), d1, x);
  r = hn::IfThenElse(hn::Or(hn::Lt(x, hn::Zero(df)), hn::Ge(x, d2)), d2, r);
  r = hn::IfThenElse(hn::IsNaN(x), d1, r);
  const MF flat = hn::Le(hn::Abs(derivative), hn::Set(df, kFlatDerivative));
  r = hn::IfThenElse(flat, hn::IfThenElse(hn::Eq(v, T), d1, d2), r);
  return hn::IfThenElse(hn::Or(hn::IsNaN(T), hn::Or(hn::IsNaN(v), hn::IsNaN(derivative))), d1, r);
}

// One step of every busy lane of a packet (after its scalar control); false once the packet
// has no ray left.
template <class T>
class DasStepper {
 public:
  DasStepper(const FixedScene& sc, BatchOut* out)
      : sc_(sc), ctx_(*sc.ctx), out_(out), walk_(ctx_.skipper), grid_(sc), shader_(ctx_), alpha_(ctx_) {
    const DF df;
    entries_ = reinterpret_cast<const float*>(ctx_.table->entries.data());
    iso_ = hn::Set(df, ctx_.isovalue);
    voxel_ = hn::Set(df, ctx_.voxel_mm);
    d1_ = hn::Set(df, ctx_.das_d1_mm / ctx_.voxel_mm);
    d2_ = hn::Set(df, ctx_.das_d2_mm / ctx_.voxel_mm);
    material_ = hn::Set(df, ctx_.das_material_mm);
    term_ = hn::Set(df, ctx_.termination_depth_mm);
    runs_ = sc.absorbing_runs;
    const DI di;
    for (int k = 0; k < std::max(runs_, 0); ++k) {
      run_lo_[k] = hn::Set(di, sc.absorbing_lo[k]);
      run_hi_[k] = hn::Set(di, sc.absorbing_hi[k]);
    }
  }

  HWY_INLINE bool step(DasLanes& s, DasControl& control) const {
    const DF df;
    const DI di;
    const int W = static_cast<int>(hn::Lanes(df));
    const TfTable& table = *ctx_.table;
    const VF zero = hn::Zero(df), iso = iso_, voxel = voxel_;
    // Scalar control for the lanes that finish or start, then march_das's macrocell walk in
    // lanes for those at a macrocell's exit (a new ray's first cell included): an empty cell
    // sets the step floor `jump` to its exit, an occupied one becomes the lane's cell.
    {
      const MF unparked = hn::RebindMask(df, hn::Eq(hn::Load(di, s.parked), hn::Zero(di)));
      const VF t = hn::Load(df, s.t);
      const MF ended = hn::And(unparked, hn::Or(hn::RebindMask(df, hn::Lt(hn::Load(di, s.ray), hn::Zero(di))),
                                                hn::Or(hn::RebindMask(df, hn::Ne(hn::Load(di, s.done), hn::Zero(di))),
                                                       hn::Not(hn::Lt(t, hn::Load(df, s.t1))))));
      if (!hn::AllFalse(df, ended)) for_each_lane(df, ended, [&](int l) { control.settle(l); });
      if (ctx_.skipper) walk_cells(s, hn::Or(ended, hn::Ge(t, hn::Load(df, s.cell_end))));
    }
    const MF busy = hn::RebindMask(df, hn::Not(hn::Lt(hn::Load(di, s.ray), hn::Zero(di))));
    if (hn::AllFalse(df, busy)) return false;
    // A fresh lane (a new ray) samples its first position, t itself: its value and step
    // gradient come with the other lanes' next samples instead of scalar ones at the refill.
    const MF fresh = hn::RebindMask(df, hn::Ne(hn::Load(di, s.fresh), hn::Zero(di)));
    hn::Store(hn::Zero(di), di, s.fresh);
    const std::size_t busy_count = hn::CountTrue(df, busy);
    out_->samples += static_cast<std::int64_t>(busy_count - hn::CountTrue(df, fresh));  // load() counts the first
    out_->lane_steps += W;
    out_->busy_lane_steps += static_cast<std::int64_t>(busy_count);

    const VF t = hn::Load(df, s.t), v = hn::Load(df, s.v);
    const VF ox = hn::Load(df, s.ox), oy = hn::Load(df, s.oy), oz = hn::Load(df, s.oz);
    const VF dx = hn::Load(df, s.dx), dy = hn::Load(df, s.dy), dz = hn::Load(df, s.dz);
    // Eq. 8's derivative along the ray (per voxel length), eq. 9's step, the material cap,
    // safe DAS's jump to an empty cell's exit.
    const VF derivative = hn::Add(hn::Add(hn::Mul(hn::Load(df, s.gx), hn::Mul(dx, voxel)),
                                          hn::Mul(hn::Load(df, s.gy), hn::Mul(dy, voxel))),
                                  hn::Mul(hn::Load(df, s.gz), hn::Mul(dz, voxel)));
    VF step = hn::Mul(das_step_lanes(iso, v, derivative, d1_, d2_), voxel);
    // The material cap needs only whether the entry absorbs: with the table's absorbing runs
    // that is a few compares, and sigma itself (a gather) is read off the step chain, for
    // composite pieces, and only when some lane absorbs.
    const VI entry = table_index(table, v);
    const VI entry4 = hn::ShiftLeft<2>(entry);
    VF sigma = zero;
    MF absorbs;
    if (runs_ < 0) {
      sigma = entry_sigma(entries_, entry4);
      absorbs = hn::Gt(sigma, zero);
    } else {
      absorbs = absorbing(entry);
      if (!sc_.first_hit && !hn::AllFalse(df, absorbs)) sigma = entry_sigma(entries_, entry4);
    }
    step = hn::IfThenElse(absorbs, hn::Min(step, material_), step);
    const VF jump = hn::Load(df, s.jump);
    step = hn::IfThenElse(hn::Gt(jump, step), jump, step);
    // The next sample: its value and the gradient of the step after, fetched together.
    const VF tn = hn::IfThenElse(fresh, t, hn::Min(hn::Add(t, step), hn::Load(df, s.t1)));
    const VF pnx = hn::Add(ox, hn::Mul(dx, tn)), pny = hn::Add(oy, hn::Mul(dy, tn)), pnz = hn::Add(oz, hn::Mul(dz, tn));
    const Cell cell_n = grid_.locate(pnx, pny, pnz);
    const VF vn = grid_.template value<T>(cell_n);
    const Gradient gn = grid_.nearest_gradient(pnx, pny, pnz);
    const MF crossing = hn::AndNot(fresh, hn::And(busy, hn::Xor(hn::Lt(v, iso), hn::Lt(vn, iso))));
    if (sc_.shaded) grid_.prefetch_gradient(cell_n);  // the next step shades at pn

    if (!sc_.first_hit) {
      // The piece [t, tn) of the lanes that do not cross: one classification, shaded at t.
      const MF plain = hn::AndNot(hn::Or(crossing, fresh), busy);
      const VF len = hn::Sub(tn, t);
      const VF tau_old = hn::Load(df, s.tau);
      const VF tau = hn::Add(tau_old, hn::Mul(sigma, len));
      hn::Store(hn::IfThenElse(plain, tau, tau_old), df, s.tau);
      const MF opaque = hn::And(plain, hn::Ge(tau, term_));
      const VI opaque_i = hn::VecFromMask(di, hn::RebindMask(di, opaque));
      hn::Store(hn::Or(hn::Load(di, s.done), opaque_i), di, s.done);
      hn::Store(hn::Or(hn::Load(di, s.opaque), opaque_i), di, s.opaque);
      const MF draw = hn::And(plain, hn::And(hn::Gt(sigma, zero), hn::Gt(len, zero)));
      if (!hn::AllFalse(df, draw)) {
        const VF alpha = alpha_(draw, sigma, len);
        VF cr, cg, cb;
        entry_color(entries_, entry4, &cr, &cg, &cb);
        if (sc_.shaded) {
          const VF px = hn::Add(ox, hn::Mul(dx, t)), py = hn::Add(oy, hn::Mul(dy, t)), pz = hn::Add(oz, hn::Mul(dz, t));
          shader_.shade(grid_.gradient(grid_.locate(px, py, pz)), hn::Load(df, s.vx), hn::Load(df, s.vy),
                        hn::Load(df, s.vz), &cr, &cg, &cb);
        }
        composite(draw, alpha, cr, cg, cb, s.r, s.g, s.b, s.a);
      }
    }
    // Advance every busy lane, then hand the crossing ones' rays on to be refined in lanes.
    hn::Store(hn::IfThenElse(busy, tn, t), df, s.t);
    hn::Store(hn::IfThenElse(busy, vn, v), df, s.v);
    hn::Store(hn::IfThenElse(busy, gn.x, hn::Load(df, s.gx)), df, s.gx);
    hn::Store(hn::IfThenElse(busy, gn.y, hn::Load(df, s.gy)), df, s.gy);
    hn::Store(hn::IfThenElse(busy, gn.z, hn::Load(df, s.gz)), df, s.gz);
    if (!hn::AllFalse(df, crossing)) {
      alignas(64) float t_l[kMaxLanes], v_l[kMaxLanes];
      hn::Store(t, df, t_l);
      hn::Store(v, df, v_l);
      for_each_lane(df, crossing, [&](int l) { control.cross(l, t_l[l], v_l[l]); });
    }
    return true;
  }

  // The last n (<= W) of the suspended rays' crossings, refined and drawn (das_crossings-inl.h).
  void refine_crossings(DasSlots* slots, int n) const { refine_das_crossings<T>(sc_, grid_, shader_, n, slots, out_); }
  // das-iso's queued first hits (hit_queue-inl.h).
  void refine_first_hits(HitQueue* hits) const {
    refine_hits<T>(sc_, grid_, sc_.shaded, ctx_.das_epsilon_mm, ctx_.das_max_iterations, hits, out_);
  }

 private:
  // Whether each lane's table entry has sigma > 0, from the table's absorbing runs; a lane
  // whose entry lies outside them reads sigma 0 (find_absorbing_runs).
  HWY_INLINE MF absorbing(VI entry) const {
    const DF df;
    MF in = hn::RebindMask(df, hn::Lt(entry, hn::Zero(DI())));  // none: entries are >= 0
    for (int k = 0; k < runs_; ++k)
      in = hn::Or(in, hn::RebindMask(df, hn::AndNot(hn::Lt(entry, run_lo_[k]), hn::Not(hn::Gt(entry, run_hi_[k])))));
    return in;
  }

  // The lanes of `at` that have a ray: a fresh step floor, and a cell visit where t has
  // reached the cell's exit.
  HWY_INLINE void walk_cells(DasLanes& s, MF at) const {
    const DF df;
    const DI di;
    const MF live = hn::And(at, hn::RebindMask(df, hn::Not(hn::Lt(hn::Load(di, s.ray), hn::Zero(di)))));
    if (hn::AllFalse(df, live)) return;
    const VF t = hn::Load(df, s.t), cell_end = hn::Load(df, s.cell_end);
    VF jump = hn::IfThenElse(live, hn::Set(df, -INFINITY), hn::Load(df, s.jump));
    const MF visit = hn::And(live, hn::Ge(t, cell_end));
    if (!hn::AllFalse(df, visit)) {
      const VF o[3] = {hn::Load(df, s.ox), hn::Load(df, s.oy), hn::Load(df, s.oz)};
      const VF d[3] = {hn::Load(df, s.dx), hn::Load(df, s.dy), hn::Load(df, s.dz)};
      const VF inv[3] = {hn::Load(df, s.ix), hn::Load(df, s.iy), hn::Load(df, s.iz)};
      const LaneCell cell = walk_.visit_cell(o, d, inv, t);
      jump = hn::IfThenElse(hn::And(visit, cell.empty), hn::Sub(cell.t_exit, t), jump);
      hn::Store(hn::IfThenElse(hn::AndNot(cell.empty, visit), cell.t_exit, cell_end), df, s.cell_end);
    }
    hn::Store(jump, df, s.jump);
  }

  const FixedScene& sc_;
  const RayContext& ctx_;
  BatchOut* out_;
  const CellWalk walk_;
  const Grid grid_;
  const Shader shader_;
  const PieceAlpha alpha_;
  const float* entries_;
  VF iso_, voxel_, d1_, d2_, material_, term_;
  int runs_;
  VI run_lo_[FixedScene::kMaxAbsorbingRuns], run_hi_[FixedScene::kMaxAbsorbingRuns];
};

// The packets that march a tile together, stepped in turn (rays go to whichever lane frees
// first; each ray's result is its own, so the image does not depend on that). Two once filled
// one packet's wait on its next sample's gathers with the other's step (round 6: +14 % samples
// per core, with the crossings and the opacity still scalar); since those went into lanes, a
// step is too long for the out-of-order window to overlap two, and one packet measures
// 0.95-1.0x the CPU time of two on every volume, with lane use 0.95 instead of 0.93
// (docs/PERFORMANCE.md, issue 12 round 8).
#ifndef DASRAY_DAS_PACKETS
#define DASRAY_DAS_PACKETS 1
#endif
constexpr int kDasPackets = DASRAY_DAS_PACKETS;

template <class T>
void MarchDasT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const int W = static_cast<int>(hn::Lanes(DF()));
  DasLanes lanes[kDasPackets];
  DasSlots slots;
  HitQueue hits;
  int next = 0;
  std::optional<DasControl> control[kDasPackets];
  for (int q = 0; q < kDasPackets; ++q) {
    control[q].emplace(sc, batch, out, &lanes[q], &next, &slots, &hits);
    for (int l = 0; l < W; ++l) {
      lanes[q].ray[l] = -1;
      lanes[q].done[l] = lanes[q].parked[l] = lanes[q].fresh[l] = 0;
      lanes[q].t[l] = lanes[q].t1[l] = 0.0f;
    }
  }
  for (int i = 0; i < batch.count; ++i) {
    out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;
    out->depth_mm[i] = INFINITY;
  }
  const DasStepper<T> stepper(sc, out);
  bool running[kDasPackets];
  for (bool& r : running) r = true;
  for (;;) {
    bool any = false;
    for (int q = 0; q < kDasPackets; ++q)
      if (running[q]) any |= running[q] = stepper.step(lanes[q], *control[q]);
    // Suspended rays' crossings W at a time, and the rest once no lane has a ray; the rays
    // they leave ready wake the parked lanes.
    const auto refine_now = [&] { return slots.pending_count >= W || (!any && slots.pending_count > 0); };
    if (!refine_now()) {
      if (any) continue;
      break;
    }
    while (refine_now()) stepper.refine_crossings(&slots, std::min(W, slots.pending_count));
    if (slots.ready_count == 0) continue;
    for (int q = 0; q < kDasPackets; ++q) {
      running[q] = true;
      for (int l = 0; l < W; ++l) lanes[q].parked[l] = 0;
    }
  }
  if (hits.count > 0) stepper.refine_first_hits(&hits);
}

std::int64_t ExpfLaneMismatches(std::uint32_t from_bits, std::uint32_t to_bits, std::uint32_t stride) {
#if DASRAY_DAS_EXPF_LANES
  if (!expf_lanes_match_libm()) return -1;
  const int W = static_cast<int>(hn::Lanes(DF()));
  float x[kMaxLanes];
  std::int64_t bad = 0;
  for (std::uint64_t b = from_bits; b <= to_bits;) {
    int n = 0;
    for (; n < W && b <= to_bits; ++n, b += stride) {
      const auto bits = static_cast<std::uint32_t>(b);
      std::memcpy(&x[n], &bits, sizeof bits);
    }
    bad += expf_lane_mismatches(x, n);
  }
  return bad;
#else
  (void)from_bits, (void)to_bits, (void)stride;
  return -1;
#endif
}

void MarchDas(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.voxel_bytes == 1) MarchDasT<std::uint8_t>(scene, batch, out);
  else if (scene.is_signed) MarchDasT<std::int16_t>(scene, batch, out);
  else MarchDasT<std::uint16_t>(scene, batch, out);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(MarchDas);
HWY_EXPORT(ExpfLaneMismatches);

std::int64_t expf_lane_mismatches(std::uint32_t from_bits, std::uint32_t to_bits, std::uint32_t stride) {
  return HWY_DYNAMIC_DISPATCH(ExpfLaneMismatches)(from_bits, to_bits, stride);
}

void find_absorbing_runs(const TfTable& table, FixedScene* scene) {
  scene->absorbing_runs = -1;
  int runs = 0;
  const int n = static_cast<int>(table.entries.size());
  for (int i = 0; i < n;) {
    const float sigma = table.entries[static_cast<std::size_t>(i)].a;
    if (!(sigma > 0.0f)) {
      if (sigma != 0.0f) return;  // NaN or negative: the march gathers sigma as before
      ++i;
      continue;
    }
    if (runs == FixedScene::kMaxAbsorbingRuns) return;
    int j = i;
    while (j + 1 < n && table.entries[static_cast<std::size_t>(j + 1)].a > 0.0f) ++j;
    scene->absorbing_lo[runs] = i;
    scene->absorbing_hi[runs] = j;
    ++runs;
    i = j + 1;
  }
  scene->absorbing_runs = runs;
}

void march_das(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(MarchDas)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
