#pragma once
// The metric names `dasray compare` and `dasray metrics` print and `dasray bench` records,
// so their JSON keys are the same everywhere. Definitions: docs/METRICS.md.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dasray/metrics.h"

namespace dasray::cli {

// Every metric in output order; the first five need only one image.
const std::vector<std::string>& all_metric_names();
const std::vector<std::string>& no_reference_metric_names();
// "all" or a comma-separated list of names from all_metric_names(); throws argument.
std::vector<std::string> parse_metric_list(const std::string& list);

double no_reference_metric(const std::string& name, const GrayImage& image);
// Full-reference metrics with `a` the reference; no-reference ones describe `b`. Pointwise
// ones honour `mask` when given.
double compare_metric(const std::string& name, const GrayImage& a, const GrayImage& b, const Mask* mask);

// JSON has no infinity or NaN: +-inf become the strings "inf" / "-inf", undefined becomes null.
nlohmann::ordered_json json_metric_value(double v);

}  // namespace dasray::cli
