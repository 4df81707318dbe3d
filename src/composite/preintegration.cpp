#include "dasray/preintegration.h"

#include <cmath>

namespace dasray {

PreintegrationTable::PreintegrationTable(const TfTable& table) : table_(&table) {
  const std::size_t n = table.entries.size();
  prefix_.assign(4 * (n + 1), 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    const Rgba& e = table.entries[j];
    const double s = e.a;
    prefix_[4 * (j + 1) + 0] = prefix_[4 * j + 0] + s * e.r;
    prefix_[4 * (j + 1) + 1] = prefix_[4 * j + 1] + s * e.g;
    prefix_[4 * (j + 1) + 2] = prefix_[4 * j + 2] + s * e.b;
    prefix_[4 * (j + 1) + 3] = prefix_[4 * j + 3] + s;
  }
}

void PreintegrationTable::integrals(double x, double out[4]) const {
  const std::size_t n = table_->entries.size();
  // Entry j covers [j - 1/2, j + 1/2); the end entries extend to infinity (index() clamps).
  double u = x + 0.5;  // coordinate from the first edge
  std::size_t j;
  if (u < 0) j = 0;
  else if (u >= double(n)) j = n - 1;
  else j = static_cast<std::size_t>(u);
  const Rgba& e = table_->entries[j];
  const double s = e.a, rest = u - double(j);
  out[0] = prefix_[4 * j + 0] + s * e.r * rest;
  out[1] = prefix_[4 * j + 1] + s * e.g * rest;
  out[2] = prefix_[4 * j + 2] + s * e.b * rest;
  out[3] = prefix_[4 * j + 3] + s * rest;
}

SegmentClass PreintegrationTable::segment(float vf, float vb) const {
  const std::uint32_t jf = table_->index(vf), jb = table_->index(vb);
  // One entry along the whole chord: that entry, exactly (the constant-segment case).
  if (jf == jb) return table_->entries[jf];
  const double xf = double((vf - table_->value_lo) * table_->scale);
  const double xb = double((vb - table_->value_lo) * table_->scale);
  double a[4], b[4];
  integrals(xf, a);
  integrals(xb, b);
  const double dx = xb - xf;
  const double dsigma = b[3] - a[3];
  SegmentClass c;
  c.a = float(dsigma / dx);
  if (!(c.a > 0.0f)) return {0, 0, 0, 0};
  c.r = float((b[0] - a[0]) / dsigma);
  c.g = float((b[1] - a[1]) / dsigma);
  c.b = float((b[2] - a[2]) / dsigma);
  return c;
}

double segment_colour_error_weight(double tau) {
  if (!(tau > 1e-9)) return 0.0;
  const double mean = -std::expm1(-tau) / tau;  // (1 - e^-tau) / tau, in (0, 1)
  const double u_star = -std::log(mean);         // where exp(-u) falls below the mean
  // The weight is positive on [0, u*] and integrates to zero, so |w| integrates to twice that.
  return 2.0 * (-std::expm1(-u_star) - u_star * mean);
}

}  // namespace dasray
