#pragma once
// The brick of a sort-last render (RenderParams::brick, dasray/brick.h): a field that reads a
// brick's voxels at global index-space positions, and the per-ray loops that take exactly the
// samples of the global lattice that fall in the brick's owned box.
//
// Positions stay in the global index space, so the lattice, the jitter and every position are
// the single-process render's own floats; the field subtracts the brick's integer offset,
// which is exact for floats below 2^24, so the trilinear weights and values are the same bits.
#include <algorithm>
#include <cmath>

#include "dasray/brick.h"
#include "dasray/gradient_table.h"
#include "empty_space.h"
#include "march.h"

namespace dasray {

template <class T, Filter F>
struct BrickField {
  GridView<T> grid;                    // the stored voxels (owned box plus apron)
  Vec3f shift;                         // stored.lo: global index of the grid's voxel (0,0,0)
  Vec3f global_max;                    // global n - 1: positions clamp there, as in the whole volume
  const GradientTable* table = nullptr;  // shade from the brick's table, or central differences
  // The owned box's faces in global index space per axis; +-inf at the volume's outer faces,
  // so the union of the bricks covers every sample the single-process render takes.
  double lo[3], hi[3];

  BrickField(const Volume& volume, const BrickRegion& b, const GradientTable* shading_table)
      : grid(volume),
        shift{float(b.stored.lo[0]), float(b.stored.lo[1]), float(b.stored.lo[2])},
        global_max{float(b.global_dims.x - 1), float(b.global_dims.y - 1), float(b.global_dims.z - 1)},
        table(shading_table) {
    const std::int64_t n[3] = {b.global_dims.x, b.global_dims.y, b.global_dims.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = b.owned.lo[a] <= 0 ? -INFINITY : double(b.owned.lo[a]) - 0.5;
      hi[a] = b.owned.hi[a] >= n[a] ? INFINITY : double(b.owned.hi[a]) - 0.5;
    }
  }
  Vec3f clamped(Vec3f p) const {
    return {detail::clampf(p.x, 0.0f, global_max.x), detail::clampf(p.y, 0.0f, global_max.y),
            detail::clampf(p.z, 0.0f, global_max.z)};
  }
  Vec3f local(Vec3f p) const {
    p = clamped(p);
    return {p.x - shift.x, p.y - shift.y, p.z - shift.z};
  }
  float value(Vec3f p) const { return sample<T, F>(grid, local(p)); }
  // The shading gradient: the table's (in the brick's own index space) or, as
  // gradient_central() does on the whole grid, central differences of the field.
  Vec3f gradient(Vec3f p) const {
    if (table) return table->trilinear(local(p));
    p = clamped(p);
    return {0.5f * (value({p.x + 1, p.y, p.z}) - value({p.x - 1, p.y, p.z})),
            0.5f * (value({p.x, p.y + 1, p.z}) - value({p.x, p.y - 1, p.z})),
            0.5f * (value({p.x, p.y, p.z + 1}) - value({p.x, p.y, p.z - 1}))};
  }

  // The part [*t_lo, *t_hi) of a ray (global index space, t in mm) in the owned box. Both
  // neighbours of a face compute its crossing with the same expression, so the bricks split
  // every ray's t line into disjoint pieces. False when the ray misses the box.
  bool owned_interval(const IndexRay& ray, double* t_lo, double* t_hi) const {
    double a0 = -INFINITY, a1 = INFINITY;
    const float o[3] = {ray.origin.x, ray.origin.y, ray.origin.z}, d[3] = {ray.direction.x, ray.direction.y, ray.direction.z};
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0f) {
        if (!(o[a] >= lo[a] && o[a] < hi[a])) return false;
        continue;
      }
      const double tl = (lo[a] - double(o[a])) / double(d[a]), th = (hi[a] - double(o[a])) / double(d[a]);
      a0 = std::max(a0, d[a] > 0 ? tl : th);
      a1 = std::min(a1, d[a] > 0 ? th : tl);
    }
    *t_lo = a0;
    *t_hi = a1;
    return a1 > a0;
  }
};

