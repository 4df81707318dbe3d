// The default transfer function and isovalue of a scan (docs/FIRST_PICTURE.md states the rules).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dasray/first_picture.h"

namespace dasray {
namespace {

constexpr int kBins = 4096;

// Otsu (1979): the bin that maximises the between-class variance. Where the classes are
// separated by empty bins, every split in the gap scores the same: take the gap's middle, not
// its first bin (which sits on the top of the background noise).
int otsu_bin(const std::vector<double>& hist) {
  double total = 0, sum = 0;
  for (int b = 0; b < kBins; ++b) total += hist[b], sum += b * hist[b];
  std::vector<double> between(kBins, -1);
  double w0 = 0, sum0 = 0, best = -1;
  for (int b = 0; b < kBins - 1; ++b) {
    w0 += hist[b];
    sum0 += b * hist[b];
    const double w1 = total - w0;
    if (w0 == 0 || w1 == 0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    between[b] = w0 * w1 * (m0 - m1) * (m0 - m1);
    best = std::max(best, between[b]);
  }
  int first = 0;
  while (first < kBins - 1 && between[first] < best) ++first;
  int last = first;
  while (last + 1 < kBins - 1 && between[last + 1] >= best * (1 - 1e-12)) ++last;
  return (first + last) / 2;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A description naming an MR sequence or the modality (NIfTI descrip, DICOM SeriesDescription).
bool describes_mr(const std::string& description) {
  const std::string d = " " + lower(description) + " ";
  for (const char* word : {"mri", "mr ", " mr", "t1", "t2", "flair", "mprage", "bold", "dwi", "dti", "pd "})
    if (d.find(word) != std::string::npos) return true;
  return false;
}

bool is_iso_mode(RenderMode mode) { return mode == RenderMode::iso || mode == RenderMode::das_iso; }

}  // namespace

std::string number_text(double value) {
  char text[64];
  if (std::isfinite(value) && value == std::round(value) && std::fabs(value) < 1e15)
    std::snprintf(text, sizeof text, "%.0f", value);
  else
    std::snprintf(text, sizeof text, "%g", value);
  return text;
}

ValueStats value_stats(const Volume& volume) {
  ValueStats s;
  s.min = volume.value_min();
  s.max = volume.value_max();
  if (!(s.max > s.min)) {
    s.split = s.fg_p01 = s.fg_p50 = s.fg_p995 = s.fg_p999 = s.fg_p9999 = s.min;
    return s;
  }
  std::vector<double> hist(kBins, 0.0);
  const double scale = (kBins - 1) / (s.max - s.min);
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* v = volume.data<T>();
    const std::int64_t n = volume.dims().voxel_count();
    for (std::int64_t i = 0; i < n; ++i) hist[static_cast<std::size_t>((double(v[i]) - s.min) * scale)] += 1;
  });
  const double width = (s.max - s.min) / (kBins - 1);
  auto value_of = [&](int bin) { return s.min + bin * width; };
  const int split = otsu_bin(hist);
  // The split is the upper edge of the background's last bin.
  s.split = value_of(split) + 0.5 * width;
  double fg = 0, all = 0;
  for (int b = 0; b < kBins; ++b) all += hist[b], fg += b > split ? hist[b] : 0;
  s.foreground_fraction = all > 0 ? fg / all : 0;
  auto percentile = [&](double q) {
    double seen = 0;
    for (int b = split + 1; b < kBins; ++b) {
      seen += hist[b];
      if (seen >= q * fg) return value_of(b);
    }
    return s.max;
  };
  s.fg_p01 = percentile(0.01);
  s.fg_p50 = percentile(0.50);
  s.fg_p995 = percentile(0.995);
  s.fg_p999 = percentile(0.999);
  s.fg_p9999 = percentile(0.9999);
  return s;
}

FirstPicture choose_first_picture(const Volume& volume, const MedicalInfo* info, RenderMode mode) {
  FirstPicture f;
  const std::string modality = info ? info->modality : "";
  const std::string description = info ? info->description : "";
  const bool hu_range = volume.value_min() <= -900 && volume.value_max() >= 300;
  if ((modality.empty() || modality == "CT") && hu_range)
    f.kind = ScanKind::ct_hu;
  else if (modality == "CT")
    f.kind = ScanKind::ct_other;
  else if (modality == "MR" || (modality.empty() && describes_mr(description)))
    f.kind = ScanKind::mr;
  const ValueStats s = value_stats(volume);
  const char* what = f.kind == ScanKind::ct_hu      ? "CT in HU"
                     : f.kind == ScanKind::ct_other ? "CT, not in HU"
                     : f.kind == ScanKind::mr       ? "MR, no units"
                                                    : "no modality, no units";
  const std::string percentiles = "window from the 1st-99.5th percentile of the foreground (" +
                                  number_text(std::round(s.fg_p01)) + ".." + number_text(std::round(s.fg_p995)) + ")";
  if (mode == RenderMode::mip) {
    f.preset = f.kind == ScanKind::mr ? "mr-mip" : "gray-mip";
    f.tf = *make_percentile_preset(f.preset, volume);
    f.reason = std::string(what) + ": preset " + f.preset + ", window from the foreground split to its 99.99th percentile (" +
               number_text(std::round(f.tf.value_lo())) + ".." + number_text(std::round(f.tf.value_hi())) + ")";
    return f;
  }
  if (f.kind == ScanKind::ct_hu) {
    f.preset = "ct-bone";
    f.tf = make_preset(f.preset, volume);
    f.reason = "CT in HU: preset ct-bone";
    return f;
  }
  std::optional<WindowLevel> window;
  if (info) window = info->default_window;
  if (f.kind == ScanKind::mr && window && window->width > 0 &&
      window->center + window->width / 2 > volume.value_min() && window->center - window->width / 2 < volume.value_max()) {
    // The header's display window: the ramp runs over it, starting no lower than the split.
    f.preset = "dicom-window";
    const double lo = std::max(window->center - window->width / 2, s.split);
    f.tf = make_ramp_preset(lo, std::max(window->center + window->width / 2, lo + 1), 0.30f, "dicom-window");
    f.reason = std::string(what) + ": the header's window (centre " + number_text(window->center) + ", width " +
               number_text(window->width) + ")";
  } else {
    f.preset = f.kind == ScanKind::mr ? "mr-default" : "gray";
    f.tf = *make_percentile_preset(f.preset, volume);
    f.reason = std::string(what) + ": preset " + f.preset + ", " + percentiles;
  }
  if (is_iso_mode(mode) || mode == RenderMode::das) {
    f.isovalue = s.split;
    f.reason += ", isovalue " + number_text(std::round(s.split * 10) / 10) + " (Otsu split of foreground and background)";
  }
  return f;
}

std::string default_preset_name(const Volume& volume, const MedicalInfo* info) {
  const FirstPicture f = choose_first_picture(volume, info, RenderMode::fixed);
  return f.preset == "dicom-window" ? (f.kind == ScanKind::mr ? "mr-default" : "gray") : f.preset;
}

}  // namespace dasray
