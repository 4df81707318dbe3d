// dasray info: what a volume file holds (dims, type, spacing, range, histogram summary); for
// DICOM input, first the series found (UID, description, modality, slices, dims).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "dasray/io_medical.h"
#include "dasray/orientation.h"
#include "volume_source.h"

namespace dasray::cli {
namespace {

struct InfoOptions {
  VolumeSource source;
  bool json = false;
};

struct Summary {
  double mean = 0, p01 = 0, p50 = 0, p99 = 0;
  std::vector<std::int64_t> histogram;  // 16 equal bins over [min, max]
};

Summary summarize(const Volume& v) {
  Summary s;
  const std::int64_t n = v.dims().voxel_count();
  const double lo = v.value_min(), hi = v.value_max();
  constexpr int kBins = 16, kFine = 4096;
  std::vector<std::int64_t> fine(kFine, 0);
  double sum = 0;
  visit_scalar(v.type(), [&](auto tag) {
    const auto* voxels = v.data<decltype(tag)>();
    const double scale = hi > lo ? (kFine - 1) / (hi - lo) : 0.0;
    for (std::int64_t i = 0; i < n; ++i) {
      const double x = static_cast<double>(voxels[i]);
      sum += x;
      ++fine[static_cast<std::size_t>((x - lo) * scale)];
    }
  });
  s.mean = sum / static_cast<double>(n);
  // Percentiles from the fine histogram (resolution (max - min) / 4096).
  auto percentile = [&](double q) {
    std::int64_t seen = 0;
    for (int b = 0; b < kFine; ++b) {
      seen += fine[b];
      if (seen >= q * static_cast<double>(n)) return lo + (hi - lo) * b / (kFine - 1);
    }
    return hi;
  };
  s.p01 = percentile(0.01);
  s.p50 = percentile(0.50);
  s.p99 = percentile(0.99);
  s.histogram.assign(kBins, 0);
  for (int b = 0; b < kFine; ++b) s.histogram[b * kBins / kFine] += fine[b];
  return s;
}

std::string dims_text(const Dims& d) {
  return std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z);
}

void print_series(const std::string& input, const std::vector<DicomSeriesInfo>& series, const std::string& chosen) {
  std::printf("%s: %zu DICOM series%s\n", input.c_str(), series.size(),
              series.size() > 1 ? " (* = read; choose with --series UID)" : "");
  for (const DicomSeriesInfo& s : series)
    std::printf("  %s %s  %s  '%s'  %lld slices  %s\n", s.uid == chosen ? "*" : " ", s.uid.c_str(),
                s.modality.empty() ? "?" : s.modality.c_str(), s.description.c_str(),
                static_cast<long long>(s.slice_count), dims_text(s.dims).c_str());
}

nlohmann::json series_json(const std::vector<DicomSeriesInfo>& series) {
  nlohmann::json list = nlohmann::json::array();
  for (const DicomSeriesInfo& s : series)
    list.push_back({{"uid", s.uid},
                    {"description", s.description},
                    {"modality", s.modality},
                    {"slices", s.slice_count},
                    {"dims", {s.dims.x, s.dims.y, s.dims.z}}});
  return list;
}

int run_info(const InfoOptions& o) {
  std::vector<DicomSeriesInfo> series;
  const bool dicom = o.source.is_dicom();
  if (dicom) {
    series = list_dicom_series(o.source.input);
    // Listed before reading, so that a series that fails to read still shows what is there.
    const std::string& chosen = o.source.series_uid.empty() ? series.front().uid : o.source.series_uid;
    if (!o.json) print_series(o.source.input, series, chosen);
  }
  MedicalInfo medical;
  const Volume v = o.source.load(&medical);
  const Summary s = summarize(v);
  const Vec3 sp = v.spacing_mm(), org = v.origin_mm();
  const Mat3& dir = v.direction();
  const std::string code = orientation_code(dir);
  const std::string guess = o.source.orientation_guess();
  if (o.json) {
    nlohmann::json j = {{"dims", {v.dims().x, v.dims().y, v.dims().z}},
                        {"type", std::string(scalar_name(v.type()))},
                        {"spacing_mm", {sp.x, sp.y, sp.z}},
                        {"origin_mm", {org.x, org.y, org.z}},
                        {"min", v.value_min()},
                        {"max", v.value_max()},
                        {"mean", s.mean},
                        {"p01", s.p01},
                        {"median", s.p50},
                        {"p99", s.p99},
                        {"histogram16", s.histogram},
                        {"direction", {{dir.m[0][0], dir.m[0][1], dir.m[0][2]},
                                       {dir.m[1][0], dir.m[1][1], dir.m[1][2]},
                                       {dir.m[2][0], dir.m[2][1], dir.m[2][2]}}},
                        {"orientation", code},
                        {"orientation_from_header", guess.empty()}};
    if (!medical.modality.empty()) j["modality"] = medical.modality;
    if (!medical.description.empty()) j["description"] = medical.description;
    if (dicom) {
      j["series"] = series_json(series);
      j["series_uid"] = medical.series_uid;
      j["modality"] = medical.modality;
      j["description"] = medical.description;
      if (medical.default_window)
        j["default_window"] = {{"center", medical.default_window->center}, {"width", medical.default_window->width}};
      j["warnings"] = medical.warnings;
    }
    // DICOM text may be Latin-1 rather than UTF-8: replace what is not UTF-8 instead of throwing.
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return 0;
  }
  std::printf("%s\n", o.source.describe().c_str());
  if (dicom) {
    std::printf("  series   %s  %s  '%s'\n", medical.series_uid.c_str(),
                medical.modality.empty() ? "?" : medical.modality.c_str(), medical.description.c_str());
    if (medical.default_window)
      std::printf("  window   center %g  width %g\n", medical.default_window->center, medical.default_window->width);
  }
  std::printf("  dims     %lld x %lld x %lld  (%s)\n", static_cast<long long>(v.dims().x),
              static_cast<long long>(v.dims().y), static_cast<long long>(v.dims().z),
              std::string(scalar_name(v.type())).c_str());
  std::printf("  spacing  %g x %g x %g mm\n", sp.x, sp.y, sp.z);
  std::printf("  origin   %g, %g, %g mm\n", org.x, org.y, org.z);
  // Rows are world L, P, S; columns the index axes i, j, k.
  std::printf("  direction  [%g %g %g; %g %g %g; %g %g %g]  orientation %s%s\n", dir.m[0][0], dir.m[0][1], dir.m[0][2],
              dir.m[1][0], dir.m[1][1], dir.m[1][2], dir.m[2][0], dir.m[2][1], dir.m[2][2], code.c_str(),
              guess.empty() ? "" : ("  (" + guess + ")").c_str());
  std::printf("  range    %g .. %g  mean %.2f  p1 %.1f  median %.1f  p99 %.1f\n", v.value_min(), v.value_max(),
              s.mean, s.p01, s.p50, s.p99);
  std::printf("  histogram (16 bins over the range):");
  for (auto count : s.histogram) std::printf(" %lld", static_cast<long long>(count));
  std::printf("\n");
  return 0;
}

}  // namespace

void add_info_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a volume: dims, type, spacing, range, histogram");
  o->source.add_options(*cmd);
  cmd->add_flag("--json", o->json, "Print one JSON object");
  cmd->callback([o, &action] { action = [o] { return run_info(*o); }; });
}

}  // namespace dasray::cli
