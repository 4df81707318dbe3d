#pragma once
// Fixed-step compositing with label surfaces (include/dasray/label_map.h): the scan's samples,
// composited as march_fixed / march_fixed_gradient_opacity composite them, and between them the
// crossings of each label's smoothed indicator through its 0.5 level, refined by bisection and
// composited in depth order as shaded surfaces with the label's colour and opacity. So labels
// show inside translucent anatomy, and alone (a transparent TF) as an opaque or translucent
// surface rendering of the segmentation.
//
// Normals are the gradients of the smoothed indicator (not of the raw labels), so surfaces
// shade smoothly. Labels are always shaded, whatever the scan's shading is.
//
// Empty-space skipping applies to the scan's samples only (a cell the scan TF classifies as
// empty contributes nothing from the scan, exactly as before); the surfaces are looked for at
// every step, inside each label's box.
#include <cmath>
#include <vector>

#include "dasray/label_map.h"
#include "march.h"
#include "march_gradient_opacity.h"

namespace dasray {

struct LabelMarch {
  struct Surface {
    GridView<std::uint8_t> grid;
    Vec3f lo, box_lo, box_hi;  // grid origin in the scan's index space; where the indicator is read
    Rgba color;
    float alpha = 1, sigma = 0;  // opacity of one crossing, and its optical depth per voxel_mm
  };
  std::vector<Surface> surfaces;
  RayContext shading;  // the render's context with shading on: labels are always shaded
  int refine_iterations = 10;

  LabelMarch(const LabelScene& scene, const RayContext& ctx) : shading(ctx) {
    shading.shading.enabled = true;
    if (!ctx.shading.enabled) shading.shading = Shading{};
    for (int i = 0; i <= RayContext::kSpecularSteps; ++i)
      shading.specular_table[i] = std::pow(float(i) / RayContext::kSpecularSteps, shading.shading.shininess);
    const Dims d = scene.dims();
    const float n[3] = {float(d.x), float(d.y), float(d.z)};
    for (const LabelSurface& s : scene.surfaces()) {
      Surface out{GridView<std::uint8_t>(s.indicator), {}, {}, {}, {s.style.r, s.style.g, s.style.b, 1.0f}, 0, 0};
      const std::int64_t m[3] = {s.indicator.dims().x, s.indicator.dims().y, s.indicator.dims().z};
      for (int a = 0; a < 3; ++a) {
        const float lo = float(s.lo[a]), hi = float(s.lo[a] + m[a] - 1);
        (&out.lo.x)[a] = lo;
        // At the volume's faces the indicator reaches the box face, so labels touching it close there.
        (&out.box_lo.x)[a] = s.lo[a] == 0 ? -0.5f : lo;
        (&out.box_hi.x)[a] = hi >= n[a] - 1 ? n[a] - 0.5f : hi;
      }
      out.alpha = s.style.opacity > 1 ? 1.0f : s.style.opacity;
      out.sigma = out.alpha < 1 ? -std::log1p(-out.alpha) : INFINITY;
      surfaces.push_back(out);
    }
  }

