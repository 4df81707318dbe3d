#pragma once
// Image-quality metrics of the paper's §4 (eqs. 20-25, Table 3) over grayscale images on the
// 0..255 scale. Definitions, and where they depart from the printed formulas: docs/METRICS.md.
// Undefined results (the correlation of a constant image, a metric over an empty mask, SSIM of
// an image smaller than its window) are NaN; identical images give PSNR = SNR = +inf.
#include <cstdint>
#include <vector>

#include "dasray/image.h"

namespace dasray {

// Grayscale image, row-major from the top row, values on the 0..255 scale (not clamped).
struct GrayImage {
  int width = 0, height = 0;
  std::vector<double> values;
  double at(int x, int y) const { return values[std::size_t(y) * width + x]; }
};

// Luminance of an 8-bit image: gray stays gray; RGB and RGBA give the ITU-R BT.601 luma
// 0.299 R + 0.587 G + 0.114 B (alpha ignored). Throws argument for other channel counts.
GrayImage to_gray(const Image8& image);
// Same for a float image in [0,1] (render output, premultiplied RGBA, i.e. over black),
// scaled to 0..255. Throws argument for other channel counts.
GrayImage to_gray(const ImageF& image);

// Per-pixel flags (1 = counts), same layout as GrayImage::values.
using Mask = std::vector<std::uint8_t>;
inline constexpr double kForegroundThreshold = 0.5;  // grey levels; below rounds to background
// Pixels where either image differs from `background` (grey level) by more than `threshold`.
// Throws argument if the sizes differ.
Mask foreground_mask(const GrayImage& a, const GrayImage& b, double background = 0.0,
                     double threshold = kForegroundThreshold);

// --- No-reference metrics (one image) ---

// Shannon entropy in bits of the histogram of grey levels rounded to 0..255.
double entropy(const GrayImage& image);
// Eq. 20: entropy in bits of the joint histogram of (grey level, 3x3 neighbourhood mean), both
// rounded to 0..255; the window is cut at the border (mean over the pixels inside).
double entropy_2d(const GrayImage& image);
// Eq. 21 as printed: L * sigma, with L the mean grey level and sigma the population standard
// deviation over all pixels (grey levels squared).
double contrast(const GrayImage& image);
// RMS contrast: the population standard deviation of the grey levels.
double rms_contrast(const GrayImage& image);
// Eq. 22 per pixel: mean over x < M-1, y < N-1 of the forward-difference gradient magnitude
// sqrt(dx^2 + dy^2) (grey levels per pixel). NaN if the image is narrower than 2 pixels.
double sharpness(const GrayImage& image);

// --- Full-reference metrics (reference a, test b, same size; else throw argument) ---
// `mask`, if given, restricts the pointwise metrics to its pixels; an empty selection gives NaN.

// Eq. 23: mean squared difference (grey levels squared).
double mse(const GrayImage& a, const GrayImage& b, const Mask* mask = nullptr);
// Eq. 24 with log10: 10 log10(255^2 / MSE) in dB; +inf for identical images.
double psnr(const GrayImage& a, const GrayImage& b, const Mask* mask = nullptr);
// Eq. 25: 10 log10(sum a^2 / sum (a - b)^2) in dB, a the reference; +inf if identical and
// a is not all zero, NaN if both sums are zero.
double snr(const GrayImage& a, const GrayImage& b, const Mask* mask = nullptr);
// Pearson linear correlation coefficient; NaN if either image is constant.
double lcc(const GrayImage& a, const GrayImage& b, const Mask* mask = nullptr);
// Spearman rank-order correlation (ties get their average rank); NaN if either is constant.
double srocc(const GrayImage& a, const GrayImage& b, const Mask* mask = nullptr);

// Mean SSIM (Wang et al. 2004): 11x11 Gaussian window, sigma 1.5, K1 0.01, K2 0.03, L 255,
// population (co)variances, averaged over the pixels whose window lies inside the image (as
// scikit-image crops). NaN if either side is under 11 pixels.
double ssim(const GrayImage& a, const GrayImage& b);
// MS-SSIM (Wang et al. 2003): five scales of SSIM with 2x2 averaging between them, weights
// 0.0448, 0.2856, 0.3001, 0.2363, 0.1333. NaN if either side is under 176 (= 11 * 2^4) pixels.
double ms_ssim(const GrayImage& a, const GrayImage& b);

}  // namespace dasray