// The first k in [0, n] with position(k) >= t (position non-decreasing in k).
template <class Position>
std::int64_t first_at_or_after(const Position& position, std::int64_t n, double t) {
  std::int64_t lo = 0, hi = n;
  while (lo < hi) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    if (double(position(mid)) >= t) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

// One ray of a brick: the samples of the single-process lattice (t0, t1: the ray's global
// entry and exit, after crop and clip) that lie in the owned box, with march_fixed's,
// march_mip's and march_iso's arithmetic, so each owned sample has the same value, colour and
// opacity as there.
template <class T, Filter F>
PixelOut march_brick(const BrickField<T, F>& field, const RayContext& ctx, const IndexRay& ray,
                     const ShadingRay& view, float t0, float t1, float offset, RenderMode mode,
                     RayCounters* counters) {
  PixelOut out;
  double t_lo, t_hi;
  if (!field.owned_interval(ray, &t_lo, &t_hi)) return out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  if (n <= 0) return out;
  const std::uint64_t c0 = stage_ticks();
  if (mode == RenderMode::iso) {
    // march_iso's samples: t0 itself, then min(t0 + (k + offset) dt, t1) up to t1. A crossing
    // belongs to the brick owning the later sample of its bracket.
    const auto s = [&](std::int64_t k) { return min_of(t0 + (static_cast<float>(k) + offset) * dt, t1); };
    const std::int64_t last = n + 1;  // s(last) == t1
    const std::int64_t kb = first_at_or_after(s, last + 1, t_lo), ke = first_at_or_after(s, last + 1, t_hi);
    if (kb >= ke) return out;
    float t_prev = kb == 0 ? t0 : s(kb - 1);
    float f_prev = field.value(ray.at(t_prev)) - ctx.isovalue;
    std::int64_t samples = 1;
    float t_hit = NAN;
    for (std::int64_t k = kb; k < ke && t_prev < t1; ++k) {
      const float t = s(k);
      if (t <= t_prev) continue;
      const float f = field.value(ray.at(t)) - ctx.isovalue;
      ++samples;
      if ((f < 0) != (f_prev < 0)) {
        t_hit = refine_crossing(field, ctx, ray, t_prev, f_prev, t, f, counters);
        break;
      }
      t_prev = t;
      f_prev = f;
    }
    counters->samples += samples;
    if (!std::isnan(t_hit)) {
      const Rgba lit = shade(ctx, ctx.iso_color, shading_gradient(field, ctx, ray.at(t_hit)), view);
      out.color = {lit.r, lit.g, lit.b, 1.0f};
      out.depth_mm = t_hit;
      ++counters->terminated_early;
    }
    counters->sampling_ticks += stage_ticks() - c0;
    return out;
  }
  // march_fixed's and march_mip's samples: segment k starts at t0 + k dt, is clipped to t1,
  // and its sample sits `offset` into it.
  const auto segment_length = [&](std::int64_t k) { return min_of(dt, t1 - (t0 + static_cast<float>(k) * dt)); };
  const auto position = [&](std::int64_t k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    return seg_start + offset * min_of(dt, t1 - seg_start);
  };
  const std::int64_t kb = first_at_or_after(position, n, t_lo), ke = first_at_or_after(position, n, t_hi);
  if (kb >= ke) return out;
  counters->samples += ke - kb;
  const TfTable& table = *ctx.table;
  if (mode == RenderMode::mip) {
    float v_max = -INFINITY;
    for (std::int64_t k = kb; k < ke; ++k) v_max = std::max(v_max, field.value(ray.at(position(k))));
    float intensity = (v_max - ctx.mip_lo) * ctx.mip_scale;
    intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
    out.color = {intensity, intensity, intensity, intensity};
    counters->sampling_ticks += stage_ticks() - c0;
    return out;
  }
  // Empty-space skipping with the brick's own cells, in its index space: a sample in an empty
  // cell classifies as transparent, so leaving it out changes nothing. Which cell a sample is
  // in is decided from its exact position; the jump to the cell's exit (found on a ray shifted
  // into the brick's index space, so a hair off) is checked against that and shortened if needed.
  const IndexRay local{{ray.origin.x - field.shift.x, ray.origin.y - field.shift.y, ray.origin.z - field.shift.z},
                       ray.direction};
  const RayInverse inverse(local);
  const CellSkipper& cells = ctx.skipper;
  const auto cell_index = [&](std::int64_t k) {
    const Vec3f q = field.local(ray.at(position(k)));
    return std::size_t(detail::cell_of(q.x, cells.max_x)) +
           std::size_t(cells.cells_x) * (std::size_t(detail::cell_of(q.y, cells.max_y)) +
                                         std::size_t(cells.cells_y) * std::size_t(detail::cell_of(q.z, cells.max_z)));
  };
  float tau = 0;
  for (std::int64_t k = kb; k < ke; ++k) {
    if (cells) {
      const std::size_t cell = cell_index(k);
      if (!cells.occupied[cell]) {
        const CellVisit visit = visit_cell(cells, local, inverse, position(k));
        std::int64_t next = std::clamp<std::int64_t>(first_sample_at_or_after(visit.t_exit, t0, dt, offset, ke), k + 1, ke);
        while (next - 1 > k && cell_index(next - 1) != cell) --next;
        counters->samples -= next - k;
        k = next - 1;
        continue;
      }
    }
    const float t = position(k), length = segment_length(k);
    const std::uint32_t e = table.index(field.value(ray.at(t)));
    const Rgba& entry = table.entries[e];
    const float weight = depth_weight(ctx, t, t0);
    tau += ctx.distance_weighted ? optical_depth_mm(ctx, entry.a, length, weight) : entry.a * length;
    if (entry.a > 0.0f) {
      const float alpha = (length == dt ? ctx.nominal_alpha[e] : 1.0f - std::exp(-entry.a * length / ctx.voxel_mm)) * weight;
      composite_over(&out.color, shade(ctx, entry, shading_gradient(field, ctx, ray.at(t)), view), alpha);
    }
    if (tau >= ctx.termination_depth_mm) {
      ++counters->terminated_early;
      counters->samples -= ke - k - 1;
      break;
    }
  }
  counters->sampling_ticks += stage_ticks() - c0;
  return out;
}

}  // namespace dasray
