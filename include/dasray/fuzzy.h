#pragma once
// Fuzzy contrast enhancement (paper §3.1): Pal & King (1981) membership, the INT intensification
// operator and its inverse, with the crossover threshold chosen by minimum fuzzy entropy
// (Huang & Wang 1995). Formulas and interpretations: docs/FUZZY_AND_DISTANCE.md.
#include <cmath>
#include <optional>

#include "dasray/volume.h"

namespace dasray {

struct FuzzyParams {
  double fe = 2;                    // exponential fuzzifier F_e (> 0)
  int iterations = 1;               // how many times INT is applied (>= 0)
  std::optional<double> threshold;  // crossover T in data units; automatic when empty
};

struct FuzzyResult {
  double threshold = 0;  // crossover T used, in data units (the default isovalue)
  double fuzziness = 0;  // Huang-Wang normalised fuzzy entropy of the original data at T, [0, 1]
};

// Pal-King membership mu(x) = (1 + (x_max - x) / fd)^(-fe); 1 at x_max, decreasing below it.
inline double pal_king_membership(double x, double x_max, double fd, double fe) {
  return std::pow(1.0 + (x_max - x) / fd, -fe);
}

// The INT operator: 2 mu^2 for mu <= 0.5, else 1 - 2 (1 - mu)^2. Maps [0, 1] onto itself.
inline double intensify(double mu) { return mu <= 0.5 ? 2.0 * mu * mu : 1.0 - 2.0 * (1.0 - mu) * (1.0 - mu); }

// Inverse of pal_king_membership: x = x_max - fd (mu^(-1/fe) - 1), in data units (unclamped;
// mu = 0 gives -infinity).
inline double inverse_membership(double mu, double x_max, double fd, double fe) {
  return x_max - fd * (std::pow(mu, -1.0 / fe) - 1.0);
}

// The denominational fuzzifier F_d that puts the crossover mu(T) = 0.5 at T < x_max.
inline double crossover_fd(double threshold, double x_max, double fe) {
  return (x_max - threshold) / (std::pow(2.0, 1.0 / fe) - 1.0);
}

// One voxel value through membership, `iterations` x INT and the inverse, clamped to
// [x_min, x_max] (Pal-King: a mu' below mu(x_min) maps to x_min).
inline double fuzzy_enhance_value(double x, double x_min, double x_max, double fd, double fe,
                                  int iterations) {
  double mu = pal_king_membership(x, x_max, fd, fe);
  for (int r = 0; r < iterations; ++r) mu = intensify(mu);
  const double enhanced = inverse_membership(mu, x_max, fd, fe);
  return enhanced < x_min ? x_min : (enhanced > x_max ? x_max : enhanced);
}

// The crossover threshold by minimum Huang-Wang fuzzy entropy over a histogram of at most 4096
// bins spanning [min, max] of the voxels, plus that entropy. A constant volume gives {min, 0}.
// Throws format if a float voxel is NaN or infinite, argument if the volume is empty.
FuzzyResult fuzzy_threshold(const Volume& volume);

// fuzzy_threshold(volume).threshold: the automatic T, in data units.
double select_fuzzy_threshold(const Volume& volume);

// Huang-Wang normalised fuzzy entropy, in [0, 1], of splitting the histogram at T (data units):
// bins whose mean value is below T form the background class. Throws as fuzzy_threshold.
double fuzzy_entropy(const Volume& volume, double threshold);

// Enhances the volume in place (same scalar type; integer types are rounded to nearest) and
// calls update_range(). Throws argument when fe <= 0 or not finite, iterations < 0, or a given
// threshold is not strictly inside (min, max) of the data; a constant volume is left unchanged.
FuzzyResult fuzzy_enhance(Volume& volume, const FuzzyParams& params);

}  // namespace dasray
