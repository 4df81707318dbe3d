// Pal-King fuzzy contrast enhancement applied to a whole volume (paper §3.1).

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "dasray/fuzzy.h"
#include "util/parallel.h"

namespace dasray {
namespace {

void validate(const FuzzyParams& params) {
  if (!(params.fe > 0) || !std::isfinite(params.fe))
    throw Error(ErrorKind::argument,
                "fuzzy enhancement: fe is " + std::to_string(params.fe) + ", expected a finite value > 0");
  if (params.iterations < 0)
    throw Error(ErrorKind::argument,
                "fuzzy enhancement: iterations is " + std::to_string(params.iterations) + ", expected >= 0");
}

// Runs fn(i) for every voxel index, in parallel chunks.
template <class Fn>
void for_each_voxel(std::size_t n, Fn&& fn) {
  parallel_for_each(std::size_t(0), n, fn, std::size_t(1) << 16);
}

struct Transform {
  double x_min, x_max, fd, fe;
  int iterations;
  double operator()(double x) const { return fuzzy_enhance_value(x, x_min, x_max, fd, fe, iterations); }
};

// Integers: one table entry per value in [min, max] (at most 65536), rounded to nearest.
template <class T>
void apply_integer(T* voxels, std::size_t n, const Transform& transform) {
  const auto vmin = static_cast<std::int64_t>(transform.x_min);
  const auto vmax = static_cast<std::int64_t>(transform.x_max);
  std::vector<T> table(static_cast<std::size_t>(vmax - vmin + 1));
  for (std::int64_t v = vmin; v <= vmax; ++v)
    table[static_cast<std::size_t>(v - vmin)] =
        static_cast<T>(std::lround(transform(static_cast<double>(v))));
  for_each_voxel(n, [&](std::size_t i) { voxels[i] = table[static_cast<std::size_t>(voxels[i] - vmin)]; });
}

void apply_float(float* voxels, std::size_t n, const Transform& transform) {
  for_each_voxel(n, [&](std::size_t i) { voxels[i] = static_cast<float>(transform(voxels[i])); });
}

}  // namespace

FuzzyResult fuzzy_enhance(Volume& volume, const FuzzyParams& params) {
  validate(params);
  volume.update_range();
  const double x_min = volume.value_min(), x_max = volume.value_max();
  if (x_min == x_max) return {params.threshold.value_or(x_min), 0.0};

  FuzzyResult result;
  if (params.threshold) {
    const double t = *params.threshold;
    if (!(t > x_min && t < x_max))
      throw Error(ErrorKind::argument, "fuzzy enhancement: threshold " + std::to_string(t) +
                                           " is not inside the data range (" + std::to_string(x_min) + ", " +
                                           std::to_string(x_max) + ")");
    result = {t, fuzzy_entropy(volume, t)};
  } else {
    result = fuzzy_threshold(volume);
  }

  const Transform transform{x_min, x_max, crossover_fd(result.threshold, x_max, params.fe), params.fe,
                            params.iterations};
  const auto n = static_cast<std::size_t>(volume.dims().voxel_count());
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    if constexpr (std::is_floating_point_v<T>)
      apply_float(volume.data<T>(), n, transform);
    else
      apply_integer(volume.data<T>(), n, transform);
  });
  volume.update_range();
  return result;
}

}  // namespace dasray
