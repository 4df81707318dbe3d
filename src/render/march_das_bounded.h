#pragma once
// Ray-casting DAS with the bounded step rule (--das-rule bounded, das_bounded_rule.h): the
// step is the longest one the block bound certifies, clamped to [D1, D2]; a sign change of
// g - T is still refined by Algorithm 1 and splits the piece there, as in march_das.
//
// Empty cells cost no sample: a run of cells that are transparent and exclude T is jumped in
// one go, and the one sample is taken where the run ends (where the next step starts), not
// at every cell's exit; a ray that starts in such a run is not sampled before it.
//
// With --preintegrate a piece [ta, tb] is classified from its two end values
// (PreintegrationTable) and shaded at its midpoint, the far piece of a crossing at the
// crossing; without it, a piece is classified by its start value as in march_das.
#include <cmath>

#include "das_bounded_rule.h"
#include "dasray/das.h"
#include "dasray/das_bounds.h"
#include "dasray/preintegration.h"
#include "march.h"

namespace dasray {

template <class Field>
PixelOut march_das_bounded(const Field& field, const RayContext& ctx, const IndexRay& ray, const ShadingRay& view,
                           float t0, float t1, float offset, bool first_hit_only, RayCounters* counters) {
  struct Piece {
    Vec3f point;
    float alpha;
    SegmentClass cls;
  };
  PixelOut out;
  const TfTable& table = *ctx.table;
  const PreintegrationTable* pre = ctx.preintegration;
  const DasBoundGrid& bounds = *ctx.das_bounds;
  const float T = ctx.isovalue, vox = ctx.voxel_mm;
  const float d1 = ctx.das_d1_mm / vox;
  const float d2 = min_of(ctx.das_d2_mm / vox, DasBoundGrid::kReach);
  // The index-space displacement per voxel of path: turns the block bounds into value per
  // voxel of path along this ray.
  const BoundRay bound_ray({ray.direction.x * vox, ray.direction.y * vox, ray.direction.z * vox});
  ChangeBound change(bounds, bound_ray);  // the block walk, carried from step to step
  const auto f = [&](float t) { return field.value(ray.at(t)) - T; };
  const RayInverse inverse(ray);
  float cell_end = -INFINITY;
  // The end of the run of skippable cells holding t (t itself when its cell is occupied).
  auto skip_empty = [&](float t) {
    if (!ctx.skipper || t < cell_end) return t;
    while (t < t1) {
      const CellVisit cell = visit_cell(ctx.skipper, ray, inverse, t);
      if (!cell.empty) {
        cell_end = cell.t_exit;
        return t;
      }
      // Rounding can put the exit a hair behind t: a thousandth of a voxel keeps the walk going.
      t = cell.t_exit > t ? cell.t_exit : t + 1e-3f * vox;
    }
    return t1;
  };
  float t = skip_empty(min_of(t0 + offset * ctx.das_d1_mm, t1));
  if (!(t < t1)) return out;
  float v = field.value(ray.at(t));
  std::int64_t samples = 1;
  float tau = 0, transmittance = 1;
  Piece pieces[kChunk + 1];
  bool done = false, opaque = false;
  while (!done && t < t1) {
    const std::uint64_t c0 = stage_ticks();
    int m = 0;
    // The piece [ta, tb] whose value runs from va to vb, shaded at `at`.
    auto add_piece = [&](float ta, float tb, float va, float vb, float at) {
      const SegmentClass c = pre ? pre->segment(va, vb) : table.entries[table.index(va)];
      if (!(c.a > 0.0f) || !(tb > ta)) return;
      // One exp a piece: its opacity and the transmittance behind it.
      const float pass = std::exp(-c.a * (tb - ta) / vox);
      pieces[m++] = {ray.at(at), 1.0f - pass, c};
      tau += c.a * (tb - ta);
      transmittance *= pass;
      if (tau >= ctx.termination_depth_mm) opaque = done = true;
    };
    while (m < kChunk && t < t1 && !done) {
      const float run_end = skip_empty(t);
      change.advance(ray.at(t), t / vox);
      const BoundedStepInput in{v, T, &change, transmittance, d1, d2, ctx.das_tolerance, !first_hit_only};
      const float step = bounded_das_step(in, *ctx.sigma_range) * vox;
      // Past an empty run the bound of its start no longer speaks for the chord, so the step
      // stops at the run's end unless the bounded step alone reaches further.
      const float tn = min_of(run_end > t + step ? run_end : t + step, t1);
      const float vn = field.value(ray.at(tn));
      ++samples;
      if ((v < T) != (vn < T)) {
        const Crossing c = bisect_crossing(f, t, v - T, tn, vn - T, ctx.das_epsilon_mm, ctx.das_max_iterations);
        counters->bisection_iterations += c.iterations;
        if (first_hit_only) {
          out.depth_mm = c.t;
          done = true;
          break;
        }
        add_piece(t, c.t, v, T, pre ? 0.5f * (t + c.t) : t);
        if (!done) add_piece(c.t, tn, pre ? T : vn, vn, c.t);  // unpre-integrated: by the far value, as march_das
      } else if (!first_hit_only) {
        add_piece(t, tn, v, vn, pre ? 0.5f * (t + tn) : t);
      }
      t = tn;
      v = vn;
    }
    const std::uint64_t c1 = stage_ticks();
    for (int i = 0; i < m; ++i) {
      composite_over(&out.color, shade(ctx, pieces[i].cls, shading_gradient(field, ctx, pieces[i].point), view),
                     pieces[i].alpha);
    }
    if (first_hit_only && !std::isinf(out.depth_mm)) {
      const Rgba lit = shade(ctx, ctx.iso_color, shading_gradient(field, ctx, ray.at(out.depth_mm)), view);
      out.color = {lit.r, lit.g, lit.b, 1.0f};
      opaque = true;
    }
    counters->sampling_ticks += c1 - c0;
    counters->drawing_ticks += stage_ticks() - c1;
  }
  if (opaque) ++counters->terminated_early;
  counters->samples += samples;
  return out;
}

}  // namespace dasray
