#include "metric_names.h"

#include <algorithm>
#include <cmath>

#include "dasray/error.h"

namespace dasray::cli {
namespace {

// Every metric, in output order; the first five need only one image.
const std::vector<std::string> kAllMetrics = {"entropy", "entropy_2d", "contrast", "rms_contrast",
                                              "sharpness", "mse",        "psnr",     "snr",
                                              "lcc",       "srocc",      "ssim",     "ms_ssim"};
const std::vector<std::string> kNoReferenceMetrics(kAllMetrics.begin(), kAllMetrics.begin() + 5);

}  // namespace

const std::vector<std::string>& all_metric_names() { return kAllMetrics; }
const std::vector<std::string>& no_reference_metric_names() { return kNoReferenceMetrics; }

// "all" or a comma-separated list of names from kAllMetrics; throws argument (exit 2).
std::vector<std::string> parse_metric_list(const std::string& list) {
  if (list == "all") return kAllMetrics;
  std::vector<std::string> names;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    if (std::find(kAllMetrics.begin(), kAllMetrics.end(), name) == kAllMetrics.end())
      throw Error(ErrorKind::argument, "--metrics: unknown metric '" + name + "', expected 'all' or a list of: " +
                                           "entropy, entropy_2d, contrast, rms_contrast, sharpness, mse, psnr, " +
                                           "snr, lcc, srocc, ssim, ms_ssim");
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    start = comma + 1;
  }
  return names;
}

double no_reference_metric(const std::string& name, const GrayImage& image) {
  if (name == "entropy") return entropy(image);
  if (name == "entropy_2d") return entropy_2d(image);
  if (name == "contrast") return contrast(image);
  if (name == "rms_contrast") return rms_contrast(image);
  return sharpness(image);
}

// No-reference metrics describe the test image b; pointwise ones honour `mask`.
double compare_metric(const std::string& name, const GrayImage& a, const GrayImage& b, const Mask* mask) {
  if (name == "mse") return mse(a, b, mask);
  if (name == "psnr") return psnr(a, b, mask);
  if (name == "snr") return snr(a, b, mask);
  if (name == "lcc") return lcc(a, b, mask);
  if (name == "srocc") return srocc(a, b, mask);
  if (name == "ssim") return ssim(a, b);
  if (name == "ms_ssim") return ms_ssim(a, b);
  return no_reference_metric(name, b);
}

nlohmann::ordered_json json_metric_value(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

const char* nonfinite_kind(double v) { return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf"; }

}  // namespace dasray::cli
