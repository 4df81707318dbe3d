#include "dasray/preintegration.h"

#include <cmath>

namespace dasray {

PreintegrationTable::PreintegrationTable(const TfTable& table) : table_(&table) {
  const std::size_t n = table.entries.size();
  lanes_.assign(kStride * n, 0.0f);
  double prefix[4] = {0, 0, 0, 0};  // up to the lower edge of entry j, summed in double
  for (std::size_t j = 0; j < n; ++j) {
    const Rgba& e = table.entries[j];
    const float weighted[4] = {e.a * e.r, e.a * e.g, e.a * e.b, e.a};
    float* out = &lanes_[kStride * j];
    for (int c = 0; c < 4; ++c) {
      const float hi = float(prefix[c]);
      out[c] = hi;
      out[4 + c] = float(prefix[c] - double(hi));
      out[8 + c] = weighted[c];
      prefix[c] += double(weighted[c]);
    }
  }
}

double segment_colour_error_weight(double tau) {
  if (!(tau > 1e-9)) return 0.0;
  const double mean = -std::expm1(-tau) / tau;  // (1 - e^-tau) / tau, in (0, 1)
  const double u_star = -std::log(mean);         // where exp(-u) falls below the mean
  // The weight is positive on [0, u*] and integrates to zero, so |w| integrates to twice that.
  return 2.0 * (-std::expm1(-u_star) - u_star * mean);
}

}  // namespace dasray
