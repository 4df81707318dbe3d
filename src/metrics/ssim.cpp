// SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) and MS-SSIM (Wang, Simoncelli, Bovik 2003).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "dasray/error.h"
#include "dasray/metrics.h"

namespace dasray {

static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
static constexpr int kRadius = 5;  // int(3.5 * sigma + 0.5), SciPy's truncation: an 11x11 window
static constexpr int kWindow = 2 * kRadius + 1;
static constexpr double kSigma = 1.5;
static constexpr double kC1 = (0.01 * 255.0) * (0.01 * 255.0);
static constexpr double kC2 = (0.03 * 255.0) * (0.03 * 255.0);
static constexpr std::array<double, 5> kMsWeights = {0.0448, 0.2856, 0.3001, 0.2363, 0.1333};

static void check_same_size(const GrayImage& a, const GrayImage& b, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw Error(ErrorKind::argument, std::string(what) + ": images are " + std::to_string(a.width) + "x" +
                                         std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                                         std::to_string(b.height) + ", expected the same size");
}

static std::array<double, kWindow> gaussian_kernel() {
  std::array<double, kWindow> k{};
  double sum = 0.0;
  for (int i = 0; i < kWindow; ++i) {
    const double x = i - kRadius;
    k[i] = std::exp(-0.5 * x * x / (kSigma * kSigma));
    sum += k[i];
  }
  for (double& v : k) v /= sum;
  return k;
}

// Separable Gaussian filter evaluated only where the window fits inside the w x h image:
// the result is (w - 10) x (h - 10). Those are exactly the pixels scikit-image keeps after
// cropping, so its border mode never matters.
static std::vector<double> filter_valid(const std::vector<double>& in, int w, int h) {
  static const std::array<double, kWindow> k = gaussian_kernel();
  const int vh = h - 2 * kRadius, vw = w - 2 * kRadius;
  std::vector<double> columns(std::size_t(vh) * w, 0.0);
  for (int y = 0; y < vh; ++y)
    for (int i = 0; i < kWindow; ++i) {
      const double* row = &in[std::size_t(y + i) * w];
      double* dst = &columns[std::size_t(y) * w];
      for (int x = 0; x < w; ++x) dst[x] += k[i] * row[x];
    }
  std::vector<double> out(std::size_t(vh) * vw, 0.0);
  for (int y = 0; y < vh; ++y)
    for (int x = 0; x < vw; ++x) {
      const double* src = &columns[std::size_t(y) * w + x];
      double sum = 0.0;
      for (int i = 0; i < kWindow; ++i) sum += k[i] * src[i];
      out[std::size_t(y) * vw + x] = sum;
    }
  return out;
}

// Mean SSIM and mean contrast-structure term c*s over the valid window positions.
struct SsimMeans {
  double ssim = 0.0, cs = 0.0;
};

static SsimMeans ssim_means(const std::vector<double>& a, const std::vector<double>& b, int w, int h) {
  std::vector<double> aa(a.size()), bb(a.size()), ab(a.size());
  for (std::size_t p = 0; p < a.size(); ++p) {
    aa[p] = a[p] * a[p];
    bb[p] = b[p] * b[p];
    ab[p] = a[p] * b[p];
  }
  const auto ux = filter_valid(a, w, h), uy = filter_valid(b, w, h);
  const auto uxx = filter_valid(aa, w, h), uyy = filter_valid(bb, w, h), uxy = filter_valid(ab, w, h);
  // Population (co)variances, E[xy] - E[x]E[y], as Wang et al. 2004 and use_sample_covariance=False.
  double sum_ssim = 0.0, sum_cs = 0.0;
  for (std::size_t p = 0; p < ux.size(); ++p) {
    const double vx = uxx[p] - ux[p] * ux[p], vy = uyy[p] - uy[p] * uy[p], vxy = uxy[p] - ux[p] * uy[p];
    const double a1 = 2.0 * ux[p] * uy[p] + kC1, a2 = 2.0 * vxy + kC2;
    const double b1 = ux[p] * ux[p] + uy[p] * uy[p] + kC1, b2 = vx + vy + kC2;
    sum_ssim += (a1 * a2) / (b1 * b2);
    sum_cs += a2 / b2;
  }
  const double n = double(ux.size());
  return {sum_ssim / n, sum_cs / n};
}

double ssim(const GrayImage& a, const GrayImage& b) {
  check_same_size(a, b, "ssim");
  if (a.width < kWindow || a.height < kWindow) return kNaN;
  return ssim_means(a.values, b.values, a.width, a.height).ssim;
}

// 2x2 box average, dropping the last row or column of an odd size.
static std::vector<double> downsample(const std::vector<double>& in, int w, int h) {
  const int ow = w / 2, oh = h / 2;
  std::vector<double> out(std::size_t(ow) * oh);
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      const std::size_t p = std::size_t(2 * y) * w + 2 * x;
      out[std::size_t(y) * ow + x] = 0.25 * (in[p] + in[p + 1] + in[p + w] + in[p + w + 1]);
    }
  return out;
}

double ms_ssim(const GrayImage& a, const GrayImage& b) {
  check_same_size(a, b, "ms_ssim");
  const int levels = int(kMsWeights.size());
  if ((a.width >> (levels - 1)) < kWindow || (a.height >> (levels - 1)) < kWindow) return kNaN;
  // Product of c*s^beta over the first four scales and full SSIM^alpha at the coarsest, as
  // in Wang's reference msssim.m. Negative terms (anticorrelated structure) are clamped to
  // 0 so the fractional powers stay real.
  std::vector<double> x = a.values, y = b.values;
  int w = a.width, h = a.height;
  double result = 1.0;
  for (int level = 0; level < levels; ++level) {
    const SsimMeans m = ssim_means(x, y, w, h);
    const double term = level + 1 == levels ? m.ssim : m.cs;
    result *= std::pow(std::max(term, 0.0), kMsWeights[std::size_t(level)]);
    if (level + 1 == levels) break;
    x = downsample(x, w, h);
    y = downsample(y, w, h);
    w /= 2;
    h /= 2;
  }
  return result;
}

}  // namespace dasray
