// Pointwise full-reference metrics: MSE (eq. 23), PSNR (eq. 24), SNR (eq. 25), LCC, SROCC.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "dasray/error.h"
#include "dasray/metrics.h"

namespace dasray {

static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
static constexpr double kInf = std::numeric_limits<double>::infinity();

// The pixel values of a and b that the mask selects (all of them without a mask).
struct Samples {
  std::vector<double> a, b;
};

static Samples select(const GrayImage& a, const GrayImage& b, const Mask* mask, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw Error(ErrorKind::argument, std::string(what) + ": images are " + std::to_string(a.width) + "x" +
                                         std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                                         std::to_string(b.height) + ", expected the same size");
  if (mask && mask->size() != a.values.size())
    throw Error(ErrorKind::argument, std::string(what) + ": mask has " + std::to_string(mask->size()) +
                                         " pixels, expected " + std::to_string(a.values.size()));
  if (!mask) return {a.values, b.values};
  Samples s;
  for (std::size_t p = 0; p < a.values.size(); ++p)
    if ((*mask)[p]) {
      s.a.push_back(a.values[p]);
      s.b.push_back(b.values[p]);
    }
  return s;
}

static double sum_squared_difference(const Samples& s) {
  double sum = 0.0;
  for (std::size_t i = 0; i < s.a.size(); ++i) sum += (s.a[i] - s.b[i]) * (s.a[i] - s.b[i]);
  return sum;
}

double mse(const GrayImage& a, const GrayImage& b, const Mask* mask) {
  const Samples s = select(a, b, mask, "mse");
  return s.a.empty() ? kNaN : sum_squared_difference(s) / double(s.a.size());
}

double psnr(const GrayImage& a, const GrayImage& b, const Mask* mask) {
  const double err = mse(a, b, mask);
  if (std::isnan(err)) return kNaN;
  return err == 0.0 ? kInf : 10.0 * std::log10(255.0 * 255.0 / err);
}

double snr(const GrayImage& a, const GrayImage& b, const Mask* mask) {
  const Samples s = select(a, b, mask, "snr");
  double signal = 0.0;
  for (const double v : s.a) signal += v * v;
  const double noise = sum_squared_difference(s);
  if (noise == 0.0) return signal == 0.0 ? kNaN : kInf;
  return 10.0 * std::log10(signal / noise);  // log10(0) = -inf for an all-black reference
}

// Pearson correlation of two equally long samples; NaN if either has zero variance.
static double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n == 0) return kNaN;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / double(n);
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / double(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx == 0.0 || syy == 0.0) return kNaN;
  // Rounding can push |r| a hair past 1 for perfectly (anti)correlated data.
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

// 1-based ranks; a run of equal values shares the average of the ranks it spans.
static std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
  std::vector<double> ranks(v.size());
  for (std::size_t start = 0; start < order.size();) {
    std::size_t end = start + 1;
    while (end < order.size() && v[order[end]] == v[order[start]]) ++end;
    const double rank = 0.5 * double(start + 1 + end);  // mean of start+1 .. end
    for (std::size_t k = start; k < end; ++k) ranks[order[k]] = rank;
    start = end;
  }
  return ranks;
}

double lcc(const GrayImage& a, const GrayImage& b, const Mask* mask) {
  const Samples s = select(a, b, mask, "lcc");
  return pearson(s.a, s.b);
}

double srocc(const GrayImage& a, const GrayImage& b, const Mask* mask) {
  const Samples s = select(a, b, mask, "srocc");
  return pearson(average_ranks(s.a), average_ranks(s.b));
}

}  // namespace dasray
