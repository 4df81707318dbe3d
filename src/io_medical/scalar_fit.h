#pragma once
// Shared by the medical readers: apply a rescale (slope, intercept, optional inversion) to source
// voxels of any integer or float type and store them in the narrowest Volume type that holds
// every result exactly.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>

#include "dasray/volume.h"

namespace dasray::medical {

// value -> slope * value + intercept, then (if invert) invert_sum - that.
struct Rescale {
  double slope = 1;
  double intercept = 0;
  bool invert = false;
  double invert_sum = 0;

  bool identity() const { return slope == 1 && intercept == 0 && !invert; }
  double apply(double v) const {
    const double r = v * slope + intercept;
    return invert ? invert_sum - r : r;
  }
};

// Range and integrality of the rescaled values; non-finite values are counted, not ranged.
struct ValueStats {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  bool integral = true;
  std::size_t nonfinite = 0;

  void add(double v) {
    if (!std::isfinite(v)) {
      ++nonfinite;
      return;
    }
    min = std::min(min, v);
    max = std::max(max, v);
    if (integral && v != std::nearbyint(v)) integral = false;
  }
};

template <class T>
void accumulate(ValueStats& stats, const T* src, std::size_t count, const Rescale& rescale) {
  // Integer sources with an integral rescale stay integral; only the range needs a scan.
  if constexpr (std::is_integral_v<T>) {
    if (count == 0) return;
    const auto [lo, hi] = std::minmax_element(src, src + count);
    const double a = rescale.apply(static_cast<double>(*lo));
    const double b = rescale.apply(static_cast<double>(*hi));
    stats.add(a);
    stats.add(b);
    if (rescale.slope != std::nearbyint(rescale.slope) || rescale.intercept != std::nearbyint(rescale.intercept) ||
        rescale.invert_sum != std::nearbyint(rescale.invert_sum)) {
      for (std::size_t i = 0; i < count && stats.integral; ++i) stats.add(rescale.apply(static_cast<double>(src[i])));
    }
  } else {
    for (std::size_t i = 0; i < count; ++i) stats.add(rescale.apply(static_cast<double>(src[i])));
  }
}

template <class D>
bool holds(const ValueStats& stats) {
  if constexpr (std::is_floating_point_v<D>) {
    return true;
  } else {
    if (stats.min > stats.max) return true;  // no finite values at all
    return stats.integral && stats.min >= static_cast<double>(std::numeric_limits<D>::min()) &&
           stats.max <= static_cast<double>(std::numeric_limits<D>::max());
  }
}

// The source's own type when it is a Volume type and holds the results, else int16, else
// uint16, else float32 (the first that holds every value exactly).
inline ScalarType fitting_type(const ValueStats& stats, std::optional<ScalarType> native) {
  if (native && visit_scalar(*native, [&](auto tag) { return holds<decltype(tag)>(stats); })) return *native;
  if (holds<std::int16_t>(stats)) return ScalarType::int16;
  if (holds<std::uint16_t>(stats)) return ScalarType::uint16;
  return ScalarType::float32;
}

// Writes rescaled src[0, count) to volume voxels [offset, offset + count); non-finite results
// become 0. The caller chose volume.type() with fitting_type, so integer results fit exactly.
template <class T>
void store(Volume& volume, std::size_t offset, const T* src, std::size_t count, const Rescale& rescale) {
  visit_scalar(volume.type(), [&](auto tag) {
    using D = decltype(tag);
    D* dst = volume.data<D>() + offset;
    if constexpr (std::is_same_v<T, D>) {
      if (rescale.identity()) {
        std::memcpy(dst, src, count * sizeof(T));
        return;
      }
    }
    for (std::size_t i = 0; i < count; ++i) {
      const double r = rescale.apply(static_cast<double>(src[i]));
      if constexpr (std::is_floating_point_v<D>) {
        dst[i] = std::isfinite(r) ? static_cast<D>(r) : D{0};
      } else {
        dst[i] = std::isfinite(r) ? static_cast<D>(std::nearbyint(r)) : D{0};
      }
    }
  });
}

}  // namespace dasray::medical
