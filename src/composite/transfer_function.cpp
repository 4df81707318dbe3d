#include "dasray/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dasray/error.h"

namespace dasray {

TransferFunction::TransferFunction(std::vector<TfPoint> points, std::string name)
    : points_(std::move(points)), name_(std::move(name)) {
  if (points_.empty()) throw Error(ErrorKind::argument, "transfer function '" + name_ + "' has no points");
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const TfPoint& p = points_[i];
    const std::string where = "transfer function '" + name_ + "' point " + std::to_string(i);
    if (!std::isfinite(p.value)) throw Error(ErrorKind::argument, where + ": value is not finite");
    if (i > 0 && p.value < points_[i - 1].value)
      throw Error(ErrorKind::argument, where + ": values must be sorted ascending");
    for (float c : {p.color.r, p.color.g, p.color.b, p.color.a})
      if (!(c >= 0.0f && c <= 1.0f)) throw Error(ErrorKind::argument, where + ": colour/opacity outside [0, 1]");
  }
}

Rgba TransferFunction::evaluate(double value) const {
  if (value <= points_.front().value) return points_.front().color;
  if (value >= points_.back().value) return points_.back().color;
  const auto hi = std::upper_bound(points_.begin(), points_.end(), value,
                                   [](double v, const TfPoint& p) { return v < p.value; });
  const TfPoint& b = *hi;
  const TfPoint& a = *(hi - 1);
  const double span = b.value - a.value;
  const float w = span > 0 ? static_cast<float>((value - a.value) / span) : 1.0f;
  auto mix = [w](float x, float y) { return x + (y - x) * w; };
  return {mix(a.color.r, b.color.r), mix(a.color.g, b.color.g), mix(a.color.b, b.color.b),
          mix(a.color.a, b.color.a)};
}

double TransferFunction::first_opaque_value() const {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (points_[i].color.a > 0) return i == 0 ? points_[0].value : points_[i - 1].value;
  }
  return points_.back().value;
}

TfTable TfTable::build(const TransferFunction& tf, double lo, double hi, int size) {
  TfTable table;
  lo = std::min(lo, tf.value_lo());
  hi = std::max(hi, tf.value_hi());
  if (!(hi > lo)) hi = lo + 1.0;
  table.value_lo = static_cast<float>(lo);
  table.scale = static_cast<float>((size - 1) / (hi - lo));
  table.entries.resize(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i) {
    Rgba c = tf.evaluate(lo + (hi - lo) * i / (size - 1));
    // Opacity 1 would be infinite extinction; cap it so that one voxel is 1 - 1e-6 opaque.
    c.a = static_cast<float>(-std::log(std::max(1e-6, 1.0 - c.a)));
    table.entries[static_cast<std::size_t>(i)] = c;
  }
  return table;
}

TransferFunction make_window(double level, double width, float max_opacity) {
  if (!(width > 0)) throw Error(ErrorKind::argument, "window width must be positive");
  return TransferFunction({{level - width / 2, {0, 0, 0, 0}}, {level + width / 2, {1, 1, 1, max_opacity}}},
                          "window");
}

TransferFunction load_transfer_function(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open for reading");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(ErrorKind::format, path.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("points") || !doc["points"].is_array())
    throw Error(ErrorKind::format, path.string() + ": expected an object with a 'points' array");
  std::vector<TfPoint> points;
  for (std::size_t i = 0; i < doc["points"].size(); ++i) {
    const auto& p = doc["points"][i];
    const std::string where = path.string() + ": point " + std::to_string(i);
    if (!p.is_object() || !p.contains("value") || !p["value"].is_number() || !p.contains("color") ||
        !p["color"].is_array() || p["color"].size() != 3 || !p.contains("opacity") || !p["opacity"].is_number())
      throw Error(ErrorKind::format, where + ": expected {\"value\": v, \"color\": [r,g,b], \"opacity\": a}");
    for (const auto& c : p["color"])
      if (!c.is_number()) throw Error(ErrorKind::format, where + ": colour components must be numbers");
    points.push_back({p["value"].get<double>(),
                      {p["color"][0].get<float>(), p["color"][1].get<float>(), p["color"][2].get<float>(),
                       p["opacity"].get<float>()}});
  }
  const std::string name = doc.value("name", path.stem().string());
  // Optional "gradient_opacity": [{"magnitude": |grad| per mm, "opacity": factor}, ...].
  std::vector<GradientOpacityPoint> gradient;
  if (doc.contains("gradient_opacity")) {
    const auto& g = doc["gradient_opacity"];
    if (!g.is_array()) throw Error(ErrorKind::format, path.string() + ": 'gradient_opacity' must be an array");
    for (std::size_t i = 0; i < g.size(); ++i) {
      const auto& q = g[i];
      if (!q.is_object() || !q.contains("magnitude") || !q["magnitude"].is_number() || !q.contains("opacity") ||
          !q["opacity"].is_number())
        throw Error(ErrorKind::format, path.string() + ": gradient_opacity point " + std::to_string(i) +
                                           ": expected {\"magnitude\": m, \"opacity\": a}");
      gradient.push_back({q["magnitude"].get<double>(), q["opacity"].get<float>()});
    }
  }
  try {
    TransferFunction tf(std::move(points), name);
    tf.set_gradient_opacity(std::move(gradient));
    return tf;
  } catch (const Error& e) {
    throw Error(ErrorKind::format, path.string() + ": " + e.what());
  }
}

}  // namespace dasray
