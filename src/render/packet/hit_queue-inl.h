// Isosurface crossings refined W at a time in lanes, shared by the marches that meet them (iso,
// DAS, das-iso): a lane that brackets the isovalue hands its bracket on and takes its next
// ray, and the brackets are refined together later, so Algorithm 1's samples are full-width
// gathers like the march's instead of scalar samples of one or two lanes (docs/PERFORMANCE.md,
// issue 12, rounds 6 and 7). Compiled once per Highway target, like packet_ops-inl.h.
#if defined(DASRAY_HIT_QUEUE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_HIT_QUEUE_INL_H_
#undef DASRAY_HIT_QUEUE_INL_H_
#else
#define DASRAY_HIT_QUEUE_INL_H_
#endif

#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// bisect_crossing for W brackets (ta, fa) .. (tb, fb) at once, f = value - isovalue along the
// lanes' rays o + d t: a lane halves while tb - ta >= epsilon, at most max_iterations times,
// then the crossing is placed linearly in the last bracket, in bisect_crossing's operation
// order. *iterations gets each lane's halvings.
template <class T>
HWY_INLINE VF bisect_lanes(const Grid& grid, const VF o[3], const VF d[3], VF iso, VF ta, VF fa, VF tb, VF fb,
                           float epsilon, int max_iterations, VI* iterations) {
  const DF df;
  const DI di;
  const VF zero = hn::Zero(df), half = hn::Set(df, 0.5f), eps = hn::Set(df, epsilon);
  VI it = hn::Zero(di);
  for (int i = 0; i < max_iterations; ++i) {
    const MF halving = hn::Ge(hn::Sub(tb, ta), eps);
    if (hn::AllFalse(df, halving)) break;
    const VF tm = hn::Mul(half, hn::Add(ta, tb));
    const VF fm = hn::Sub(grid.value<T>(grid.locate(hn::Add(o[0], hn::Mul(d[0], tm)), hn::Add(o[1], hn::Mul(d[1], tm)),
                                                    hn::Add(o[2], hn::Mul(d[2], tm)))),
                          iso);
    it = hn::IfThenElse(hn::RebindMask(di, halving), hn::Add(it, hn::Set(di, 1)), it);
    const MF same = hn::Not(hn::Xor(hn::Lt(fm, zero), hn::Lt(fa, zero)));
    const MF to_a = hn::And(halving, same), to_b = hn::AndNot(same, halving);
    ta = hn::IfThenElse(to_a, tm, ta), fa = hn::IfThenElse(to_a, fm, fa);
    tb = hn::IfThenElse(to_b, tm, tb), fb = hn::IfThenElse(to_b, fm, fb);
  }
  *iterations = it;
  const VF denom = hn::Sub(fb, fa);
  const VF placed = hn::Add(ta, hn::Mul(hn::Sub(tb, ta), hn::Div(hn::Neg(fa), denom)));
  return hn::IfThenElse(hn::Ne(denom, zero), placed, hn::Mul(half, hn::Add(ta, tb)));
}

// The first-hit crossings met but not yet refined: each ray's bracket (ta, fa) .. (tb, fb), at
// most one a ray, with its path; kMaxLanes of zero padding so the last W-wide load stays inside.
struct HitQueue {
  int count = 0;
  alignas(64) int ray[kMaxRays + kMaxLanes];
  alignas(64) float ox[kMaxRays + kMaxLanes], oy[kMaxRays + kMaxLanes], oz[kMaxRays + kMaxLanes];
  alignas(64) float dx[kMaxRays + kMaxLanes], dy[kMaxRays + kMaxLanes], dz[kMaxRays + kMaxLanes];
  alignas(64) float vx[kMaxRays + kMaxLanes], vy[kMaxRays + kMaxLanes], vz[kMaxRays + kMaxLanes];
  alignas(64) float ta[kMaxRays + kMaxLanes], fa[kMaxRays + kMaxLanes], tb[kMaxRays + kMaxLanes], fb[kMaxRays + kMaxLanes];

