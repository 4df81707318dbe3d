#pragma once
// Distance functions of the paper (§4.3, eq. 15-19): a depth weight on a sample's colour and
// opacity before compositing. Formulas and interpretations: docs/FUZZY_AND_DISTANCE.md.
#include <string_view>

namespace dasray {

enum class DistanceFunction { none, step, f1, f2, f3, f4 };

struct DistanceParams {
  DistanceFunction fn = DistanceFunction::none;
  double k = 0.5;     // eq. 15 interactive distance, in normalised units s, [0, 1]
  double high = 1.0;  // weight near the entry point (s = 0), [0, 1]
  double low = 0.3;   // weight far away (s >= k for step, s = 1 for f1-f4), [0, 1]
};

// The paper's bound on ||x_i||: s in [0, 1] maps to ||x|| = kDistanceNormMax * s.
inline constexpr double kDistanceNormMax = 52.0;

// Parses "none", "step", "f1", "f2", "f3", "f4"; throws argument listing the valid names.
DistanceFunction parse_distance_function(std::string_view name);
std::string_view distance_function_name(DistanceFunction fn);

// Throws argument unless k, high and low are finite and in [0, 1].
void validate_distance_params(const DistanceParams& params);

// The paper's f1-f4 at ||x|| = norm (p = 1 sample), shifted so that min f = 0 on [0, 52]
// (f2 without its random term); 0 for none and step.
double distance_function_value(DistanceFunction fn, double norm);
// max of distance_function_value(fn, .) over ||x|| in [0, 52] (1 for none and step).
double distance_function_max(DistanceFunction fn);

// Weight in [low, high] (so in [0, 1] for valid params) of a sample at normalised distance
// s in [0, 1] from the volume entry point (s is clamped): none -> 1; step -> high for s < k,
// else low; f1-f4 -> high - (high - low) f(52 s) / f_max.
float distance_weight(const DistanceParams& params, double s);

// s for a sample `depth_mm` past the ray's volume entry point, normalised by the length of the
// volume's bounding-box diagonal (the longest possible chord), clamped to [0, 1].
inline double normalised_distance(double depth_mm, double diagonal_mm) {
  const double s = diagonal_mm > 0 ? depth_mm / diagonal_mm : 0.0;
  return !(s > 0) ? 0.0 : (s > 1 ? 1.0 : s);
}

}  // namespace dasray
