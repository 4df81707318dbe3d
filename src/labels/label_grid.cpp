// Label maps sampled by world position: the nearest voxel of the label grid to a point, and a
// whole label map carried onto another grid (the scan's) that way.
#include <cmath>

#include "dasray/error.h"
#include "dasray/label_map.h"

namespace dasray {
namespace {

// Index-space position of world point p in `v` (continuous: voxel centres at integers).
Vec3 index_of_world(const Volume& v, Vec3 p) {
  return div(v.direction().transposed() * (p - v.origin_mm()), v.spacing_mm());
}

// Nearest voxel index along one axis, or -1 outside [-0.5, n - 0.5).
std::int64_t nearest(double x, std::int64_t n) {
  const double r = std::floor(x + 0.5);
  return r >= 0 && r < double(n) ? std::int64_t(r) : -1;
}

bool same_grid(const Volume& a, const Volume& b) {
  if (!(a.dims() == b.dims())) return false;
  const Vec3 ds = a.spacing_mm() - b.spacing_mm(), dor = a.origin_mm() - b.origin_mm();
  const double tol = 1e-4 * voxel_length_mm(a);
  bool same = std::fabs(ds.x) + std::fabs(ds.y) + std::fabs(ds.z) < tol && length(dor) < tol;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) same = same && std::fabs(a.direction().m[i][j] - b.direction().m[i][j]) < 1e-6;
  return same;
}

}  // namespace

void check_label_values(const Volume& labels, const std::string& what) {
  visit_scalar(labels.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* v = labels.data<T>();
    const std::int64_t n = labels.dims().voxel_count();
    for (std::int64_t i = 0; i < n; ++i) {
      const double x = double(v[i]);
      if (!(x >= 0 && x <= 65535 && x == std::floor(x)))
        throw Error(ErrorKind::format, what + ": voxel " + std::to_string(i) + " holds " + std::to_string(x) +
                                           ": expected integer labels 0..65535");
    }
  });
}

int label_at_world(const Volume& labels, Vec3 p_world) {
  const Vec3 q = index_of_world(labels, p_world);
  const Dims d = labels.dims();
  const std::int64_t i = nearest(q.x, d.x), j = nearest(q.y, d.y), k = nearest(q.z, d.z);
  if (i < 0 || j < 0 || k < 0) return 0;
  return int(labels.value_at(i, j, k));
}

Volume labels_on_grid(const Volume& labels, const Volume& target) {
  Volume out(target.dims(), ScalarType::uint16, target.spacing_mm(), target.origin_mm());
  out.set_direction(target.direction());
  std::uint16_t* dst = out.data<std::uint16_t>();
  const Dims d = target.dims(), ld = labels.dims();
  const bool copy = same_grid(labels, target);
  // Label index of target voxel (i, j, k) = base + i * ax + j * ay + k * az (an affine map).
  const Vec3 base = index_of_world(labels, target.origin_mm());
  const auto axis = [&](int a) {
    Vec3 step{0, 0, 0};
    step[a] = target.spacing_mm()[a];
    return index_of_world(labels, target.origin_mm() + target.direction() * step) - base;
  };
  const Vec3 ax = axis(0), ay = axis(1), az = axis(2);
  visit_scalar(labels.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* src = labels.data<T>();
    std::size_t n = 0;
    for (std::int64_t k = 0; k < d.z; ++k)
      for (std::int64_t j = 0; j < d.y; ++j)
        for (std::int64_t i = 0; i < d.x; ++i, ++n) {
          if (copy) {
            dst[n] = static_cast<std::uint16_t>(src[n]);
            continue;
          }
          const Vec3 q = base + ax * double(i) + ay * double(j) + az * double(k);
          const std::int64_t li = nearest(q.x, ld.x), lj = nearest(q.y, ld.y), lk = nearest(q.z, ld.z);
          dst[n] = li < 0 || lj < 0 || lk < 0 ? 0 : static_cast<std::uint16_t>(src[labels.index(li, lj, lk)]);
        }
  });
  out.update_range();
  return out;
}

}  // namespace dasray
