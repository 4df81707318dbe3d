#pragma once
// The per-ray loops, templated on the field (voxel type + filter, or an analytic function),
// so the inner loops have no virtual calls, allocation or exceptions.
//
// Each ray runs in chunks: a sampling stage places up to kChunk samples and reconstructs
// their values, then a drawing stage classifies, shades and composites them. The split lets
// us time the paper's "sampling" and "drawing" stages separately at the cost of two counter
// reads per chunk, and keeps each stage a tight loop.
#include <cmath>

#include "dasray/das.h"
#include "empty_space.h"
#include "ray_context.h"
#include "shading.h"
#include "stage_clock.h"

namespace dasray {

inline constexpr int kChunk = 32;

struct PixelOut {
  Rgba color;  // premultiplied
  float depth_mm = INFINITY;
};

// Front-to-back "over": C += (1 - A) a c, A += (1 - A) a.
inline void composite_over(Rgba* acc, const Rgba& c, float alpha) {
  const float w = (1.0f - acc->a) * alpha;
  acc->r += w * c.r;
  acc->g += w * c.g;
  acc->b += w * c.b;
  acc->a += w;
}

// Emission–absorption at a fixed step. Sample k stands for the segment
// [t0 + k dt, t0 + (k + 1) dt] clipped to t1, and sits at `offset` (jitter, or 0.5 for the
// midpoint) within it; its opacity is corrected for the segment's true length, so the last,
// shorter segment is exact too (Beer–Lambert for a constant medium).
//
// Early termination is decided in the sampling stage from the optical depth
// tau = sum(sigma * length): the composited opacity is exactly 1 - exp(-tau), so sampling
// stops at the sample that makes the ray opaque and no sample is wasted past it.
//
// The sampling stage works in runs: consecutive full-length samples inside one occupied
// macrocell are reconstructed in one batch (field.values: eight at a time where SIMD
// applies) and classified in a tight loop; only the drawing stage recomputes the positions,
// and only for the samples that are not transparent.
template <class Field>
PixelOut march_fixed(const Field& field, const RayContext& ctx, const IndexRay& ray, const ShadingRay& view, float t0,
                     float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  if (n <= 0) return out;
  const TfTable& table = *ctx.table;
  const RayInverse inverse(ray);
  // The position and length of sample k, as both stages compute them.
  const auto segment_length = [&](std::int64_t k) { return min_of(dt, t1 - (t0 + static_cast<float>(k) * dt)); };
  const auto position = [&](std::int64_t k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    return seg_start + offset * min_of(dt, t1 - seg_start);
  };
  // Samples [0, n_full) have full-length segments; the last one may be shorter.
  const std::int64_t n_full = segment_length(n - 1) == dt ? n : n - 1;
  float values[kChunk + 8];  // room for a SIMD kernel's last partial vector
  std::uint32_t entries[kChunk];
  std::int64_t index_of[kChunk];
  float tau = 0;
  // Samples before cell_end_k lie in a cell known to be occupied (all of them without skipping).
  std::int64_t cell_end_k = ctx.skipper ? 0 : n;
  bool opaque = false;
  std::int64_t k = 0;
  while (k < n && !opaque) {
    const std::uint64_t c0 = stage_ticks();
    int m = 0;
    while (m < kChunk && k < n && !opaque) {
      if (k >= cell_end_k) {
        const CellVisit cell = visit_crossing(ctx.skipper, ray, inverse, position(k));
        const std::int64_t exit_k = first_sample_at_or_after(cell.t_exit, t0, dt, offset, n);
        if (cell.empty) {
          // Empty space: every sample up to the cell's exit classifies as transparent.
          k = exit_k > k ? exit_k : k + 1;
          continue;
        }
        cell_end_k = exit_k > k ? exit_k : k + 1;
      }
      // The run stops at the short last segment or at the occupied cell's exit.
      const std::int64_t run_end = cell_end_k < n_full ? cell_end_k : n_full;
      int run = 1;
      if (k < run_end) {
        const std::int64_t left = run_end - k;
        run = static_cast<int>(left < kChunk - m ? left : kChunk - m);
        field.values({ray.origin, ray.direction, t0, dt, offset, k, run}, values + m);
      } else {
        values[m] = field.value(ray.at(position(k)));  // the short last segment, or a lone sample
      }
      for (int i = m; i < m + run; ++i) entries[i] = table.index(values[i]);
      for (int i = 0; i < run; ++i, ++m, ++k) {
        index_of[m] = k;
        const float sigma = table.entries[entries[m]].a;
        tau += ctx.distance_weighted
                   ? optical_depth_mm(ctx, sigma, segment_length(k), depth_weight(ctx, position(k), t0))
                   : sigma * segment_length(k);
        if (tau >= ctx.termination_depth_mm) {
          opaque = true;
          ++m;
          break;
        }
      }
    }
    const std::uint64_t c1 = stage_ticks();
    counters->samples += m;
    for (int i = 0; i < m; ++i) {
      const Rgba& entry = table.entries[entries[i]];
      if (entry.a <= 0.0f) continue;
      const float length = segment_length(index_of[i]), t = position(index_of[i]);
      const float alpha = (length == dt ? ctx.nominal_alpha[entries[i]] : 1.0f - std::exp(-entry.a * length / ctx.voxel_mm)) *
                          depth_weight(ctx, t, t0);
      composite_over(&out.color, shade(ctx, entry, shading_gradient(field, ctx, ray.at(t)), view), alpha);
    }
    counters->sampling_ticks += c1 - c0;
    counters->drawing_ticks += stage_ticks() - c1;
  }
  if (opaque) ++counters->terminated_early;
  return out;
}

// Maximum intensity projection: the largest reconstructed value along the ray, windowed.
template <class Field>
PixelOut march_mip(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1,
                   float offset, RayCounters* counters) {
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  float v_max = -INFINITY;
  const std::uint64_t c0 = stage_ticks();
  for (std::int64_t k = 0; k < n; ++k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float v = field.value(ray.at(seg_start + offset * min_of(dt, t1 - seg_start)));
    v_max = v > v_max ? v : v_max;
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += n;
  PixelOut out;
  if (n > 0) {
    float intensity = (v_max - ctx.mip_lo) * ctx.mip_scale;
    intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
    out.color = {intensity, intensity, intensity, intensity};
  }
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

// Refines a crossing bracketed by [ta, tb] with Algorithm 1 (bisection, then linear
// interpolation in the last bracket), capped at the iso mode's iteration count.
template <class Field>
float refine_crossing(const Field& field, const RayContext& ctx, const IndexRay& ray, float ta, float fa,
                      float tb, float fb, RayCounters* counters) {
  const auto f = [&](float t) { return field.value(ray.at(t)) - ctx.isovalue; };
  const Crossing c = bisect_crossing(f, ta, fa, tb, fb, 0.0f, ctx.iso_refine_iterations);
  counters->bisection_iterations += c.iterations;
  return c.t;
}

// First-hit isosurface: step until the value crosses the isovalue (either direction), refine,
// and shade the hit as an opaque surface.
template <class Field>
PixelOut march_iso(const Field& field, const RayContext& ctx, const IndexRay& ray, const ShadingRay& view, float t0,
                   float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  const RayInverse inverse(ray);
  const std::uint64_t c0 = stage_ticks();
  float t_prev = t0;
  float f_prev = field.value(ray.at(t0)) - ctx.isovalue;
  std::int64_t samples = 1;
  float t_hit = NAN;
  float cell_end = -INFINITY;
  // Sample positions t0 + (k + offset) dt, and t1 last, so a crossing near the exit is seen.
  // In a cell (or, inside an occupied cell, a 4^3 octant) whose range excludes T the value
  // keeps one sign, so after the first sample in it the ray jumps to the first sample past its
  // exit; at steps up to a voxel that sample still lies within the range's one-voxel margin, so
  // it keeps the sign too and the crossing is bracketed as without the jump.
  for (std::int64_t k = 0; t_prev < t1;) {
    const float t = min_of(t0 + (static_cast<float>(k) + offset) * dt, t1);
    ++k;
    if (t <= t_prev) continue;
    const float f = field.value(ray.at(t)) - ctx.isovalue;
    ++samples;
    if ((f < 0) != (f_prev < 0)) {
      t_hit = refine_crossing(field, ctx, ray, t_prev, f_prev, t, f, counters);
      break;
    }
    t_prev = t;
    f_prev = f;
    if (ctx.skipper && t >= cell_end) {
      const CellVisit cell = visit_crossing(ctx.skipper, ray, inverse, t);
      if (cell.empty) {
        const std::int64_t next = first_sample_at_or_after(cell.t_exit, t0, dt, offset, n);
        k = next > k ? next : k;
      } else {
        cell_end = cell.t_exit;
      }
    }
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += samples;
  if (!std::isnan(t_hit)) {
    const Rgba lit = shade(ctx, ctx.iso_color, shading_gradient(field, ctx, ray.at(t_hit)), view);
    out.color = {lit.r, lit.g, lit.b, 1.0f};
    out.depth_mm = t_hit;
    ++counters->terminated_early;
  }
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

}  // namespace dasray
