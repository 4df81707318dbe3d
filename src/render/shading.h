#pragma once
// Blinn–Phong shading of a classified sample, with the light at the eye.
#include <cmath>

#include "ray_context.h"

namespace dasray {

// Shades `color` with the index-space gradient `g_index` seen along world direction `view`.
// Two-sided (|n·l|), because a ray may meet a boundary from either side; where the gradient
// vanishes there is no surface, so the colour is returned unshaded.
inline Rgba shade(const RayContext& ctx, Rgba color, Vec3f g_index, Vec3 view) {
  if (!ctx.shading.enabled) return color;
  const Vec3 g = ctx.world_from_index_gradient * Vec3{g_index.x, g_index.y, g_index.z};
  const double len = length(g);
  if (len < 1e-6) return color;
  const float n_dot_l = static_cast<float>(std::fabs(dot(g, view)) / len);
  const float diffuse = ctx.shading.ambient + ctx.shading.diffuse * n_dot_l;
  const float specular = ctx.shading.specular * std::pow(n_dot_l, ctx.shading.shininess);
  auto channel = [&](float c) {
    const float v = c * diffuse + specular;
    return v > 1.0f ? 1.0f : v;
  };
  return {channel(color.r), channel(color.g), channel(color.b), color.a};
}

}  // namespace dasray
