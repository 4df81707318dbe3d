#pragma once
// The two things a ray can sample: voxels through a filter, or an analytic world function.
#include "dasray/bspline.h"
#include "dasray/render.h"
#include "dasray/sampling.h"
#include "ray_context.h"
#include "simd/trilinear_run.h"

namespace dasray {

// Values of a run of full-length fixed-step samples (simd::RunGeometry), one at a time.
template <class Field>
void values_one_by_one(const Field& field, const simd::RunGeometry& r, float* out) {
  for (int i = 0; i < r.count; ++i) {
    const float t = (r.t0 + static_cast<float>(r.k + i) * r.dt) + r.offset * r.dt;
    out[i] = field.value({r.origin.x + r.direction.x * t, r.origin.y + r.direction.y * t, r.origin.z + r.direction.z * t});
  }
}

template <class T, Filter F>
struct VoxelField {
  GridView<T> grid;
  bool simd = false;  // the AVX2 trilinear run kernel applies

  explicit VoxelField(const Volume& volume) : grid(volume) {
#if !defined(DASRAY_NO_SIMD)
    if constexpr (F == Filter::trilinear) simd = simd::avx2_run_available(grid);
#endif
  }
  float value(Vec3f p) const { return sample<T, F>(grid, p); }
  Vec3f gradient(Vec3f p) const { return gradient_central<T, F>(grid, p); }
  void values(const simd::RunGeometry& r, float* out) const {
#if !defined(DASRAY_NO_SIMD)
    if constexpr (F == Filter::trilinear && sizeof(T) == 2) {
      if (simd) return simd::trilinear_run_avx2(grid, r, out);
    }
#endif
    values_one_by_one(*this, r, out);
  }
};

// The tricubic B-spline (--filter cubic) of a volume, from its coefficient volume; shading takes
// the spline's one-voxel central difference. Scalar only: the packet core and the AVX2 runs read voxels.
struct CubicField {
  GridView<float> coefficients;

  explicit CubicField(const Volume& bspline_coefficients) : coefficients(bspline_coefficients) {}
  float value(Vec3f p) const { return sample_bspline(coefficients, p); }
  Vec3f gradient(Vec3f p) const { return gradient_bspline_central(coefficients, p); }
  void values(const simd::RunGeometry& r, float* out) const { values_one_by_one(*this, r, out); }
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
  void values(const simd::RunGeometry& r, float* out) const { values_one_by_one(*this, r, out); }
  Vec3f gradient(Vec3f p) const {
    p = {detail::clampf(p.x, 0.0f, max_index.x), detail::clampf(p.y, 0.0f, max_index.y),
         detail::clampf(p.z, 0.0f, max_index.z)};  // as gradient_central() does
    return {static_cast<float>(0.5 * (at({p.x + 1, p.y, p.z}) - at({p.x - 1, p.y, p.z}))),
            static_cast<float>(0.5 * (at({p.x, p.y + 1, p.z}) - at({p.x, p.y - 1, p.z}))),
            static_cast<float>(0.5 * (at({p.x, p.y, p.z + 1}) - at({p.x, p.y, p.z - 1})))};
  }
};

}  // namespace dasray
