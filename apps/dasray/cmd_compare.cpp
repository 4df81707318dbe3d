// `dasray compare A.png B.png` (full-reference metrics, A the reference) and `dasray metrics
// A.png` (no-reference metrics). Definitions: docs/METRICS.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "dasray/error.h"
#include "dasray/image.h"
#include "dasray/metrics.h"
#include "metric_names.h"

namespace dasray::cli {
namespace {

void print_results(const std::vector<std::pair<std::string, double>>& results, bool json) {
  if (json) {
    nlohmann::ordered_json object = nlohmann::ordered_json::object();  // keys in output order
    for (const auto& [name, value] : results) put_metric(object, name, value);
    std::printf("%s\n", object.dump().c_str());
    return;
  }
  for (const auto& [name, value] : results) {
    if (std::isnan(value))
      std::printf("%-13s undefined\n", name.c_str());
    else if (std::isinf(value))
      std::printf("%-13s %s\n", name.c_str(), value > 0 ? "inf" : "-inf");
    else
      std::printf("%-13s %.6f\n", name.c_str(), value);
  }
}

struct CompareArgs {
  std::filesystem::path a, b;
  std::string metrics = "all";
  bool mask = false, json = false;
};

int run_compare(const CompareArgs& args) {
  const std::vector<std::string> names = parse_metric_list(args.metrics);
  const GrayImage a = to_gray(read_png(args.a));
  const GrayImage b = to_gray(read_png(args.b));
  if (a.width != b.width || a.height != b.height)
    throw Error(ErrorKind::format, args.a.string() + " is " + std::to_string(a.width) + "x" +
                                       std::to_string(a.height) + " but " + args.b.string() + " is " +
                                       std::to_string(b.width) + "x" + std::to_string(b.height) +
                                       ": images must have the same size");
  Mask mask;
  if (args.mask) mask = foreground_mask(a, b);
  std::vector<std::pair<std::string, double>> results;
  for (const std::string& name : names)
    results.emplace_back(name, compare_metric(name, a, b, args.mask ? &mask : nullptr));
  print_results(results, args.json);
  return 0;
}

}  // namespace

void add_compare_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare a test image B with a reference image A (PNG)");
  cmd->add_option("A", args->a, "Reference image (PNG)")->required();
  cmd->add_option("B", args->b, "Test image (PNG), same size as A")->required();
  cmd->add_option("--metrics", args->metrics,
                  "'all' or a comma-separated list: entropy,entropy_2d,contrast,rms_contrast,sharpness,"
                  "mse,psnr,snr,lcc,srocc,ssim,ms_ssim (no-reference ones are of B)")
      ->capture_default_str();
  cmd->add_flag("--mask", args->mask,
                "Restrict mse, psnr, snr, lcc and srocc to pixels where either image is not black");
  cmd->add_flag("--json", args->json, "Print one JSON object keyed by metric");
  cmd->callback([args, &action] { action = [args] { return run_compare(*args); }; });
}

void add_metrics_command(CLI::App& app, Action& action) {
  auto path = std::make_shared<std::filesystem::path>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("metrics", "No-reference metrics of one image (PNG)");
  cmd->add_option("A", *path, "Image (PNG)")->required();
  cmd->add_flag("--json", *json, "Print one JSON object keyed by metric");
  cmd->callback([path, json, &action] {
    action = [path, json] {
      const GrayImage image = to_gray(read_png(*path));
      std::vector<std::pair<std::string, double>> results;
      for (const std::string& name : no_reference_metric_names()) results.emplace_back(name, no_reference_metric(name, image));
      print_results(results, *json);
      return 0;
    };
  });
}

}  // namespace dasray::cli
