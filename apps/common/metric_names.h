#pragma once
#include <cmath>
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

// JSON has no infinity or NaN. Every non-finite value is written the same way: null under its
// name, and its kind ("inf", "-inf" or "nan") under "nonfinite" {name: kind}, so that a reader
// that only wants numbers skips nulls and one that cares can tell +inf (identical images) from
// undefined. docs/METRICS.md states this.
nlohmann::ordered_json json_metric_value(double v);
const char* nonfinite_kind(double v);
template <class Json>
void put_metric(Json& object, const std::string& name, double v) {
  object[name] = json_metric_value(v);
  if (!std::isfinite(v)) object["nonfinite"][name] = nonfinite_kind(v);
}
// The value put_metric wrote back as a double (NaN where absent).
template <class Json>
double get_metric(const Json& object, const std::string& name) {
  if (!object.contains(name)) return NAN;
  const auto& v = object[name];
  if (v.is_number()) return v.template get<double>();
  if (object.contains("nonfinite") && object["nonfinite"].contains(name)) {
    const std::string kind = object["nonfinite"][name];
    return kind == "inf" ? INFINITY : kind == "-inf" ? -INFINITY : NAN;
  }
  return NAN;
}

}  // namespace dasray::cli
