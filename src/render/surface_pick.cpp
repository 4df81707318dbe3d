#include "dasray/surface_pick.h"

#include <cmath>

#include "dasray/pixel_ray.h"

namespace dasray {
namespace {

constexpr double kDepthToleranceMm = 1e-3;
// Cells the ray is cut into when looking for its largest contribution: fine enough that the
// point lies within 1/512 of the ray's length of the best stretch, at one cut march a cell.
constexpr int kContributionCells = 256;

// The smallest t in [lo, hi] at which reached(march(t)) holds, given that it holds at hi
// (bisection: exact where reached is monotone in t, as the prefix max and min are; the cut
// composite's opacity is monotone up to how its last, partial sample moves).
template <class Reached>
double first_depth(const PixelRayMarch& march, double lo, double hi, const Reached& reached) {
  while (hi - lo > kDepthToleranceMm) {
    const double mid = 0.5 * (lo + hi);
    (reached(march(mid)) ? hi : lo) = mid;
  }
  return hi;
}

// Composite modes: where the accumulated opacity reaches 0.5, or the middle of the cell that
// adds the most (by opacity: the cell's share of the median of its own gain).
double opacity_depth(const PixelRay& ray, const PixelRayMarch& march, float final_alpha, PickRule* rule) {
  if (final_alpha >= 0.5f) {
    *rule = PickRule::half_opacity;
    return first_depth(march, ray.t_enter, ray.t_exit, [](const PixelRaySample& s) { return s.color.a >= 0.5f; });
  }
  *rule = PickRule::max_contribution;
  const double cell = (ray.t_exit - ray.t_enter) / kContributionCells;
  float before = 0, best_gain = -1, best_lo_alpha = 0;
  double best_lo = ray.t_enter;
  for (int i = 1; i <= kContributionCells; ++i) {
    const float alpha = i == kContributionCells ? final_alpha : march(ray.t_enter + i * cell).color.a;
    if (alpha - before > best_gain) best_gain = alpha - before, best_lo = ray.t_enter + (i - 1) * cell, best_lo_alpha = before;
    before = alpha;
  }
  const float half = best_lo_alpha + 0.5f * best_gain;
  return first_depth(march, best_lo, best_lo + cell, [&](const PixelRaySample& s) { return s.color.a >= half; });
}

}  // namespace

const char* pick_rule_name(PickRule rule) {
  switch (rule) {
    case PickRule::first_hit: return "first hit";
    case PickRule::half_opacity: return "opacity 0.5";
    case PickRule::max_contribution: return "max contribution";
    case PickRule::extreme_value: return "extreme value";
    case PickRule::middle: return "middle";
    case PickRule::none: break;
  }
  return "none";
}

SurfacePick pick_surface(const PreparedVolume& prepared, const TransferFunction& tf, const RenderParams& params, int px,
                         int py) {
  // Colour does not move a depth: unshaded, so no gradient table is built for the fixed mode --
  // unless a gradient-opacity curve reads the shading gradient (the table's) for its opacity.
  RenderParams p = params;
  if (!tf.has_gradient_opacity()) p.shading.enabled = false;
  p.cancel = nullptr;
  SurfacePick pick;
  probe_pixel_ray(prepared, tf, p, px, py, [&](const PixelRay& ray, const PixelRayMarch& march) {
    pick.isovalue = ray.isovalue;
    if (!ray.met || !(ray.t_exit > ray.t_enter)) return;
    const PixelRaySample whole = march(INFINITY);
    double depth = NAN;
    switch (p.mode) {
      case RenderMode::iso:
      case RenderMode::das_iso:
        pick.rule = PickRule::first_hit;
        depth = whole.depth_mm;
        break;
      case RenderMode::fixed:
      case RenderMode::das:
      case RenderMode::additive:
        if (whole.color.a > 0) depth = opacity_depth(ray, march, whole.color.a, &pick.rule);
        break;
      case RenderMode::mip:
      case RenderMode::minip: {
        if (whole.color.a <= 0 && p.mode == RenderMode::mip) break;  // below the window: nothing shown
        const bool mip = p.mode == RenderMode::mip;
        pick.rule = PickRule::extreme_value;
        depth = first_depth(march, ray.t_enter, ray.t_exit, [&](const PixelRaySample& s) {
          return mip ? s.color.a >= whole.color.a : s.color.a <= whole.color.a;
        });
        break;
      }
      case RenderMode::aip:
        pick.rule = PickRule::middle;
        depth = 0.5 * (ray.t_enter + ray.t_exit);
        break;
    }
    if (!std::isfinite(depth)) {
      pick.rule = PickRule::none;
      return;
    }
    pick.hit = true;
    pick.depth_mm = depth;
    pick.point_mm = ray.ray.origin + ray.ray.direction * depth;
  });
  return pick;
}

SurfacePick pick_surface(const Volume& volume, const TransferFunction& tf, const RenderParams& params, int px, int py) {
  return pick_surface(PreparedVolume::borrow(volume), tf, params, px, py);
}

}  // namespace dasray