  // Lane l of a lane-state struct (the batch's field names: ray, ox..dz, vx..vz) queues its
  // ray's bracket; the lane is then free.
  template <class Lanes>
  void push(Lanes* s, int l, float t_a, float f_a, float t_b, float f_b) {
    const int q = count++;
    ray[q] = s->ray[l];
    ox[q] = s->ox[l], oy[q] = s->oy[l], oz[q] = s->oz[l];
    dx[q] = s->dx[l], dy[q] = s->dy[l], dz[q] = s->dz[l];
    vx[q] = s->vx[l], vy[q] = s->vy[l], vz[q] = s->vz[l];
    ta[q] = t_a, fa[q] = f_a, tb[q] = t_b, fb[q] = f_b;
    s->ray[l] = -1;
  }
};

// The queued hits W at a time: Algorithm 1 (bisect_lanes), then the surface shaded as march_iso
// and march_das's first hit shade it (the iso colour, Blinn-Phong from the gradient table when
// `shaded`), opaque, its depth the crossing; empties the queue.
template <class T>
void refine_hits(const FixedScene& sc, const Grid& grid, bool shaded, float epsilon, int max_iterations, HitQueue* hits,
                 BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const RayContext& ctx = *sc.ctx;
  const Shader shader(ctx);
  HitQueue& h = *hits;
  for (int q = h.count; q < h.count + W; ++q) {  // padding lanes: a still ray at voxel 0
    h.ray[q] = -1;
    h.ox[q] = h.oy[q] = h.oz[q] = h.dx[q] = h.dy[q] = h.dz[q] = h.vx[q] = h.vy[q] = h.vz[q] = 0.0f;
    h.ta[q] = h.fa[q] = h.tb[q] = h.fb[q] = 0.0f;
  }
  const VF iso = hn::Set(df, ctx.isovalue);
  alignas(64) float t_l[kMaxLanes], r_l[kMaxLanes], g_l[kMaxLanes], b_l[kMaxLanes];
  alignas(64) std::int32_t it_l[kMaxLanes];
  for (int base = 0; base < h.count; base += W) {
    const VF o[3] = {hn::Load(df, h.ox + base), hn::Load(df, h.oy + base), hn::Load(df, h.oz + base)};
    const VF d[3] = {hn::Load(df, h.dx + base), hn::Load(df, h.dy + base), hn::Load(df, h.dz + base)};
    VI it;
    const VF t = bisect_lanes<T>(grid, o, d, iso, hn::Load(df, h.ta + base), hn::Load(df, h.fa + base),
                                 hn::Load(df, h.tb + base), hn::Load(df, h.fb + base), epsilon, max_iterations, &it);
    VF r = hn::Set(df, ctx.iso_color.r), g = hn::Set(df, ctx.iso_color.g), b = hn::Set(df, ctx.iso_color.b);
    if (shaded) {
      const Cell at = grid.locate(hn::Add(o[0], hn::Mul(d[0], t)), hn::Add(o[1], hn::Mul(d[1], t)),
                                  hn::Add(o[2], hn::Mul(d[2], t)));
      shader.shade(grid.gradient(at), hn::Load(df, h.vx + base), hn::Load(df, h.vy + base), hn::Load(df, h.vz + base),
                   &r, &g, &b);
    }
    hn::Store(t, df, t_l);
    hn::Store(r, df, r_l);
    hn::Store(g, df, g_l);
    hn::Store(b, df, b_l);
    hn::Store(it, di, it_l);
    for (int l = 0; l < W && base + l < h.count; ++l) {
      const int i = h.ray[base + l];
      out->r[i] = r_l[l], out->g[i] = g_l[l], out->b[i] = b_l[l], out->a[i] = 1.0f;
      out->depth_mm[i] = t_l[l];
      out->bisection_iterations += it_l[l];
      ++out->terminated_early;
    }
  }
  h.count = 0;
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_HIT_QUEUE_INL_H_
