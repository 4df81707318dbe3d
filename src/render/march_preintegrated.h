#pragma once
// Fixed-step emission-absorption with pre-integrated classification (--preintegrate):
// the samples sit where march_fixed puts them, t0 + (k + offset) dt, but each one is the end
// of a segment instead of the middle of one. The segment between two consecutive samples is
// classified by PreintegrationTable::segment from both values (the value assumed linear in
// between), and shaded at its midpoint. The stretch before the first sample and after the
// last one keeps a single value, so the ray still covers exactly [t0, t1].
//
// Empty-space skipping stays exact for the pre-integrated image: in a cell whose whole value
// range is transparent every chord between two of its samples is transparent, so of a run of
// samples in such a cell only the first (the back end of the segment entering it) and the
// last (the front end of the segment leaving it) are reconstructed; consecutive empty cells
// count as one run (chords between them are transparent too: neighbouring cells' ranges
// overlap, so their union holds no opaque value either).
#include <cmath>

#include "dasray/preintegration.h"
#include "march.h"

namespace dasray {

template <class Field>
PixelOut march_fixed_preintegrated(const Field& field, const RayContext& ctx, const IndexRay& ray,
                                   const ShadingRay& view, float t0, float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  if (n <= 0) return out;
  const PreintegrationTable& pre = *ctx.preintegration;
  const TfTable& table = *ctx.table;
  const RayInverse inverse(ray);
  const auto position = [&](std::int64_t k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    return seg_start + offset * min_of(dt, t1 - seg_start);
  };
  const std::uint64_t c0 = stage_ticks();
  float tau = 0;
  bool opaque = false;
  std::int64_t samples = 0;
  // Composites the stretch [ta, tb] classified as c, shaded at its midpoint.
  auto add = [&](float ta, float tb, const SegmentClass& c) {
    const float length = tb - ta;
    if (!(c.a > 0.0f) || !(length > 0.0f)) return;
    tau += c.a * length;
    const float alpha = 1.0f - std::exp(-c.a * length / ctx.voxel_mm);
    const float tm = 0.5f * (ta + tb);
    composite_over(&out.color, shade(ctx, c, shading_gradient(field, ctx, ray.at(tm)), view), alpha);
    if (tau >= ctx.termination_depth_mm) opaque = true;
  };
  bool have_prev = false;
  float t_prev = 0, v_prev = 0;
  std::int64_t cell_end_k = ctx.skipper ? 0 : n;
  std::int64_t k = 0;
  while (k < n && !opaque) {
    if (k >= cell_end_k) {
      const CellVisit cell = visit_cell(ctx.skipper, ray, inverse, position(k));
      const std::int64_t exit_k = first_sample_at_or_after(cell.t_exit, t0, dt, offset, n);
      cell_end_k = exit_k > k ? exit_k : k + 1;
      // A run of empty cells is one jump: the samples at the cells' own exits are not needed.
      while (cell.empty && cell_end_k < n) {
        const CellVisit next = visit_cell(ctx.skipper, ray, inverse, position(cell_end_k));
        if (!next.empty) break;
        const std::int64_t next_k = first_sample_at_or_after(next.t_exit, t0, dt, offset, n);
        cell_end_k = next_k > cell_end_k ? next_k : cell_end_k + 1;
      }
      if (cell.empty && cell_end_k - 1 > k) {
        if (have_prev) {  // close the segment that enters the cell
          const float t = position(k), v = field.value(ray.at(t));
          ++samples;
          add(t_prev, t, pre.segment(v_prev, v));
        }
        have_prev = false;  // the chords inside the cell are transparent
        k = cell_end_k - 1;
        continue;
      }
    }
    const float t = position(k);
    const float v = field.value(ray.at(t));
    ++samples;
    if (have_prev) add(t_prev, t, pre.segment(v_prev, v));
    else if (k == 0) add(t0, t, table.entries[table.index(v)]);
    have_prev = true;
    t_prev = t, v_prev = v;
    ++k;
  }
  if (!opaque && have_prev && k == n) add(t_prev, t1, table.entries[table.index(v_prev)]);
  if (opaque) ++counters->terminated_early;
  counters->samples += samples;
  counters->sampling_ticks += stage_ticks() - c0;  // one loop: both stages count as sampling
  return out;
}

}  // namespace dasray