  // Indicator minus its 0.5 level at scan index point p (negative outside the label).
  float level(int s, Vec3f p) const {
    const Surface& f = surfaces[std::size_t(s)];
    if (p.x < f.box_lo.x || p.y < f.box_lo.y || p.z < f.box_lo.z || p.x > f.box_hi.x || p.y > f.box_hi.y ||
        p.z > f.box_hi.z)
      return -127.5f;
    return sample_trilinear(f.grid, {p.x - f.lo.x, p.y - f.lo.y, p.z - f.lo.z}) - 127.5f;
  }
  Vec3f normal(int s, Vec3f p) const {
    const Surface& f = surfaces[std::size_t(s)];
    return gradient_central<std::uint8_t, Filter::trilinear>(f.grid, {p.x - f.lo.x, p.y - f.lo.y, p.z - f.lo.z});
  }
};

namespace label_march_detail {

struct Hit {
  float t;
  int surface;
};

// The crossings in (ta, tb] of every surface whose level changes sign there, refined, in depth
// order; `level_prev` holds each surface's level at ta and is advanced to tb.
inline int find_hits(const LabelMarch& lm, const IndexRay& ray, float ta, float tb, float* level_prev, Hit* hits,
                     RayCounters* counters) {
  int count = 0;
  const Vec3f pb = ray.at(tb);
  for (int s = 0; s < int(lm.surfaces.size()); ++s) {
    const float fb = lm.level(s, pb), fa = level_prev[s];
    level_prev[s] = fb;
    if ((fa < 0) == (fb < 0)) continue;
    const auto f = [&](float t) { return lm.level(s, ray.at(t)); };
    const Crossing c = bisect_crossing(f, ta, fa, tb, fb, 0.0f, lm.refine_iterations);
    counters->bisection_iterations += c.iterations;
    int i = count++;
    for (; i > 0 && hits[i - 1].t > c.t; --i) hits[i] = hits[i - 1];  // insertion: few hits per step
    hits[i] = {c.t, s};
  }
  return count;
}

}  // namespace label_march_detail

template <class Field>
PixelOut march_fixed_labels(const Field& field, const RayContext& ctx, const IndexRay& ray, const ShadingRay& view,
                            float t0, float t1, float offset, RayCounters* counters) {
  using label_march_detail::Hit;
  PixelOut out;
  const LabelMarch& lm = *ctx.labels;
  const float dt = ctx.step_mm;
  const std::int64_t n = static_cast<std::int64_t>(std::ceil((t1 - t0) / dt));
  if (n <= 0) return out;
  const RayInverse inverse(ray);
  const std::uint64_t c0 = stage_ticks();
  float level_prev[LabelScene::kMaxSurfaces];
  Hit hits[LabelScene::kMaxSurfaces];
  const Vec3f p0 = ray.at(t0);
  for (int s = 0; s < int(lm.surfaces.size()); ++s) level_prev[s] = lm.level(s, p0);
  float tau = 0, t_prev = t0;
  std::int64_t cell_end_k = ctx.skipper ? 0 : n, samples = 0;
  bool cell_empty = false, opaque = false;
  // Composites the label surfaces crossed in (t_prev, t].
  const auto surfaces_up_to = [&](float t) {
    const int count = label_march_detail::find_hits(lm, ray, t_prev, t, level_prev, hits, counters);
    t_prev = t;
    for (int h = 0; h < count && !opaque; ++h) {
      const LabelMarch::Surface& s = lm.surfaces[std::size_t(hits[h].surface)];
      const Vec3f p = ray.at(hits[h].t);
      if (out.depth_mm == INFINITY) out.depth_mm = hits[h].t;
      composite_over(&out.color, shade(lm.shading, s.color, lm.normal(hits[h].surface, p), view), s.alpha);
      tau += s.sigma * ctx.voxel_mm;
      opaque = tau >= ctx.termination_depth_mm;
    }
  };
  for (std::int64_t k = 0; k < n && !opaque;) {
    const float seg_start = t0 + static_cast<float>(k) * dt;
    const float length = min_of(dt, t1 - seg_start);
    const float t = seg_start + offset * length;
    if (k >= cell_end_k) {
      const CellVisit cell = visit_cell(ctx.skipper, ray, inverse, t);
      const std::int64_t exit_k = first_sample_at_or_after(cell.t_exit, t0, dt, offset, n);
      cell_empty = cell.empty;
      cell_end_k = exit_k > k ? exit_k : k + 1;
    }
    ++k;
    surfaces_up_to(t);
    if (cell_empty || opaque) continue;
    ++samples;
    composite_scan_sample(field, ctx, ray, view, t, t0, length, &out, &tau);
    opaque = tau >= ctx.termination_depth_mm;
  }
  if (!opaque) surfaces_up_to(t1);  // crossings between the last sample and the exit
  const std::uint64_t c1 = stage_ticks();
  counters->samples += samples;
  if (opaque) ++counters->terminated_early;
  counters->sampling_ticks += c1 - c0;  // one stage here: classification and drawing interleave
  return out;
}

}  // namespace dasray
