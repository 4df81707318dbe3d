// DAS's crossings in lanes (march_das_packet.cpp): a composite lane whose step brackets the
// isovalue cannot drop its ray, since the two pieces the crossing splits the step into are
// composited before the rest of the ray. But the step sequence after the crossing does not
// depend on where the crossing lies (only the colour and the optical depth do), so the lane
// suspends its ray, already advanced past the step, into a slot, and takes another ray. Once W
// rays wait, their crossings are refined together (bisect_lanes) and their two pieces drawn in
// lanes, in march_das's order; a ray the pieces make opaque (or that has reached its exit)
// finishes there, the others are resumed by the next free lanes. Compiled once per Highway
// target, like packet_ops-inl.h.
#if defined(DASRAY_DAS_CROSSINGS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_DAS_CROSSINGS_INL_H_
#undef DASRAY_DAS_CROSSINGS_INL_H_
#else
#define DASRAY_DAS_CROSSINGS_INL_H_
#endif

#include <cmath>

#include <hwy/highway.h>

#include "render/packet/das_alpha-inl.h"
#include "render/packet/hit_queue-inl.h"
#include "render/packet/packet_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

struct DasLanes {
  alignas(64) int ray[kMaxLanes], done[kMaxLanes], opaque[kMaxLanes];
  alignas(64) int parked[kMaxLanes];  // no ray and none left in the tile: never settled again
  alignas(64) int fresh[kMaxLanes];   // a new ray: its next step samples its first position
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t1[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float t[kMaxLanes], v[kMaxLanes], gx[kMaxLanes], gy[kMaxLanes], gz[kMaxLanes];
  alignas(64) float cell_end[kMaxLanes], jump[kMaxLanes];  // jump: a step floor to an empty cell's exit
  alignas(64) float tau[kMaxLanes], r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes], depth[kMaxLanes];
  alignas(64) float ix[kMaxLanes], iy[kMaxLanes], iz[kMaxLanes];  // RayInverse, for the cell walk
};

// One DAS ray's marching state from index i of `from` to index j of `to`: a lane (DasLanes) or
// a suspended ray (DasSlots), whose fields share their names. done and opaque are not copied:
// a ray is suspended only while it is neither.
template <class From, class To>
void copy_das_ray(const From& from, int i, To* to, int j) {
  to->ox[j] = from.ox[i], to->oy[j] = from.oy[i], to->oz[j] = from.oz[i];
  to->dx[j] = from.dx[i], to->dy[j] = from.dy[i], to->dz[j] = from.dz[i];
  to->t1[j] = from.t1[i], to->vx[j] = from.vx[i], to->vy[j] = from.vy[i], to->vz[j] = from.vz[i];
  to->t[j] = from.t[i], to->v[j] = from.v[i], to->gx[j] = from.gx[i], to->gy[j] = from.gy[i], to->gz[j] = from.gz[i];
  to->cell_end[j] = from.cell_end[i], to->jump[j] = from.jump[i];
  to->tau[j] = from.tau[i], to->r[j] = from.r[i], to->g[j] = from.g[i], to->b[j] = from.b[i], to->a[j] = from.a[i];
  to->depth[j] = from.depth[i];
  to->ix[j] = from.ix[i], to->iy[j] = from.iy[i], to->iz[j] = from.iz[i];
}

// The tile's suspended rays, each in the slot of its ray index (a ray waits at most once at a
// time): its state after the crossing's step (t, v: the step's far end), the step's near end
// (ta, va), and two stacks of ray indices: `pending` (the crossing not yet refined) and `ready`
// (refined, waiting for a lane).
struct DasSlots {
  alignas(64) float ox[kMaxRays], oy[kMaxRays], oz[kMaxRays], dx[kMaxRays], dy[kMaxRays], dz[kMaxRays];
  alignas(64) float t1[kMaxRays], vx[kMaxRays], vy[kMaxRays], vz[kMaxRays];
  alignas(64) float t[kMaxRays], v[kMaxRays], gx[kMaxRays], gy[kMaxRays], gz[kMaxRays];
  alignas(64) float cell_end[kMaxRays], jump[kMaxRays];
  alignas(64) float tau[kMaxRays], r[kMaxRays], g[kMaxRays], b[kMaxRays], a[kMaxRays], depth[kMaxRays];
  alignas(64) float ix[kMaxRays], iy[kMaxRays], iz[kMaxRays];
  alignas(64) float ta[kMaxRays], va[kMaxRays];
  alignas(64) int pending[kMaxRays + kMaxLanes];
  int ready[kMaxRays];
  int pending_count = 0, ready_count = 0;

  // Lane l's ray, advanced past a step from (t_a, v_a) that brackets the isovalue, waits here;
  // the lane is free.
  void suspend(DasLanes* s, int l, float t_a, float v_a) {
    const int i = s->ray[l];
    copy_das_ray(*s, l, this, i);
    ta[i] = t_a, va[i] = v_a;
    pending[pending_count++] = i;
    s->ray[l] = -1;
  }
  // Lane l takes the last ready ray on.
  void resume(DasLanes* s, int l) {
    const int i = ready[--ready_count];
    copy_das_ray(*this, i, s, l);
    s->ray[l] = i;
    s->done[l] = s->opaque[l] = s->fresh[l] = 0;
  }
};

