#include <cmath>
#include <vector>

#include "../util/parallel.h"
#include "dasray/bspline.h"
#include "dasray/float_copy.h"

namespace dasray {
namespace {

// The cubic B-spline's one pole.
const double kPole = std::sqrt(3.0) - 2.0;

// c+[0] of the causal pass with the mirror boundary (Thévenaz et al. 2000, eq. 21/22): the
// z^k tail is cut where it drops under 1e-12 of the first term, else summed over the whole
// mirrored line.
double initial_causal(const double* c, std::int64_t n) {
  const double z = kPole;
  const std::int64_t horizon = static_cast<std::int64_t>(std::ceil(std::log(1e-12) / std::log(std::fabs(z))));
  if (horizon < n) {
    double sum = c[0], zn = z;
    for (std::int64_t k = 1; k < horizon; ++k, zn *= z) sum += zn * c[k];
    return sum;
  }
  double zn = z, z2n = std::pow(z, double(n - 1));
  double sum = c[0] + z2n * c[n - 1];
  z2n *= z2n / z;
  for (std::int64_t k = 1; k < n - 1; ++k, zn *= z, z2n /= z) sum += (zn + z2n) * c[k];
  return sum / (1.0 - zn * zn);
}

// One line, in place: gain, causal pass, anti-causal pass.
void prefilter_line(double* c, std::int64_t n) {
  if (n < 2) return;
  const double z = kPole, gain = (1.0 - z) * (1.0 - 1.0 / z);
  for (std::int64_t k = 0; k < n; ++k) c[k] *= gain;
  c[0] = initial_causal(c, n);
  for (std::int64_t k = 1; k < n; ++k) c[k] += z * c[k - 1];
  c[n - 1] = (z / (z * z - 1.0)) * (z * c[n - 2] + c[n - 1]);
  for (std::int64_t k = n - 2; k >= 0; --k) c[k] = z * (c[k + 1] - c[k]);
}

}  // namespace

Volume bspline_coefficients(const Volume& volume) {
  const Dims d = volume.dims();
  Volume out = float32_copy(volume);
  float* a = out.data<float>();
  const std::int64_t size[3] = {d.x, d.y, d.z};
  const std::int64_t stride[3] = {1, d.x, d.x * d.y};
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t len = size[axis];
    if (len < 2) continue;
    // The lines along `axis` start at the voxels whose `axis` index is 0: numbered here by
    // the other two indices, (u, w) with u the faster one.
    const int ua = axis == 0 ? 1 : 0, wa = axis == 2 ? 1 : 2;
    const std::int64_t lines = size[ua] * size[wa];
    parallel_ranges<std::int64_t>(0, lines, [&](std::int64_t lo, std::int64_t hi) {
      std::vector<double> line(static_cast<std::size_t>(len));
      for (std::int64_t l = lo; l < hi; ++l) {
        const std::int64_t start = (l % size[ua]) * stride[ua] + (l / size[ua]) * stride[wa];
        for (std::int64_t t = 0; t < len; ++t) line[t] = a[start + t * stride[axis]];
        prefilter_line(line.data(), len);
        for (std::int64_t t = 0; t < len; ++t) a[start + t * stride[axis]] = static_cast<float>(line[t]);
      }
    }, 0, std::int64_t(64));
  }
  out.update_range();
  return out;
}

}  // namespace dasray
