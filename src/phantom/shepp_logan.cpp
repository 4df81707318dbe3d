// The 3D Shepp–Logan head phantom: ten ellipsoids, rasterised one x-row at a time by solving
// each ellipsoid's quadratic for the row's inside interval.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "dasray/phantom.h"
#include "util/parallel.h"

namespace dasray {
namespace {

constexpr int kMaxSheppLoganSize = 1024;
constexpr std::int16_t kAirHu = -1000;  // density 0

// One row of the Kak & Slaney table as laid out in M. Schabel's phantom3d.m: additive density,
// semi-axes, centre (phantom units, [-1, 1]^3) and ZXZ Euler angles in degrees.
struct EllipsoidSpec {
  double density;
  double a, b, c;
  double x0, y0, z0;
  double phi_deg, theta_deg, psi_deg;
};

// Kak & Slaney, "Principles of Computerized Tomographic Imaging" (1988), with the original
// densities (phantom3d.m's "modified" table rescales them for contrast; we want CT-like HU).
constexpr std::array<EllipsoidSpec, 10> kKakSlaney = {{
    {2.00, .6900, .920, .810, 0, 0, 0, 0, 0, 0},
    {-.98, .6624, .874, .780, 0, -.0184, 0, 0, 0, 0},
    {-.02, .1100, .310, .220, .22, 0, 0, -18, 0, 10},
    {-.02, .1600, .410, .280, -.22, 0, 0, 18, 0, 10},
    {0.01, .2100, .250, .410, 0, .35, -.15, 0, 0, 0},
    {0.01, .0460, .046, .050, 0, .1, .25, 0, 0, 0},
    {0.01, .0460, .046, .050, 0, -.1, .25, 0, 0, 0},
    {0.01, .0460, .023, .050, -.08, -.605, 0, 0, 0, 0},
    {0.01, .0230, .023, .020, 0, -.606, 0, 0, 0, 0},
    {0.01, .0230, .046, .020, .06, -.605, 0, 0, 0, 0},
}};

// An ellipsoid ready for row solves. With q = body_from_phantom * (p - centre), a point is
// inside when sum((q_m / semi_m)^2) <= 1 (inclusive, as in phantom3d.m).
struct Ellipsoid {
  Mat3 scaled_body_from_phantom;  // rows divided by the semi-axes, so inside is |q'|^2 <= 1
  Vec3 centre;
  std::int16_t hu_delta;  // 1000 * density: HU sums stay exact integers
};

// phantom3d.m's ZXZ Euler matrix. Unlike phantom3d.m, which also rotates the centre, we rotate
// about the ellipsoid's own centre so each one sits at the (x0, y0, z0) its table states.
Mat3 euler_zxz(double phi_deg, double theta_deg, double psi_deg) {
  const double to_rad = std::numbers::pi / 180;
  const double cphi = std::cos(phi_deg * to_rad), sphi = std::sin(phi_deg * to_rad);
  const double cth = std::cos(theta_deg * to_rad), sth = std::sin(theta_deg * to_rad);
  const double cpsi = std::cos(psi_deg * to_rad), spsi = std::sin(psi_deg * to_rad);
  Mat3 r;
  r.m[0][0] = cpsi * cphi - cth * sphi * spsi;
  r.m[0][1] = cpsi * sphi + cth * cphi * spsi;
  r.m[0][2] = spsi * sth;
  r.m[1][0] = -spsi * cphi - cth * sphi * cpsi;
  r.m[1][1] = -spsi * sphi + cth * cphi * cpsi;
  r.m[1][2] = cpsi * sth;
  r.m[2][0] = sth * sphi;
  r.m[2][1] = -sth * cphi;
  r.m[2][2] = cth;
  return r;
}

Ellipsoid make_ellipsoid(const EllipsoidSpec& spec) {
  Mat3 scaled = euler_zxz(spec.phi_deg, spec.theta_deg, spec.psi_deg);
  const double semi[3] = {spec.a, spec.b, spec.c};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) scaled.m[row][col] /= semi[row];
  return {scaled, {spec.x0, spec.y0, spec.z0},
          static_cast<std::int16_t>(std::lround(1000 * spec.density))};
}

// Phantom coordinate of grid index i: (2i - (n-1)) / (n-1) equals -1 + 2i/(n-1), but is exactly
// antisymmetric in floating point, so mirror-symmetric ellipsoids rasterise symmetrically.
double grid_coord(std::int64_t i, std::int64_t n) {
  return static_cast<double>(2 * i - (n - 1)) / static_cast<double>(n - 1);
}

// The ellipsoid restricted to the row (y, z): inside when |u t + w|^2 <= 1, t = x - centre.x.
struct RowQuadratic {
  Vec3 u, w;
  double centre_x;
  bool contains(double x) const {
    const Vec3 q = u * (x - centre_x) + w;
    return dot(q, q) <= 1;
  }
};

RowQuadratic row_quadratic(const Ellipsoid& e, double y, double z) {
  const Mat3& r = e.scaled_body_from_phantom;
  const double dy = y - e.centre.y, dz = z - e.centre.z;
  return {r.column(0), r.column(1) * dy + r.column(2) * dz, e.centre.x};
}

struct IndexRange {
  std::int64_t lo = 0, hi = -1;  // inclusive; empty when lo > hi
};

// Voxel indices of the row inside the ellipsoid. The roots give the interval; each end is
// then nudged by the direct test so rounding in the solve never adds or drops a boundary voxel.
IndexRange row_interval(const RowQuadratic& quad, std::int64_t n) {
  const double a = dot(quad.u, quad.u), half_b = dot(quad.u, quad.w), c = dot(quad.w, quad.w) - 1;
  const double disc = half_b * half_b - a * c;
  if (disc < 0) return {};
  const double root = std::sqrt(disc);
  const double x_lo = quad.centre_x + (-half_b - root) / a, x_hi = quad.centre_x + (-half_b + root) / a;
  const double to_index = 0.5 * static_cast<double>(n - 1);
  const double last = static_cast<double>(n - 1);
  IndexRange range{static_cast<std::int64_t>(std::clamp(std::ceil((x_lo + 1) * to_index), 0.0, last + 1)),
                   static_cast<std::int64_t>(std::clamp(std::floor((x_hi + 1) * to_index), -1.0, last))};
  auto inside = [&](std::int64_t i) { return quad.contains(grid_coord(i, n)); };
  while (range.lo <= range.hi && !inside(range.lo)) ++range.lo;
  while (range.hi >= range.lo && !inside(range.hi)) --range.hi;
  if (range.lo > range.hi) return {};
  while (range.lo > 0 && inside(range.lo - 1)) --range.lo;
  while (range.hi < n - 1 && inside(range.hi + 1)) ++range.hi;
  return range;
}

// Fills one x-row at phantom (y, z) with air, then adds each ellipsoid's HU over its interval.
void rasterise_row(const std::array<Ellipsoid, kKakSlaney.size()>& ellipsoids, double y, double z,
                   std::int64_t n, std::int16_t* row) {
  std::fill(row, row + n, kAirHu);
  for (const Ellipsoid& e : ellipsoids) {
    const IndexRange range = row_interval(row_quadratic(e, y, z), n);
    for (std::int64_t i = range.lo; i <= range.hi; ++i) row[i] = static_cast<std::int16_t>(row[i] + e.hu_delta);
  }
}

}  // namespace

