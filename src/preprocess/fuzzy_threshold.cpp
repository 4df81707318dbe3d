// Threshold selection by minimum fuzziness: Huang & Wang (1995) fuzzy entropy over a histogram.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "dasray/fuzzy.h"
#include "util/parallel.h"

namespace dasray {
namespace {

constexpr std::size_t kMaxBins = 4096;

// The non-empty histogram bins in increasing order: mean voxel value, count and edges.
struct Histogram {
  std::vector<double> mean, count, lo_edge, hi_edge;
  double value_min = 0, value_max = 0;
};

void push_bin(Histogram* h, double count, double sum, double lo, double hi) {
  if (count == 0) return;
  h->mean.push_back(sum / count);
  h->count.push_back(count);
  h->lo_edge.push_back(lo);
  h->hi_edge.push_back(hi);
}

// Integers: count each value once, then fold values into at most kMaxBins equal bins over
// [min - 0.5, max + 0.5], so 8-bit data and CT up to 4096 HU wide keep one bin per value.
template <class T>
Histogram integer_histogram(const T* voxels, std::size_t n) {
  const auto [lo_it, hi_it] = std::minmax_element(voxels, voxels + n);
  const std::int64_t vmin = *lo_it, vmax = *hi_it;
  std::vector<std::uint64_t> per_value(static_cast<std::size_t>(vmax - vmin + 1), 0);
  for (std::size_t i = 0; i < n; ++i) ++per_value[static_cast<std::size_t>(voxels[i] - vmin)];

  Histogram h;
  h.value_min = static_cast<double>(vmin);
  h.value_max = static_cast<double>(vmax);
  const std::size_t n_values = per_value.size();
  const std::size_t bins = std::min(n_values, kMaxBins);
  const double width = static_cast<double>(n_values) / static_cast<double>(bins);
  const double lo = h.value_min - 0.5;
  std::size_t j = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    const double b_hi = lo + static_cast<double>(b + 1) * width;
    double count = 0, sum = 0;
    for (; j < n_values; ++j) {
      const double v = h.value_min + static_cast<double>(j);
      if (v >= b_hi && b + 1 < bins) break;
      count += static_cast<double>(per_value[j]);
      sum += static_cast<double>(per_value[j]) * v;
    }
    push_bin(&h, count, sum, lo + static_cast<double>(b) * width, b_hi);
  }
  return h;
}

// Floats: kMaxBins equal bins over [min, max], the last one closed.
Histogram float_histogram(const float* voxels, std::size_t n) {
  Histogram h;
  h.value_min = std::numeric_limits<double>::infinity();
  h.value_max = -h.value_min;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(voxels[i]))
      throw Error(ErrorKind::format, "fuzzy threshold: voxel " + std::to_string(i) + " is NaN or infinite");
    h.value_min = std::min(h.value_min, static_cast<double>(voxels[i]));
    h.value_max = std::max(h.value_max, static_cast<double>(voxels[i]));
  }
  const double width = (h.value_max - h.value_min) / static_cast<double>(kMaxBins);
  if (width == 0) {
    push_bin(&h, static_cast<double>(n), h.value_min * static_cast<double>(n), h.value_min, h.value_max);
    return h;
  }
  std::vector<double> count(kMaxBins, 0), sum(kMaxBins, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = voxels[i];
    const std::size_t b = std::min(kMaxBins - 1, static_cast<std::size_t>((v - h.value_min) / width));
    count[b] += 1;
    sum[b] += v;
  }
  for (std::size_t b = 0; b < kMaxBins; ++b) {
    push_bin(&h, count[b], sum[b], h.value_min + static_cast<double>(b) * width,
             b + 1 == kMaxBins ? h.value_max : h.value_min + static_cast<double>(b + 1) * width);
  }
  return h;
}

Histogram build_histogram(const Volume& volume) {
  const auto n = static_cast<std::size_t>(volume.dims().voxel_count());
  if (n == 0) throw Error(ErrorKind::argument, "fuzzy threshold: the volume has no voxels");
  return visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    if constexpr (std::is_floating_point_v<T>)
      return float_histogram(volume.data<T>(), n);
    else
      return integer_histogram(volume.data<T>(), n);
  });
}

// Shannon function of the Huang-Wang membership mu = 1 / (1 + u), u = |g - m| / C in [0, 1]:
// S = -mu ln mu - (1 - mu) ln(1 - mu) = ln(1 + u) - u / (1 + u) ln u. (log, not log1p: the
// absolute error is what the sum sees, and log is several times faster.)
double shannon_of_distance(double u) {
  return u <= 0 ? 0.0 : std::log(1.0 + u) - u / (1.0 + u) * std::log(u);
}

// Running count and value sum of bins [0, b), so each split's class means cost O(1).
struct Prefix {
  std::vector<double> count, sum;
  explicit Prefix(const Histogram& h) : count(h.mean.size() + 1, 0), sum(h.mean.size() + 1, 0) {
    for (std::size_t b = 0; b < h.mean.size(); ++b) {
      count[b + 1] = count[b] + h.count[b];
      sum[b + 1] = sum[b] + h.count[b] * h.mean[b];
    }
  }
};

// Sum of count * S over bins [begin, end), all measured from the class mean m.
double class_entropy(const Histogram& h, std::size_t begin, std::size_t end, double m, double inv_c) {
  double entropy = 0;
  for (std::size_t b = begin; b < end; ++b)
    entropy += h.count[b] * shannon_of_distance(std::abs(h.mean[b] - m) * inv_c);
  return entropy;
}

// Normalised entropy of the split where bins [0, split) are background, [split, K) object.
double split_entropy(const Histogram& h, const Prefix& p, std::size_t split) {
  const std::size_t k = h.mean.size();
  const double c = h.value_max - h.value_min;
  if (c <= 0) return 0.0;
  const double n0 = p.count[split], n1 = p.count[k] - n0;
  double entropy = 0;
  if (n0 > 0) entropy += class_entropy(h, 0, split, p.sum[split] / n0, 1.0 / c);
  if (n1 > 0) entropy += class_entropy(h, split, k, (p.sum[k] - p.sum[split]) / n1, 1.0 / c);
  return entropy / (p.count[k] * std::log(2.0));
}

}  // namespace

FuzzyResult fuzzy_threshold(const Volume& volume) {
  const Histogram h = build_histogram(volume);
  const std::size_t k = h.mean.size();
  if (k < 2) return {h.value_min, 0.0};

  // Every split between two non-empty bins is a candidate; they are independent, so run them
  // in parallel and take the first minimum serially (deterministic for any thread count).
  const Prefix prefix(h);
  std::vector<double> entropy(k, 0.0);
  parallel_for_each(std::size_t(1), k, [&](std::size_t s) { entropy[s] = split_entropy(h, prefix, s); });
  std::size_t best = 1;
  for (std::size_t s = 2; s < k; ++s) {
    if (entropy[s] < entropy[best]) best = s;
  }
  // T sits midway in the gap between the last background bin and the first object bin.
  return {0.5 * (h.hi_edge[best - 1] + h.lo_edge[best]), entropy[best]};
}

double select_fuzzy_threshold(const Volume& volume) { return fuzzy_threshold(volume).threshold; }

double fuzzy_entropy(const Volume& volume, double threshold) {
  const Histogram h = build_histogram(volume);
  const auto split =
      static_cast<std::size_t>(std::lower_bound(h.mean.begin(), h.mean.end(), threshold) - h.mean.begin());
  return split_entropy(h, Prefix(h), split);
}

}  // namespace dasray
