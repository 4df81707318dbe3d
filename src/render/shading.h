#pragma once
// Blinn–Phong shading of a classified sample, with the light at the eye.
#include <cmath>

#include "dasray/gradient_table.h"
#include "ray_context.h"

namespace dasray {

// The view direction of one ray, mapped so that a dot product with an index-space gradient
// (value per voxel) gives the world-space one: with M = direction * diag(1 / spacing) taking
// index gradients to world gradients, g_world . view = g_index . (M^T view). Since the
// direction cosines are orthonormal, |g_world|^2 = sum g_i^2 / spacing_i^2 needs no matrix.
struct ShadingRay {
  Vec3f view_index;  // M^T view
};

inline ShadingRay make_shading_ray(const RayContext& ctx, Vec3 view_world) {
  const Vec3 w = ctx.world_from_index_gradient.transposed() * view_world;
  return {{float(w.x), float(w.y), float(w.z)}};
}

// pow(x, shininess) on [0, 1] from the context's table (linear between entries; the error is
// far below one 8-bit level for shininess up to 128).
inline float specular_power(const RayContext& ctx, float x) {
  const float f = x * float(RayContext::kSpecularSteps);
  const int i = static_cast<int>(f);
  if (i >= RayContext::kSpecularSteps) return ctx.specular_table[RayContext::kSpecularSteps];
  const float a = ctx.specular_table[i];
  return a + (ctx.specular_table[i + 1] - a) * (f - float(i));
}

// Shades `color` with the index-space gradient `g` for one ray. Two-sided (|n·l|), because a
// ray may meet a boundary from either side; where the gradient vanishes there is no surface,
// so the colour is returned unshaded.
inline Rgba shade(const RayContext& ctx, Rgba color, Vec3f g, const ShadingRay& ray) {
  if (!ctx.shading.enabled) return color;
  const float len2 = g.x * g.x * ctx.inv_spacing2.x + g.y * g.y * ctx.inv_spacing2.y + g.z * g.z * ctx.inv_spacing2.z;
  if (len2 < 1e-12f) return color;
  const float dot = g.x * ray.view_index.x + g.y * ray.view_index.y + g.z * ray.view_index.z;
  float n_dot_l = std::fabs(dot) / std::sqrt(len2);
  n_dot_l = n_dot_l > 1.0f ? 1.0f : n_dot_l;
  const float diffuse = ctx.shading.ambient + ctx.shading.diffuse * n_dot_l;
  const float specular = ctx.shading.specular * specular_power(ctx, n_dot_l);
  auto channel = [&](float c) {
    const float v = c * diffuse + specular;
    return v > 1.0f ? 1.0f : v;
  };
  return {channel(color.r), channel(color.g), channel(color.b), color.a};
}

// The gradient a sample is shaded with: the trilinear gradient table where the render has
// one (the same central differences, fewer reads), else central differences of the field.
template <class Field>
Vec3f shading_gradient(const Field& field, const RayContext& ctx, Vec3f p) {
  return ctx.shading_table ? ctx.shading_table->trilinear(p) : field.gradient(p);
}

}  // namespace dasray
