#pragma once
// Minimum and average intensity projections (MinIP, AIP), windowed to grey as MIP is: the
// intensity (v - lo) / (hi - lo) over the transfer function's value range (a --window/--level
// TF gives lo = level - window/2, hi = level + window/2). Samples sit where march_mip puts
// them, so the three projections see the same points.
#include <cmath>

#include "march.h"

namespace dasray {

// Grey of a projected value, as march_mip writes it (premultiplied: alpha = grey).
inline PixelOut projection_pixel(const RayContext& ctx, float v) {
  float intensity = (v - ctx.mip_lo) * ctx.mip_scale;
  intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
  PixelOut out;
  out.color = {intensity, intensity, intensity, intensity};
  return out;
}

// MinIP: the smallest reconstructed value along the ray (airways, lung emphysema in slabs).
template <class Field>
PixelOut march_minip(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1,
                     float offset, RayCounters* counters) {
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  float v_min = INFINITY;
  const std::uint64_t c0 = stage_ticks();
  for (std::int64_t k = 0; k < n; ++k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float v = field.value(ray.at(seg_start + offset * min_of(dt, t1 - seg_start)));
    v_min = v < v_min ? v : v_min;
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += n;
  const PixelOut out = n > 0 ? projection_pixel(ctx, v_min) : PixelOut{};
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

// AIP: the mean value over the ray's length inside the box, each sample weighted by the
// length of its segment (the last one may be short), i.e. the midpoint rule for
// (1 / (t1 - t0)) * integral of v dt; exact for a field linear over each segment.
template <class Field>
PixelOut march_aip(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1,
                   float offset, RayCounters* counters) {
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  double sum = 0, length = 0;  // double: thousands of samples of values in the thousands
  const std::uint64_t c0 = stage_ticks();
  for (std::int64_t k = 0; k < n; ++k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float seg = min_of(dt, t1 - seg_start);
    sum += double(field.value(ray.at(seg_start + offset * seg))) * seg;
    length += seg;
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += n;
  const PixelOut out = n > 0 && length > 0 ? projection_pixel(ctx, static_cast<float>(sum / length)) : PixelOut{};
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

}  // namespace dasray
