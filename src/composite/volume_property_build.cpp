#include "volume_property_build.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dasray {
namespace {

// Piecewise-linear lookup over (x, y...) nodes of `stride` numbers; constant beyond the ends.
double lerp_nodes(const std::vector<double>& nodes, int stride, int component, double x) {
  const std::size_t count = nodes.size() / stride;
  if (x <= nodes[0]) return nodes[component];
  if (x >= nodes[(count - 1) * stride]) return nodes[(count - 1) * stride + component];
  std::size_t i = 1;
  while (nodes[i * stride] < x) ++i;
  const double x0 = nodes[(i - 1) * stride], x1 = nodes[i * stride];
  const double w = (x - x0) / (x1 - x0);
  return nodes[(i - 1) * stride + component] + (nodes[i * stride + component] - nodes[(i - 1) * stride + component]) * w;
}

float unit(const PropertyFail& fail, const char* attribute, double v) {
  if (!(v >= 0 && v <= 1)) fail(attribute, std::to_string(v) + " is outside [0, 1]");
  return static_cast<float>(v);
}

}  // namespace

bool raise_repeated_x(std::vector<double>* nodes, int stride) {
  double previous = -std::numeric_limits<double>::max();
  bool repaired = false;
  for (std::size_t i = 0; i < nodes->size(); i += stride) {
    double x = std::max((*nodes)[i], previous);
    if (x == previous) x = std::nextafter(x, INFINITY);
    repaired = repaired || x != (*nodes)[i];
    (*nodes)[i] = previous = x;
  }
  return repaired;
}

void set_transfer_functions(VolumeProperty* p, const PropertyNodes& n, const PropertyFail& fail) {
  const std::vector<double>& opacity = n.opacity;
  const std::vector<double>& color = n.color;
  const std::vector<double>& gradient = n.gradient;
  // Merge colour and opacity on the union of their x nodes.
  std::vector<double> xs;
  for (std::size_t i = 0; i < opacity.size(); i += 2) xs.push_back(opacity[i]);
  for (std::size_t i = 0; i < color.size(); i += 4) xs.push_back(color[i]);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::vector<TfPoint> points;
  for (double x : xs)
    points.push_back({x,
                      {unit(fail, "colorTransfer", lerp_nodes(color, 4, 1, x)), unit(fail, "colorTransfer", lerp_nodes(color, 4, 2, x)),
                       unit(fail, "colorTransfer", lerp_nodes(color, 4, 3, x)),
                       unit(fail, "scalarOpacity", lerp_nodes(opacity, 2, 1, x))}});
  p->tf = TransferFunction(std::move(points), p->name);
  std::vector<GradientOpacityPoint> g;
  for (std::size_t i = 0; i < gradient.size(); i += 2) {
    if (gradient[i] < 0) fail("gradientOpacity", "magnitude " + std::to_string(gradient[i]) + " is negative");
    g.push_back({gradient[i], unit(fail, "gradientOpacity", gradient[i + 1])});
  }
  p->tf.set_gradient_opacity(std::move(g));
}

void set_blend_mode(VolumeProperty* p) {
  if (p->name.ends_with("MIP")) {
    // MIP windows the largest value linearly over the TF's range: make that range the
    // opacity ramp, from the last transparent node to the first at full opacity.
    p->mode = RenderMode::mip;
    const auto& pts = p->tf.points();
    float top = 0;
    for (const TfPoint& q : pts) top = std::max(top, q.color.a);
    const double lo = p->tf.first_opaque_value();
    double hi = pts.back().value;
    for (const TfPoint& q : pts)
      if (q.value > lo && q.color.a >= top) {
        hi = q.value;
        break;
      }
    if (hi > lo) {
      std::vector<GradientOpacityPoint> g = p->tf.gradient_opacity();
      p->tf = TransferFunction({{lo, {0, 0, 0, 0}}, {hi, {1, 1, 1, top}}}, p->name);
      p->tf.set_gradient_opacity(std::move(g));
    }
  }
}

}  // namespace dasray
