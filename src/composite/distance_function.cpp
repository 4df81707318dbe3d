// Distance functions (paper eq. 15-19) turned into depth weights in [low, high].
#include "dasray/distance_function.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "dasray/error.h"

namespace dasray {
namespace {

// Eq. 19 exactly as printed, with p = 1: the 1/30 sits inside the square root and in front of
// the second exponential (the textbook Ackley has 1/d inside both), so f(0) = e (1 - 1/30).
double ackley_as_printed(double r) {
  constexpr double kPi = std::numbers::pi;
  return -20.0 * std::exp(-0.2 * std::sqrt(r * r / 30.0)) - std::exp(std::cos(2.0 * kPi * r)) / 30.0 + 20.0 +
         std::numbers::e;
}

// max of the shifted eq. 19 on [0, 52]: it lies near r = 51.67, between grid points, so scan a
// 1e-3 grid and refine the best cell by golden-section search.
double ackley_max() {
  const auto f = [](double r) { return distance_function_value(DistanceFunction::f4, r); };
  constexpr double kStep = 1e-3;
  double best_r = 0, best_f = f(0);
  for (int i = 1; i <= 52000; ++i) {
    const double r = i * kStep;
    if (f(r) > best_f) {
      best_f = f(r);
      best_r = r;
    }
  }
  double a = std::max(0.0, best_r - kStep), b = std::min(kDistanceNormMax, best_r + kStep);
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 60; ++it) {
    const double c = b - ratio * (b - a), d = a + ratio * (b - a);
    if (f(c) > f(d))
      b = d;
    else
      a = c;
  }
  return std::max(best_f, f(0.5 * (a + b)));
}

}  // namespace

void validate_distance_params(const DistanceParams& params) {
  const auto check = [](const char* field, double v) {
    if (!(v >= 0.0 && v <= 1.0))
      throw Error(ErrorKind::argument, std::string("distance-") + field + " is " + std::to_string(v) +
                                           ", expected a value in [0, 1]");
  };
  check("k", params.k);
  check("high", params.high);
  check("low", params.low);
}

double distance_function_value(DistanceFunction fn, double norm) {
  constexpr double kPi = std::numbers::pi;
  switch (fn) {
    case DistanceFunction::none:
    case DistanceFunction::step:
      return 0.0;
    // Eq. 16: max over p = 1 sample.
    case DistanceFunction::f1:
      return norm;
    // Eq. 17 with i = p = 1 and the random[0, 1) term dropped (renders stay deterministic).
    case DistanceFunction::f2:
      return norm * norm * norm * norm;
    // Eq. 18 (Rastrigin) plus 10 so that min f3 = f3(0) = 0 as the paper states.
    case DistanceFunction::f3:
      return norm * norm - 10.0 * std::cos(2.0 * kPi * norm) + 10.0;
    // Eq. 19 as printed minus its value at 0, so that min f4 = f4(0) = 0.
    case DistanceFunction::f4:
      return ackley_as_printed(norm) - ackley_as_printed(0.0);
  }
  return 0.0;
}

double distance_function_max(DistanceFunction fn) {
  // f1, f2: increasing. f3 <= r^2 + 20 <= 52^2 for r <= 51.8 and increasing on [51.8, 52]
  // (f3' = 2r + 20 pi sin(2 pi r) > 103 - 63), so its max is f3(52) = 2704.
  static const double f4_max = ackley_max();
  switch (fn) {
    case DistanceFunction::none:
    case DistanceFunction::step:
      return 1.0;
    case DistanceFunction::f1:
      return kDistanceNormMax;
    case DistanceFunction::f2:
      return std::pow(kDistanceNormMax, 4);
    case DistanceFunction::f3:
      return kDistanceNormMax * kDistanceNormMax;
    case DistanceFunction::f4:
      return f4_max;
  }
  return 1.0;
}

float distance_weight(const DistanceParams& params, double s) {
  s = !(s > 0.0) ? 0.0 : std::min(s, 1.0);
  switch (params.fn) {
    case DistanceFunction::none:
      return 1.0f;
    case DistanceFunction::step:
      return static_cast<float>(s < params.k ? params.high : params.low);
    default:
      break;
  }
  // Closer is brighter, like depth cueing; clamp guards rounding at the far end.
  const double t =
      distance_function_value(params.fn, kDistanceNormMax * s) / distance_function_max(params.fn);
  const double w = params.high - (params.high - params.low) * std::clamp(t, 0.0, 1.0);
  return static_cast<float>(w);
}

}  // namespace dasray
