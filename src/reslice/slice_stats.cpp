// circle_stats() and default_slice_window(): what the viewer's slice panes measure and start with.
#include "dasray/slice_stats.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "dasray/error.h"

namespace dasray {

RegionStats circle_stats(const SliceImage& slice, Vec3 centre_mm, double radius_mm) {
  if (!(radius_mm >= 0) || !std::isfinite(radius_mm))
    throw Error(ErrorKind::argument, "ROI radius " + std::to_string(radius_mm) + " mm: expected >= 0");
  // The centre in pixel coordinates of the slice; only the rows and columns the circle covers
  // are visited.
  const Vec3 q = centre_mm - slice.origin_mm;
  const double cc = dot(q, slice.right) / slice.pixel_mm, cr = dot(q, slice.down) / slice.pixel_mm;
  const double rp = radius_mm / slice.pixel_mm;
  const int c0 = std::max(0, int(std::floor(cc - rp))), c1 = std::min(slice.width - 1, int(std::ceil(cc + rp)));
  const int r0 = std::max(0, int(std::floor(cr - rp))), r1 = std::min(slice.height - 1, int(std::ceil(cr + rp)));
  RegionStats s;
  // Two passes in double (mean, then squared deviations): exact for a uniform region.
  double sum = 0;
  s.min = INFINITY;
  s.max = -INFINITY;
  const auto inside = [&](int c, int r) { return (c - cc) * (c - cc) + (r - cr) * (r - cr) <= rp * rp + 1e-9; };
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const float v = slice.at(c, r);
      if (!inside(c, r) || std::isnan(v)) continue;
      ++s.count;
      sum += v;
      s.min = std::min(s.min, double(v));
      s.max = std::max(s.max, double(v));
    }
  if (s.count == 0) return RegionStats{};
  s.mean = sum / double(s.count);
  double squares = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const float v = slice.at(c, r);
      if (inside(c, r) && !std::isnan(v)) squares += (v - s.mean) * (v - s.mean);
    }
  s.sd = std::sqrt(squares / double(s.count));
  s.area_mm2 = double(s.count) * slice.pixel_mm * slice.pixel_mm;
  return s;
}

WindowLevel default_slice_window(const Volume& v, const MedicalInfo* info) {
  if (info && info->default_window && info->default_window->width > 0) return *info->default_window;
  if (v.value_min() <= -900 && v.value_max() >= 300) return {40, 400};
  const double width = v.value_max() > v.value_min() ? v.value_max() - v.value_min() : 1.0;
  return {v.value_min() + width / 2, width};
}

}  // namespace dasray
