#pragma once
// Fixed-step compositing with a gradient-magnitude opacity (Slicer/VTK semantics): a sample's
// per-voxel opacity a becomes a * g(|grad f|), with |grad f| in data units per mm. Used only
// when the transfer function's gradient opacity is not 1 everywhere; march_fixed (with its
// batched runs and SIMD) renders everything else.
//
// It takes the samples march_fixed takes (same positions, lengths, opacity correction, depth
// weighting and early termination), so where the factor is exactly 1 it composites exactly
// what march_fixed does; the tests check that image for image.
//
// Empty-space skipping stays exact: the factor lies in [0, 1], so it can only lower a
// sample's opacity, and a cell the scalar TF classifies as empty holds only samples that are
// transparent with or without it. The skipper is built from the scalar TF alone, as before.
#include <cmath>

#include "march.h"

namespace dasray {

// g(|gradient|) for an index-space gradient (value per voxel): |g_world|^2 = sum g_i^2 / s_i^2.
inline float gradient_opacity_factor(const RayContext& ctx, Vec3f g) {
  const float len2 = g.x * g.x * ctx.inv_spacing2.x + g.y * g.y * ctx.inv_spacing2.y + g.z * g.z * ctx.inv_spacing2.z;
  return ctx.gradient_opacity->gradient_factor(std::sqrt(len2));
}

// The extinction per voxel length of a sample whose per-voxel opacity 1 - exp(-a) is scaled by
// `factor` (in (0, 1)): the scaled opacity is then corrected for any segment length as every
// opacity is. Shared by the fixed march below and DAS (march_das.h).
inline float gradient_scaled_sigma(float a, float factor) { return -std::log1p(-factor * (1.0f - std::exp(-a))); }

// Classifies, shades and composites the sample at t standing for a segment `length` long (the
// gradient factor applied when the TF has one) and adds its optical depth to *tau. Shared with
// march_labels.h, whose scan samples are these.
template <class Field>
void composite_scan_sample(const Field& field, const RayContext& ctx, const IndexRay& ray, const ShadingRay& view,
                           float t, float t0, float length, PixelOut* out, float* tau) {
  const Vec3f p = ray.at(t);
  const std::uint32_t e = ctx.table->index(field.value(p));
  const Rgba& entry = ctx.table->entries[e];
  if (entry.a <= 0.0f) return;
  const Vec3f g = shading_gradient(field, ctx, p);
  const float factor = ctx.gradient_opacity ? gradient_opacity_factor(ctx, g) : 1.0f;
  if (factor <= 0.0f) return;
  float sigma = entry.a, alpha;
  if (factor == 1.0f) {
    alpha = length == ctx.step_mm ? ctx.nominal_alpha[e] : 1.0f - std::exp(-entry.a * length / ctx.voxel_mm);
  } else {
    sigma = gradient_scaled_sigma(entry.a, factor);
    alpha = 1.0f - std::exp(-sigma * length / ctx.voxel_mm);
  }
  const float weight = depth_weight(ctx, t, t0);
  composite_over(&out->color, shade(ctx, entry, g, view), alpha * weight);
  *tau += ctx.distance_weighted ? optical_depth_mm(ctx, sigma, length, weight) : sigma * length;
}

template <class Field>
PixelOut march_fixed_gradient_opacity(const Field& field, const RayContext& ctx, const IndexRay& ray,
                                      const ShadingRay& view, float t0, float t1, float offset, RayCounters* counters) {
  PixelOut out;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  if (n <= 0) return out;
  const RayInverse inverse(ray);
  const std::uint64_t c0 = stage_ticks();
  float tau = 0;
  std::int64_t cell_end_k = ctx.skipper ? 0 : n, samples = 0;
  bool opaque = false;
  for (std::int64_t k = 0; k < n && !opaque;) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float length = min_of(dt, t1 - seg_start);
    const float t = seg_start + offset * length;
    if (k >= cell_end_k) {
      const CellVisit cell = visit_interval(ctx.skipper, ray, inverse, t);
      const std::int64_t exit_k = first_sample_at_or_after(cell.t_exit, t0, dt, offset, n);
      if (cell.empty) {
        k = exit_k > k ? exit_k : k + 1;
        continue;
      }
      cell_end_k = exit_k > k ? exit_k : k + 1;
    }
    ++k;
    ++samples;
    composite_scan_sample(field, ctx, ray, view, t, t0, length, &out, &tau);
    opaque = tau >= ctx.termination_depth_mm;
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += samples;
  if (opaque) ++counters->terminated_early;
  counters->sampling_ticks += c1 - c0;  // one stage here: classification and drawing interleave
  return out;
}

}  // namespace dasray
