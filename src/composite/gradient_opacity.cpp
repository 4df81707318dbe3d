// The gradient-magnitude opacity of a transfer function (Slicer/VTK gradientOpacity).
#include <algorithm>
#include <cmath>

#include "dasray/error.h"
#include "dasray/transfer_function.h"

namespace dasray {

void TransferFunction::set_gradient_opacity(std::vector<GradientOpacityPoint> points) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string where = "transfer function '" + name_ + "' gradient opacity point " + std::to_string(i);
    if (!(points[i].magnitude >= 0) || !std::isfinite(points[i].magnitude))
      throw Error(ErrorKind::argument, where + ": magnitude must be finite and >= 0");
    if (i > 0 && points[i].magnitude < points[i - 1].magnitude)
      throw Error(ErrorKind::argument, where + ": magnitudes must be sorted ascending");
    if (!(points[i].opacity >= 0.0f && points[i].opacity <= 1.0f))
      throw Error(ErrorKind::argument, where + ": opacity outside [0, 1]");
  }
  gradient_opacity_ = std::move(points);
}

bool TransferFunction::has_gradient_opacity() const {
  return std::any_of(gradient_opacity_.begin(), gradient_opacity_.end(),
                     [](const GradientOpacityPoint& p) { return p.opacity < 1.0f; });
}

float TransferFunction::gradient_factor(double magnitude) const {
  const auto& g = gradient_opacity_;
  if (g.empty()) return 1.0f;
  if (magnitude <= g.front().magnitude) return g.front().opacity;
  if (magnitude >= g.back().magnitude) return g.back().opacity;
  const auto hi = std::upper_bound(g.begin(), g.end(), magnitude,
                                   [](double m, const GradientOpacityPoint& p) { return m < p.magnitude; });
  const GradientOpacityPoint& b = *hi;
  const GradientOpacityPoint& a = *(hi - 1);
  const double span = b.magnitude - a.magnitude;
  const double w = span > 0 ? (magnitude - a.magnitude) / span : 1.0;
  return static_cast<float>(a.opacity + (b.opacity - a.opacity) * w);
}

}  // namespace dasray
