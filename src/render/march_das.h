#pragma once
// Ray-casting DAS (§3.3–3.4): the step to the next sample is predicted from the gradient
// table (eq. 8), clamped to [D1, D2] (eq. 9); a sign change of g - T between two samples is
// refined by bisection (Algorithm 1); pieces are composited front to back (eq. 12–14) with
// the opacity corrected for each piece's own length.
//
// The paper's compositing symbols, as this code uses them (see docs/ALGORITHM.md):
//   P_i, Q_i   opacity and colour of piece i: alpha (length-corrected) and the shaded TF colour;
//   P'_i Q'_i  accumulated (premultiplied) colour before the piece, P'_i its opacity: acc;
//   G_i        the opacity already in front of the piece, G_i = P'_i, so 1 - G_i is the
//              transmittance; eq. 12/13 are then the "over" operator in composite_over().
#include <cmath>

#include "dasray/das.h"
#include "dasray/gradient_table.h"
#include "dasray/preintegration.h"
#include "march.h"
#include "march_gradient_opacity.h"

namespace dasray {

// One stretch of a ray with a single classification.
struct DasPiece {
  Vec3f point;          // where it is shaded
  float length;         // mm
  float weight;         // depth weight (eq. 15–19)
  std::uint32_t entry;  // its TF table entry
  SegmentClass cls;     // --preintegrate: the piece's class from both end values (entry unused)
};

// das (first_hit_only = false): pieces are classified and composited; early termination is
// decided while sampling from the optical depth, as in march_fixed. das_iso: the first
// crossing is returned as an opaque shaded surface.
//
// With a gradient-magnitude opacity (march_gradient_opacity.h) a piece's opacity depends on
// the gradient at its shading point, which only drawing fetches; so the optical depth, and
// early termination with it, are then counted while drawing. Where the factor is 1 the sum
// is the same, term for term, so the image is too (gradient_opacity_test checks it).
template <class Field, Filter StepGradient>
PixelOut march_das(const Field& field, const GradientTable& gradients, const RayContext& ctx, const IndexRay& ray,
                   const ShadingRay& view, float t0, float t1, float offset, bool first_hit_only, RayCounters* counters) {
  PixelOut out;
  const TfTable& table = *ctx.table;
  const float T = ctx.isovalue;
  const float d1 = ctx.das_d1_mm / ctx.voxel_mm, d2 = ctx.das_d2_mm / ctx.voxel_mm;
  const auto f = [&](float t) { return field.value(ray.at(t)) - T; };
  // d/dt of the value along the ray, per voxel length: grad_index · dir_index * voxel_mm.
  const Vec3f dir{ray.direction.x * ctx.voxel_mm, ray.direction.y * ctx.voxel_mm, ray.direction.z * ctx.voxel_mm};

  float t = min_of(t0 + offset * ctx.das_d1_mm, t1);
  float v = field.value(ray.at(t));
  const auto step_gradient = [&](float at) {
    const Vec3f p = ray.at(at);
    return StepGradient == Filter::nearest ? gradients.nearest(p) : gradients.trilinear(p);
  };
  Vec3f g = step_gradient(t);  // eq. 8's gradient at the current sample
  std::int64_t samples = 1;
  float tau = 0;
  DasPiece pieces[kChunk + 1];
  const RayInverse inverse(ray);
  float cell_end = -INFINITY;
  bool done = false, opaque = false;
  while (!done && t < t1) {
    // Sampling: choose positions (eq. 8–9), reconstruct values, refine crossings (Alg. 1).
    const std::uint64_t c0 = stage_ticks();
    int m = 0;
    auto add_piece = [&](float t_piece, float length, std::uint32_t e) {
      const float w = depth_weight(ctx, t_piece, t0);
      pieces[m++] = {ray.at(t_piece), length, w, e, {}};
      if (ctx.gradient_opacity) return;  // counted while drawing
      tau += optical_depth_mm(ctx, table.entries[e].a, length, w);
      if (tau >= ctx.termination_depth_mm) opaque = done = true;
    };
    // --preintegrate: the piece from value va to vb, shaded at its midpoint (or at `at`).
    auto add_segment = [&](float ta, float tb, float va, float vb, float at) {
      const float w = depth_weight(ctx, ta, t0);
      const SegmentClass c = ctx.preintegration->segment(va, vb);
      pieces[m++] = {ray.at(at), tb - ta, w, 0, c};
      tau += optical_depth_mm(ctx, c.a, tb - ta, w);
      if (tau >= ctx.termination_depth_mm) opaque = done = true;
    };
    while (m < kChunk && t < t1 && !done) {
      const float derivative = g.x * dir.x + g.y * dir.y + g.z * dir.z;
      float step = das_step(T, v, derivative, d1, d2) * ctx.voxel_mm;
      // Classified once: the step cap and the piece starting here both use it.
      const std::uint32_t entry_v = table.index(v);
      if (table.entries[entry_v].a > 0.0f) step = min_of(step, ctx.das_material_mm);
      // Safe DAS: a cell whose range excludes T (and, compositing, is transparent) holds no
      // crossing and adds no colour, so the step may run to its exit. Elsewhere eq. 8-9 rule.
      if (ctx.skipper && t >= cell_end) {
        const CellVisit cell = visit_cell(ctx.skipper, ray, inverse, t);
        if (cell.empty) step = cell.t_exit - t > step ? cell.t_exit - t : step;
        else cell_end = cell.t_exit;
      }
      const float tn = min_of(t + step, t1);
      const float vn = field.value(ray.at(tn));
      // The next step's gradient, fetched beside the next value: both depend on tn alone, so
      // their cache misses overlap instead of following one another (PERFORMANCE.md).
      const Vec3f gn = step_gradient(tn);
      ++samples;
      if ((v < T) != (vn < T)) {
        const Crossing c = bisect_crossing(f, t, v - T, tn, vn - T, ctx.das_epsilon_mm, ctx.das_max_iterations);
        counters->bisection_iterations += c.iterations;
        if (first_hit_only) {
          out.depth_mm = c.t;
          done = true;
          break;
        }
        // The crossing splits the segment: the near part keeps the near value, the far part
        // starts exactly on the isosurface and is shaded there.
        if (ctx.preintegration) {
          add_segment(t, c.t, v, T, 0.5f * (t + c.t));
          if (!done) add_segment(c.t, tn, T, vn, c.t);
        } else {
          add_piece(t, c.t - t, entry_v);
          if (!done) add_piece(c.t, tn - c.t, table.index(vn));
        }
      } else if (!first_hit_only) {
        if (ctx.preintegration) add_segment(t, tn, v, vn, 0.5f * (t + tn));
        else add_piece(t, tn - t, entry_v);
      }
      t = tn;
      v = vn;
      g = gn;
    }
    const std::uint64_t c1 = stage_ticks();
    // Drawing: shade and composite the pieces front to back (eq. 12–14).
    for (int i = 0; i < m; ++i) {
      const DasPiece& piece = pieces[i];
      const Rgba& entry = ctx.preintegration ? piece.cls : table.entries[piece.entry];
      if (entry.a <= 0.0f || piece.length <= 0.0f) continue;
      const Vec3f g = shading_gradient(field, ctx, piece.point);
      float sigma = entry.a;
      if (ctx.gradient_opacity) {
        const float factor = gradient_opacity_factor(ctx, g);
        if (factor <= 0.0f) continue;
        if (factor != 1.0f) sigma = gradient_scaled_sigma(entry.a, factor);
        tau += optical_depth_mm(ctx, sigma, piece.length, piece.weight);
      }
      const float alpha = (1.0f - std::exp(-sigma * piece.length / ctx.voxel_mm)) * piece.weight;
      composite_over(&out.color, shade(ctx, entry, g, view), alpha);
      if (ctx.gradient_opacity && tau >= ctx.termination_depth_mm) {
        opaque = done = true;
        break;
      }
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
