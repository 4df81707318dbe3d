// No-reference metrics of the paper's §4: entropy (eq. 20), contrast (eq. 21), sharpness (eq. 22).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "dasray/metrics.h"

namespace dasray {

static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Grey value -> histogram bin 0..255, rounding half up (the Python cross-check does the same).
static int grey_bin(double v) { return int(std::clamp(std::floor(v + 0.5), 0.0, 255.0)); }

// -sum p log2 p over the non-empty bins of a histogram of `total` samples.
template <typename Counts>
static double shannon_bits(const Counts& counts, double total) {
  double h = 0.0;
  for (const auto n : counts)
    if (n > 0) {
      const double p = double(n) / total;
      h -= p * std::log2(p);
    }
  return h;
}

double entropy(const GrayImage& image) {
  if (image.values.empty()) return kNaN;
  std::array<std::size_t, 256> counts{};
  for (const double v : image.values) ++counts[std::size_t(grey_bin(v))];
  return shannon_bits(counts, double(image.values.size()));
}

double entropy_2d(const GrayImage& image) {
  if (image.values.empty()) return kNaN;
  // Joint histogram f(i, j): i the pixel's grey level, j the mean of its 3x3 window clipped
  // to the image (so border pixels average 4 or 6 values instead of 9).
  std::vector<std::size_t> counts(256 * 256, 0);
  const int w = image.width, h = image.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0.0;
      int n = 0;
      for (int yy = std::max(y - 1, 0); yy <= std::min(y + 1, h - 1); ++yy)
        for (int xx = std::max(x - 1, 0); xx <= std::min(x + 1, w - 1); ++xx) {
          sum += image.at(xx, yy);
          ++n;
        }
      ++counts[std::size_t(grey_bin(image.at(x, y))) * 256 + std::size_t(grey_bin(sum / n))];
    }
  // p(i, j) = f(i, j) / (M N): the paper's N^2 assumes a square image.
  return shannon_bits(counts, double(image.values.size()));
}

// Mean and population standard deviation (two passes, for accuracy).
static void mean_and_std(const GrayImage& image, double* mean, double* std_dev) {
  const double n = double(image.values.size());
  double sum = 0.0;
  for (const double v : image.values) sum += v;
  *mean = sum / n;
  double sq = 0.0;
  for (const double v : image.values) sq += (v - *mean) * (v - *mean);
  *std_dev = std::sqrt(sq / n);
}

double contrast(const GrayImage& image) {
  if (image.values.empty()) return kNaN;
  double mean = 0.0, std_dev = 0.0;
  mean_and_std(image, &mean, &std_dev);
  return mean * std_dev;
}

double rms_contrast(const GrayImage& image) {
  if (image.values.empty()) return kNaN;
  double mean = 0.0, std_dev = 0.0;
  mean_and_std(image, &mean, &std_dev);
  return std_dev;
}

double sharpness(const GrayImage& image) {
  if (image.width < 2 || image.height < 2) return kNaN;
  // Eq. 22 sums x = 0..M-2, y = 0..N-2: the range where forward differences exist.
  double sum = 0.0;
  for (int y = 0; y + 1 < image.height; ++y)
    for (int x = 0; x + 1 < image.width; ++x) {
      const double dx = image.at(x + 1, y) - image.at(x, y);
      const double dy = image.at(x, y + 1) - image.at(x, y);
      sum += std::sqrt(dx * dx + dy * dy);
    }
  return sum / (double(image.width - 1) * double(image.height - 1));
}

}  // namespace dasray
