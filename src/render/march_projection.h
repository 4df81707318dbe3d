#pragma once
// Minimum and average intensity projections (MinIP, AIP) and the additive sum, windowed to grey as MIP is: the
// intensity (v - lo) / (hi - lo) over the transfer function's value range (a --window/--level
// TF gives lo = level - window/2, hi = level + window/2). Samples sit where march_mip puts
// them, so the three projections see the same points.
#include <cmath>

#include "march.h"

namespace dasray {

// One projection: visits the ray's fixed-step samples, hands each value and its segment
// length to `reduce.add`, and writes the grey of `reduce.result()` (premultiplied, alpha =
// grey, as march_mip writes it).
template <class Field, class Reduce>
PixelOut march_projection(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1,
                          float offset, Reduce reduce, RayCounters* counters) {
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  const std::uint64_t c0 = stage_ticks();
  for (std::int64_t k = 0; k < n; ++k) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float seg = min_of(dt, t1 - seg_start);
    reduce.add(field.value(ray.at(seg_start + offset * seg)), seg);
  }
  const std::uint64_t c1 = stage_ticks();
  counters->samples += n;
  PixelOut out;
  if (n > 0 && reduce.valid()) {
    float intensity = Reduce::kWindowed ? (reduce.result() - ctx.mip_lo) * ctx.mip_scale : reduce.result();
    intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
    out.color = {intensity, intensity, intensity, intensity};
  }
  counters->sampling_ticks += c1 - c0;
  counters->drawing_ticks += stage_ticks() - c1;
  return out;
}

// MinIP: the smallest reconstructed value along the ray (airways, emphysema, in slabs).
struct MinimumValue {
  static constexpr bool kWindowed = true;  // result() is a value, windowed to grey here
  float v = INFINITY;
  void add(float x, float) { v = x < v ? x : v; }
  bool valid() const { return true; }
  float result() const { return v; }
};

// AIP: the mean over the ray's length inside the box, each sample weighted by its segment's
// length (the last may be short): the midpoint rule for (1 / (t1 - t0)) * integral of v dt,
// exact for a field linear over each segment. Double sums: thousands of values in thousands.
struct MeanValue {
  static constexpr bool kWindowed = true;
  double sum = 0, length = 0;
  void add(float x, float seg) {
    sum += double(x) * seg;
    length += seg;
  }
  bool valid() const { return length > 0; }
  float result() const { return static_cast<float>(sum / length); }
};

// Additive (VTK's ADDITIVE_BLEND, Slicer's "Additive"): the sum along the ray of each sample's
// TF opacity times its windowed value, the opacity taken per voxel length so the sum does not
// depend on the step (VTK scales its opacity table by step / unit distance the same way):
// sum of sigma(v) * w(v) * length / voxel, sigma = -ln(1 - opacity) the table's extinction per
// voxel (the opacity itself for small ones). Clamped to 1 on display; lower the TF's opacity to
// expose thick anatomy, as in Slicer.
struct OpacityWeightedSum {
  static constexpr bool kWindowed = false;  // the windowing is inside the sum
  const RayContext* ctx;
  double sum = 0;
  void add(float x, float seg) {
    const float a = ctx->table->entries[ctx->table->index(x)].a;
    float w = (x - ctx->mip_lo) * ctx->mip_scale;
    w = w < 0 ? 0 : (w > 1 ? 1 : w);
    sum += double(a) * w * seg / ctx->voxel_mm;
  }
  bool valid() const { return true; }
  float result() const { return static_cast<float>(sum); }
};

template <class Field>
PixelOut march_additive(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1,
                        float offset, RayCounters* counters) {
  return march_projection(field, ctx, ray, t0, t1, offset, OpacityWeightedSum{&ctx}, counters);
}

template <class Field>
PixelOut march_minip(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1, float offset,
                     RayCounters* counters) {
  return march_projection(field, ctx, ray, t0, t1, offset, MinimumValue{}, counters);
}

template <class Field>
PixelOut march_aip(const Field& field, const RayContext& ctx, const IndexRay& ray, float t0, float t1, float offset,
                   RayCounters* counters) {
  return march_projection(field, ctx, ray, t0, t1, offset, MeanValue{}, counters);
}

}  // namespace dasray
