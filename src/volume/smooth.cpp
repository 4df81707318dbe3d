#include "dasray/smooth.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "dasray/error.h"
#include "dasray/float_copy.h"

namespace dasray {

Volume gaussian_smoothed(const Volume& volume, double sigma_mm) {
  if (!(sigma_mm > 0) || !std::isfinite(sigma_mm))
    throw Error(ErrorKind::argument, "smoothing sigma " + std::to_string(sigma_mm) + ": expected a positive number of mm");
  const Dims d = volume.dims();
  Volume out = float32_copy(volume);
  float* a = out.data<float>();
  const std::int64_t n = d.voxel_count();
  std::vector<float> line, result;
  const std::int64_t size[3] = {d.x, d.y, d.z};
  const std::int64_t stride[3] = {1, d.x, d.x * d.y};
  const double finest = voxel_length_mm(volume);
  for (int axis = 0; axis < 3; ++axis) {
    // Only the thick axes: the in-plane detail is what the scan resolves; the terraces come
    // from the coarse slice spacing.
    if (volume.spacing_mm()[axis] < 1.25 * finest) continue;
    const double sigma = sigma_mm / volume.spacing_mm()[axis];
    if (sigma < 0.3 || size[axis] < 2) continue;
    const int radius = static_cast<int>(std::ceil(3 * sigma));
    std::vector<float> kernel(2 * radius + 1);
    double total = 0;
    for (int r = -radius; r <= radius; ++r) total += kernel[r + radius] = float(std::exp(-0.5 * r * r / (sigma * sigma)));
    for (float& k : kernel) k = float(k / total);
    const std::int64_t len = size[axis];
    line.resize(len);
    result.resize(len);
    // Every line along `axis`: its start is any voxel whose `axis` index is 0.
    for (std::int64_t start = 0; start < n; ++start) {
      if ((start / stride[axis]) % len != 0) continue;
      for (std::int64_t t = 0; t < len; ++t) line[t] = a[start + t * stride[axis]];
      for (std::int64_t t = 0; t < len; ++t) {
        float s = 0;
        for (int r = -radius; r <= radius; ++r) s += kernel[r + radius] * line[std::clamp<std::int64_t>(t + r, 0, len - 1)];
        result[t] = s;
      }
      for (std::int64_t t = 0; t < len; ++t) a[start + t * stride[axis]] = result[t];
    }
  }
  out.update_range();
  return out;
}

}  // namespace dasray
