#pragma once
// Tricubic B-spline reconstruction (--filter cubic), for scans whose thick slices show as
// terraces under trilinear interpolation. The voxels are first turned into B-spline
// coefficients by the recursive prefilter of Unser (1991) / Thévenaz et al. (2000), so the
// spline still passes through every voxel value (interpolating, not smoothing); a sample is then
// the 4 x 4 x 4 weighted sum of coefficients around it.
//
// Index-space conventions are the trilinear ones (sampling.h): voxel centres at integers,
// positions clamped to [0, n-1]; coefficients past a face mirror (c[-1] = c[1]), the boundary
// the prefilter assumes. A sample is a convex combination of the 64 coefficients it reads (the
// B-spline weights are >= 0 and sum to 1), which is what keeps empty-space skipping exact when
// the macrocells are built from the coefficients (render.cpp).
#include <cmath>

#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

// The coefficients of the interpolating cubic B-spline of `volume`, a float32 volume of the
// same dims and geometry. Separable: one causal and one anti-causal pass per axis (pole
// sqrt(3) - 2), in double. An axis with a single voxel is left as it is.
Volume bspline_coefficients(const Volume& volume);

namespace detail {
// Cubic B-spline weights at fraction t in [0, 1] for the taps i-1, i, i+1, i+2.
inline void bspline_weights(float t, float w[4]) {
  const float s = 1.0f - t, t2 = t * t, t3 = t2 * t;
  w[0] = s * s * s / 6.0f;
  w[1] = (3.0f * t3 - 6.0f * t2 + 4.0f) / 6.0f;
  w[2] = (-3.0f * t3 + 3.0f * t2 + 3.0f * t + 1.0f) / 6.0f;
  w[3] = t3 / 6.0f;
}
// The four taps' offsets along one axis (index times stride), mirrored at the faces, and the
// fraction within the cell.
inline float bspline_taps(float x, int n, std::int64_t stride, std::int64_t taps[4]) {
  x = clampf(x, 0.0f, static_cast<float>(n - 1));
  const int i = static_cast<int>(x);
  const int period = 2 * (n - 1);  // the mirrored line repeats with this period
  for (int k = 0; k < 4; ++k) {
    int j = i - 1 + k;
    if (n == 1) {
      j = 0;
    } else {
      j %= period;
      if (j < 0) j += period;
      if (j > n - 1) j = period - j;
    }
    taps[k] = stride * j;
  }
  return x - static_cast<float>(i);
}
}  // namespace detail

// The spline's value at p, from the coefficient grid.
inline float sample_bspline(const GridView<float>& c, Vec3f p) {
  std::int64_t ox[4], oy[4], oz[4];
  float wx[4], wy[4], wz[4];
  detail::bspline_weights(detail::bspline_taps(p.x, c.nx, 1, ox), wx);
  detail::bspline_weights(detail::bspline_taps(p.y, c.ny, c.stride_y, oy), wy);
  detail::bspline_weights(detail::bspline_taps(p.z, c.nz, c.stride_z, oz), wz);
  float value = 0.0f;
  for (int k = 0; k < 4; ++k) {
    float plane = 0.0f;
    for (int j = 0; j < 4; ++j) {
      const float* row = c.voxels + oy[j] + oz[k];
      plane += wy[j] * (wx[0] * row[ox[0]] + wx[1] * row[ox[1]] + wx[2] * row[ox[2]] + wx[3] * row[ox[3]]);
    }
    value += wz[k] * plane;
  }
  return value;
}

// The gradient the renderer shades with: the one-voxel central difference of the spline
// (index units: value per voxel), the convention every field follows (gradient_central(), and
// the analytic reference the tests compare against). It is not the spline's exact derivative:
// on Marschner-Lobb with thick slices that derivative scored 8 dB below trilinear against the
// reference, the central difference 5 dB above (smooth_gradients_test).
inline Vec3f gradient_bspline_central(const GridView<float>& c, Vec3f p) {
  p = {detail::clampf(p.x, 0.0f, float(c.nx - 1)), detail::clampf(p.y, 0.0f, float(c.ny - 1)),
       detail::clampf(p.z, 0.0f, float(c.nz - 1))};
  const auto at = [&](float x, float y, float z) { return sample_bspline(c, {x, y, z}); };
  return {0.5f * (at(p.x + 1, p.y, p.z) - at(p.x - 1, p.y, p.z)), 0.5f * (at(p.x, p.y + 1, p.z) - at(p.x, p.y - 1, p.z)),
          0.5f * (at(p.x, p.y, p.z + 1) - at(p.x, p.y, p.z - 1))};
}

}  // namespace dasray
