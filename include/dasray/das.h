#pragma once
// The two small pieces of ray-casting DAS that stand on their own: the adaptive step of
// eq. 7–9 and the bisection search of the isosurface crossing (Algorithm 1).
#include <cmath>

namespace dasray {

// Eq. 8 predicts the distance to the isovalue T from the value g_n and the directional
// derivative g' = grad g · L (value per voxel along the ray): x = (T - g_n) / g'. Eq. 9
// clamps it:  D1 if 0 <= x <= D1;  D2 if x >= D2 or x < 0;  x otherwise.
// Guards, our choice (the paper does not say): |g'| <= kFlatDerivative, i.e. the ray runs
// parallel to the isosurface, predicts no crossing and takes D2, unless g_n == T (on the
// surface: D1); a NaN anywhere (NaN data or 0/0) takes the safe D1. Returns voxels.
inline constexpr float kFlatDerivative = 1e-6f;

inline float das_step(float isovalue, float g_n, float derivative, float d1, float d2) {
  if (std::isnan(isovalue) || std::isnan(g_n) || std::isnan(derivative)) return d1;
  if (std::fabs(derivative) <= kFlatDerivative) return g_n == isovalue ? d1 : d2;
  const float x = (isovalue - g_n) / derivative;
  if (std::isnan(x)) return d1;
  if (x < 0.0f || x >= d2) return d2;
  if (x <= d1) return d1;
  return x;
}

struct Crossing {
  float t;         // ray parameter of the crossing
  int iterations;  // bisection halvings performed (<= the cap)
};

// Algorithm 1. f(t) is the reconstructed value minus T, with f(ta) and f(tb) on opposite
// sides of zero. Halve [ta, tb] keeping the sign change until tb - ta < epsilon or
// `max_iterations` halvings, then place the crossing by linear interpolation inside the last
// bracket (the paper's final step). epsilon is in the same units as t.
template <class F>
Crossing bisect_crossing(const F& f, float ta, float fa, float tb, float fb, float epsilon, int max_iterations) {
  int it = 0;
  while (tb - ta >= epsilon && it < max_iterations) {
    const float tm = 0.5f * (ta + tb);
    const float fm = f(tm);
    ++it;
    if ((fm < 0) == (fa < 0)) {
      ta = tm;
      fa = fm;
    } else {
      tb = tm;
      fb = fm;
    }
  }
  const float denom = fb - fa;
  const float t = denom != 0 ? ta + (tb - ta) * (-fa / denom) : 0.5f * (ta + tb);
  return {t, it};
}

}  // namespace dasray