// Index (i, j, k) maps to phantom (x, -y, z): phantom +y (thick frontal bone, the x0 = .35
// ellipsoid) is anterior, which is -y in the LPS world, and +z is superior. The origin puts the
// grid centre at world (0, 0, 0) mm.
Volume make_shepp_logan(int n) {
  if (n < 2 || n > kMaxSheppLoganSize)
    throw Error(ErrorKind::argument, "shepp-logan size " + std::to_string(n) + ": expected 2 to " +
                                         std::to_string(kMaxSheppLoganSize) + " voxels per side");
  const std::int64_t size = n;
  const double half_extent_mm = 0.5 * static_cast<double>(size - 1);
  Volume volume({size, size, size}, ScalarType::int16, {1, 1, 1},
                {-half_extent_mm, -half_extent_mm, -half_extent_mm});

  std::array<Ellipsoid, kKakSlaney.size()> ellipsoids;
  std::transform(kKakSlaney.begin(), kKakSlaney.end(), ellipsoids.begin(), make_ellipsoid);

  std::int16_t* voxels = volume.data<std::int16_t>();
  parallel_for_each(std::int64_t(0), size, [&](std::int64_t k) {
    for (std::int64_t j = 0; j < size; ++j)
      rasterise_row(ellipsoids, -grid_coord(j, size), grid_coord(k, size), size, voxels + volume.index(0, j, k));
  });
  volume.update_range();
  return volume;
}

Volume make_shepp_logan_box(int n, const VoxelBox& box) {
  if (n < 2 || n > kMaxSheppLoganSize)
    throw Error(ErrorKind::argument, "shepp-logan size " + std::to_string(n) + ": expected 2 to " +
                                         std::to_string(kMaxSheppLoganSize) + " voxels per side");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > n || box.lo[a] >= box.hi[a])
      throw Error(ErrorKind::argument, "shepp-logan box: expected a non-empty box inside the " + std::to_string(n) + "^3 grid");
  const std::int64_t size = n;
  const double half_extent_mm = 0.5 * static_cast<double>(size - 1);
  Volume volume({box.extent(0), box.extent(1), box.extent(2)}, ScalarType::int16, {1, 1, 1},
                {double(box.lo[0]) - half_extent_mm, double(box.lo[1]) - half_extent_mm, double(box.lo[2]) - half_extent_mm});
  std::array<Ellipsoid, kKakSlaney.size()> ellipsoids;
  std::transform(kKakSlaney.begin(), kKakSlaney.end(), ellipsoids.begin(), make_ellipsoid);
  // Whole rows are rasterised (the interval solve is per row) and the box's part kept.
  parallel_ranges(box.lo[2], box.hi[2], [&](std::int64_t first_k, std::int64_t last_k) {
    std::vector<std::int16_t> row(static_cast<std::size_t>(size));
    for (std::int64_t k = first_k; k < last_k; ++k)
      for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
        rasterise_row(ellipsoids, -grid_coord(j, size), grid_coord(k, size), size, row.data());
        std::copy(row.begin() + box.lo[0], row.begin() + box.hi[0],
                  volume.data<std::int16_t>() + volume.index(0, j - box.lo[1], k - box.lo[2]));
      }
  });
  volume.update_range();
  return volume;
}

}  // namespace dasray
