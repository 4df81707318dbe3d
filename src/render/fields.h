#pragma once
// The two things a ray can sample: voxels through a filter, or an analytic world function.
#include "dasray/render.h"
#include "dasray/sampling.h"
#include "ray_context.h"

namespace dasray {

template <class T, Filter F>
struct VoxelField {
  GridView<T> grid;
  float value(Vec3f p) const { return sample<T, F>(grid, p); }
  Vec3f gradient(Vec3f p) const { return gradient_central<T, F>(grid, p); }
};

// Evaluates a world-space function at index-space points. It follows the voxel field's
// conventions so that the two differ only by reconstruction error: positions clamp to the
// grid's extent [0, n-1] (the half-voxel border repeats the edge), and the gradient is the
// same one-voxel central difference.
struct AnalyticField {
  const WorldField* field;
  Vec3 origin_mm;
  Mat3 world_from_scaled;  // direction cosines
  Vec3 spacing_mm;
  Vec3f max_index;  // n - 1 per axis

  double at(Vec3f p) const {
    const Vec3 q{detail::clampf(p.x, 0.0f, max_index.x), detail::clampf(p.y, 0.0f, max_index.y),
                 detail::clampf(p.z, 0.0f, max_index.z)};
    return (*field)(origin_mm + world_from_scaled * mul(q, spacing_mm));
  }
  float value(Vec3f p) const { return static_cast<float>(at(p)); }
  Vec3f gradient(Vec3f p) const {
    return {static_cast<float>(0.5 * (at({p.x + 1, p.y, p.z}) - at({p.x - 1, p.y, p.z}))),
            static_cast<float>(0.5 * (at({p.x, p.y + 1, p.z}) - at({p.x, p.y - 1, p.z}))),
            static_cast<float>(0.5 * (at({p.x, p.y, p.z + 1}) - at({p.x, p.y, p.z - 1})))};
  }
};

}  // namespace dasray
