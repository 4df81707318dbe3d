#pragma once
// Everything a ray needs that is fixed for the whole render, built once in render().
#include <cmath>
#include <cstdint>

#include "dasray/render.h"
#include "dasray/sampling.h"

namespace dasray {

class GradientTable;
struct LabelMarch;
class PreintegrationTable;
class SigmaRange;
class DasBoundGrid;

// A ray transformed into index space: p_index(t) = origin + direction * t, t in world mm.
struct IndexRay {
  Vec3f origin, direction;
  Vec3f at(float t) const {
    return {origin.x + direction.x * t, origin.y + direction.y * t, origin.z + direction.z * t};
  }
};

// Empty-space skipping, fixed for a render (empty_space.h walks it); `occupied == nullptr`
// turns skipping off.
struct CellSkipper {
  const std::uint8_t* occupied = nullptr;
  int cells_x = 0, cells_y = 0, cells_z = 0;
  float max_x = 0, max_y = 0, max_z = 0;  // n - 1: positions clamp there, as in sampling
  // The lattice modes' finer level (cell_levels.h occupied_octants): per cell, bit o set where
  // its octant o may hold a crossing (iso) or an opaque sample (fixed); nullptr: none
  // (visit_crossing is visit_interval).
  const std::uint8_t* octants = nullptr;

  explicit operator bool() const { return occupied != nullptr; }
};

struct RayContext {
  const TfTable* table = nullptr;
  CellSkipper skipper;
  std::vector<float> nominal_alpha;  // alpha of each table entry over one full step
  float step_mm = 1;                 // fixed step along the ray
  float voxel_mm = 1;                // the length opacities are specified for
  // Optical depth (sigma-weighted mm, sigma per voxel) at which a ray counts as opaque:
  // -ln(1 - termination opacity) * voxel_mm, or +inf without early termination.
  float termination_depth_mm = INFINITY;
  Shading shading;
  // pow(x, shininess) at x = i / kSpecularSteps.
  static constexpr int kSpecularSteps = 1024;
  float specular_table[kSpecularSteps + 1] = {};
  Vec3f inv_spacing2;  // 1 / spacing^2 per axis, for |gradient| in world units
  // Shade from this table's trilinear gradients (nullptr: central differences of the field).
  const GradientTable* shading_table = nullptr;
  float isovalue = 0;
  Rgba iso_color;
  int iso_refine_iterations = 12;
  // DAS, converted to mm.
  float das_d1_mm = 0, das_d2_mm = 0, das_material_mm = 0, das_epsilon_mm = 0;
  int das_max_iterations = 10;
  // --preintegrate (fixed and das): segments classified from both end values; nullptr: off.
  const PreintegrationTable* preintegration = nullptr;
  // --das-rule bounded: the block bounds and the extinction ranges it reads; nullptr: paper.
  const DasBoundGrid* das_bounds = nullptr;
  const SigmaRange* sigma_range = nullptr;
  float das_tolerance = 0;
  // Eq. 15–19 depth weighting; s = (t - t_enter) / diagonal_mm.
  DistanceParams distance;
  bool distance_weighted = false;
  float inv_diagonal_mm = 0;
  float mip_lo = 0, mip_scale = 1;  // intensity = (v - lo) * scale
  // The TF whose gradient-magnitude opacity applies (march_gradient_opacity.h); nullptr: none.
  const TransferFunction* gradient_opacity = nullptr;
  // gradient_world = world_from_index_gradient * gradient_index (direction / spacing).
  Mat3 world_from_index_gradient;
  // Label surfaces drawn with the scan (march_labels.h); nullptr: none.
  const LabelMarch* labels = nullptr;
};

// The opacity weight of a sample at depth t_mm past the entry t0_mm (1 without weighting).
inline float depth_weight(const RayContext& ctx, float t_mm, float t0_mm) {
  return ctx.distance_weighted ? distance_weight(ctx.distance, (t_mm - t0_mm) * ctx.inv_diagonal_mm) : 1.0f;
}

// Optical depth (mm) a piece of `length_mm` with extinction `sigma` (per voxel) adds; with a
// depth weight w < 1 its opacity is w * (1 - exp(-sigma l)), so the depth is -ln(1 - that).
// Early termination compares the running sum with ctx.termination_depth_mm.
inline float optical_depth_mm(const RayContext& ctx, float sigma, float length_mm, float weight) {
  if (weight == 1.0f) return sigma * length_mm;
  const float alpha = weight * (1.0f - std::exp(-sigma * length_mm / ctx.voxel_mm));
  return alpha < 1.0f ? -std::log1p(-alpha) * ctx.voxel_mm : INFINITY;
}

// Per-thread counters, summed after the render.
struct RayCounters {
  std::int64_t rays = 0, samples = 0, terminated_early = 0, bisection_iterations = 0;
  std::uint64_t sampling_ticks = 0, drawing_ticks = 0;
  std::int64_t lane_steps = 0, busy_lane_steps = 0;  // the packet core's lane utilisation
};

// std::fmin is an out-of-line libm call without -ffast-math; the loops only need this.
inline float min_of(float a, float b) { return a < b ? a : b; }

// A stable per-pixel offset in [0, 1): the same for any thread count or tile order.
inline float pixel_jitter(int px, int py) {
  std::uint32_t h = static_cast<std::uint32_t>(px) * 0x8da6b343u ^ static_cast<std::uint32_t>(py) * 0xd8163841u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

}  // namespace dasray
