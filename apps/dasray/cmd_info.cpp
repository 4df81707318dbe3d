// dasray info: what a volume file holds (dims, type, spacing, range, histogram summary).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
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

int run_info(const InfoOptions& o) {
  const Volume v = o.source.load();
  const Summary s = summarize(v);
  const Vec3 sp = v.spacing_mm(), org = v.origin_mm();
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
                        {"histogram16", s.histogram}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%s\n", o.source.describe().c_str());
  std::printf("  dims     %lld x %lld x %lld  (%s)\n", static_cast<long long>(v.dims().x),
              static_cast<long long>(v.dims().y), static_cast<long long>(v.dims().z),
              std::string(scalar_name(v.type())).c_str());
  std::printf("  spacing  %g x %g x %g mm\n", sp.x, sp.y, sp.z);
  std::printf("  origin   %g, %g, %g mm\n", org.x, org.y, org.z);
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