// Refines the last n (<= W) pending crossings and draws their pieces: march_das's
// add_piece(t, c - t, index(v)), then, unless that made the ray opaque,
// add_piece(c, tn - c, index(vn)); each piece's optical depth, termination, classification,
// Blinn-Phong from the gradient table (when `shaded`), length-corrected opacity (std::exp's
// bits, das_alpha-inl.h) and "over", as the march's plain pieces do them.
template <class T>
void refine_das_crossings(const FixedScene& sc, const Grid& grid, const Shader& shader, int n, DasSlots* slots,
                          BatchOut* out) {
  const DF df;
  const DI di;
  const RayContext& ctx = *sc.ctx;
  const TfTable& table = *ctx.table;
  const auto* entries = reinterpret_cast<const float*>(table.entries.data());
  DasSlots& z = *slots;
  int* ids = z.pending + (z.pending_count - n);
  for (int l = n; l < static_cast<int>(hn::Lanes(df)); ++l) ids[l] = ids[0];  // padding: a copy of lane 0
  const VI id = hn::LoadU(di, ids);
  auto gather = [&](const float* field) { return hn::GatherIndex(df, field, id); };
  const VF o[3] = {gather(z.ox), gather(z.oy), gather(z.oz)};
  const VF d[3] = {gather(z.dx), gather(z.dy), gather(z.dz)};
  const VF view[3] = {gather(z.vx), gather(z.vy), gather(z.vz)};
  const VF ta = gather(z.ta), va = gather(z.va), tb = gather(z.t), vb = gather(z.v);
  const VF zero = hn::Zero(df), iso = hn::Set(df, ctx.isovalue), term = hn::Set(df, ctx.termination_depth_mm);
  VI it;
  const VF c = bisect_lanes<T>(grid, o, d, iso, ta, hn::Sub(va, iso), tb, hn::Sub(vb, iso), ctx.das_epsilon_mm,
                               ctx.das_max_iterations, &it);
  alignas(64) float r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes], tau_l[kMaxLanes];
  alignas(64) std::int32_t done_l[kMaxLanes], it_l[kMaxLanes];
  hn::Store(gather(z.r), df, r);
  hn::Store(gather(z.g), df, g);
  hn::Store(gather(z.b), df, b);
  hn::Store(gather(z.a), df, a);
  VF tau = gather(z.tau);
  MF done = hn::FirstN(df, 0);
  const PieceAlpha piece_alpha(ctx);
  // One piece [t_piece, t_piece + len) of value `value`, for the lanes not yet opaque.
  auto piece = [&](VF t_piece, VF len, VF value) {
    const MF live = hn::Not(done);
    const VI entry4 = hn::ShiftLeft<2>(table_index(table, value));
    const VF sigma = entry_sigma(entries, entry4);
    tau = hn::IfThenElse(live, hn::Add(tau, hn::Mul(sigma, len)), tau);
    done = hn::Or(done, hn::And(live, hn::Ge(tau, term)));
    const MF draw = hn::And(live, hn::And(hn::Gt(sigma, zero), hn::Gt(len, zero)));
    if (hn::AllFalse(df, draw)) return;
    const VF alpha = piece_alpha(draw, sigma, len);
    VF cr, cg, cb;
    entry_color(entries, entry4, &cr, &cg, &cb);
    if (sc.shaded) {
      const Cell at = grid.locate(hn::Add(o[0], hn::Mul(d[0], t_piece)), hn::Add(o[1], hn::Mul(d[1], t_piece)),
                                  hn::Add(o[2], hn::Mul(d[2], t_piece)));
      shader.shade(grid.gradient(at), view[0], view[1], view[2], &cr, &cg, &cb);
    }
    composite(draw, alpha, cr, cg, cb, r, g, b, a);
  };
  piece(ta, hn::Sub(c, ta), va);
  piece(c, hn::Sub(tb, c), vb);
  hn::Store(tau, df, tau_l);
  hn::Store(hn::VecFromMask(di, hn::RebindMask(di, done)), di, done_l);
  hn::Store(it, di, it_l);
  for (int l = 0; l < n; ++l) {
    const int i = ids[l];
    out->bisection_iterations += it_l[l];
    if (done_l[l] || !(z.t[i] < z.t1[i])) {  // finished: hand_back_ray
      out->r[i] = r[l], out->g[i] = g[l], out->b[i] = b[l], out->a[i] = a[l];
      out->depth_mm[i] = z.depth[i];
      if (done_l[l]) ++out->terminated_early;  // opaque: a piece's optical depth ended it
      continue;
    }
    z.tau[i] = tau_l[l], z.r[i] = r[l], z.g[i] = g[l], z.b[i] = b[l], z.a[i] = a[l];
    z.ready[z.ready_count++] = i;
  }
  z.pending_count -= n;
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_DAS_CROSSINGS_INL_H_
