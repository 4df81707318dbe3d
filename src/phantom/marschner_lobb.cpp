// The Marschner–Lobb test signal (S. Marschner, R. Lobb, "An evaluation of reconstruction
// filters for volume rendering", Visualization 1994): sampled at the Nyquist rate of its
// carrier it is hard to reconstruct, so filter errors show up as visible ripples.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "dasray/phantom.h"
#include "util/parallel.h"

namespace dasray {
namespace {

constexpr double kFm = 6;       // carrier frequency f_M
constexpr double kAlpha = 0.25;  // weight of the radial carrier

// The signal splits into a z-only term and an (x, y)-only term; the sampler precomputes them
// per slice and per column, and sharing these helpers keeps its voxels bit-identical to the
// analytic function.
double axial_term(double z) { return 1 - std::sin(std::numbers::pi * z / 2); }

double radial_term(double x, double y) {
  const double r = std::sqrt(x * x + y * y);
  const double rho = std::cos(2 * std::numbers::pi * kFm * std::cos(std::numbers::pi * r / 2));
  return kAlpha * (1 + rho);
}

double combine(double axial, double radial) { return (axial + radial) / (2 * (1 + kAlpha)); }

double sample_coord(std::int64_t i, std::int64_t n) {
  return -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(n - 1);
}

}  // namespace

double marschner_lobb(double x, double y, double z) { return combine(axial_term(z), radial_term(x, y)); }

Volume make_marschner_lobb(int n) {
  if (n < 2) throw Error(ErrorKind::argument, "marschner-lobb size " + std::to_string(n) + ": expected at least 2");
  const std::int64_t size = n;
  const double spacing_mm = 2.0 / static_cast<double>(size - 1);
  Volume volume({size, size, size}, ScalarType::float32, {spacing_mm, spacing_mm, spacing_mm}, {-1, -1, -1});

  // The radial term is the same on every slice: evaluate its n^2 cosines once.
  std::vector<double> radial(static_cast<std::size_t>(size * size));
  for (std::int64_t j = 0; j < size; ++j)
    for (std::int64_t i = 0; i < size; ++i)
      radial[static_cast<std::size_t>(i + size * j)] = radial_term(sample_coord(i, size), sample_coord(j, size));

  float* voxels = volume.data<float>();
  parallel_for_each(std::int64_t(0), size, [&](std::int64_t k) {
    const double axial = axial_term(sample_coord(k, size));
    float* slice = voxels + volume.index(0, 0, k);
    for (std::size_t ij = 0; ij < radial.size(); ++ij) slice[ij] = static_cast<float>(combine(axial, radial[ij]));
  });
  volume.update_range();
  return volume;
}

}  // namespace dasray
