#pragma once
// The per-ray loops, templated on the field (voxel type + filter, or an analytic function),
// so the inner loops have no virtual calls, allocation or exceptions.
//
// Each ray runs in chunks: a sampling stage places up to kChunk samples and reconstructs
// their values, then a drawing stage classifies, shades and composites them. The split lets
// us time the paper's "sampling" and "drawing" stages separately at the cost of two counter
// reads per chunk, and keeps each stage a tight loop.
#include <cmath>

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
template <class Field>
PixelOut march_fixed(const Field& field, const RayContext& ctx, const IndexRay& ray, Vec3 view, float t0,
                     float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  float values[kChunk], lengths[kChunk];
  Vec3f points[kChunk];
  for (std::int64_t k0 = 0; k0 < n; k0 += kChunk) {
    const int m = static_cast<int>(n - k0 < kChunk ? n - k0 : kChunk);
    const std::uint64_t c0 = stage_ticks();
    for (int i = 0; i < m; ++i) {
      const float seg_start = t0 + static_cast<float>(k0 + i) * dt;
      const float seg_len = std::fmin(dt, t1 - seg_start);
      points[i] = ray.at(seg_start + offset * seg_len);
      values[i] = field.value(points[i]);
      lengths[i] = seg_len;
    }
    const std::uint64_t c1 = stage_ticks();
    counters->samples += m;
    bool opaque = false;
    for (int i = 0; i < m; ++i) {
      const float x = (values[i] - ctx.table->value_lo) * ctx.table->scale;
      const float last = static_cast<float>(ctx.table->entries.size() - 1);
      const std::size_t e = static_cast<std::size_t>((x < 0 ? 0 : (x > last ? last : x)) + 0.5f);
      const Rgba& entry = ctx.table->entries[e];
      if (entry.a <= 0.0f) continue;
      const float alpha = lengths[i] == dt ? ctx.nominal_alpha[e]
                                           : 1.0f - std::exp(-entry.a * lengths[i] / ctx.voxel_mm);
      const Rgba lit = shade(ctx, entry, field.gradient(points[i]), view);
      composite_over(&out.color, lit, alpha);
      if (ctx.early_termination && out.color.a >= ctx.termination_opacity) {
        opaque = true;
        break;
      }
    }
    counters->sampling_ticks += c1 - c0;
    counters->drawing_ticks += stage_ticks() - c1;
    if (opaque) {
      ++counters->terminated_early;
      break;
    }
  }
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
    const float v = field.value(ray.at(seg_start + offset * std::fmin(dt, t1 - seg_start)));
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

// Bisection between a bracket [ta, tb] whose ends lie on opposite sides of the isovalue,
// then a final linear interpolation inside the last bracket. Returns t of the crossing.
template <class Field>
float refine_crossing(const Field& field, const RayContext& ctx, const IndexRay& ray, float ta, float fa,
                      float tb, float fb, RayCounters* counters) {
  for (int it = 0; it < ctx.iso_refine_iterations; ++it) {
    const float tm = 0.5f * (ta + tb);
    const float fm = field.value(ray.at(tm)) - ctx.isovalue;
    ++counters->refine_samples;
    if ((fm < 0) == (fa < 0)) {
      ta = tm;
      fa = fm;
    } else {
      tb = tm;
      fb = fm;
    }
  }
  const float denom = fb - fa;
  return denom != 0 ? ta + (tb - ta) * (-fa / denom) : 0.5f * (ta + tb);
}

// First-hit isosurface: step until the value crosses the isovalue (either direction), refine,
// and shade the hit as an opaque surface.
template <class Field>
PixelOut march_iso(const Field& field, const RayContext& ctx, const IndexRay& ray, Vec3 view, float t0,
                   float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::uint64_t c0 = stage_ticks();
  float t_prev = t0;
  float f_prev = field.value(ray.at(t0)) - ctx.isovalue;
  std::int64_t samples = 1;
  float t_hit = NAN;
  // Sample positions t0 + (k + offset) dt, and t1 last, so a crossing near the exit is seen.
  for (std::int64_t k = 0; t_prev < t1; ++k) {
    const float t = std::fmin(t0 + (static_cast<float>(k) + offset) * dt, t1);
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
  const std::uint64_t c1 = stage_ticks();
  counters->samples += samples;
  if (!std::isnan(t_hit)) {
    const Rgba lit = shade(ctx, ctx.iso_color, field.gradient(ray.at(t_hit)), view);
    out.color = {lit.r, lit.g, lit.b, 1.0f};
    out.depth_mm = t_hit;
    ++counters->terminated_early;
  }
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

}  // namespace dasray
