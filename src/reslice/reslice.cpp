// reslice(): samples a plane (or a slab of parallel planes) of a volume on a square pixel grid.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "dasray/error.h"
#include "dasray/reslice.h"
#include "util/parallel.h"

namespace dasray {
namespace {

constexpr int kMaxSide = 16384;
// Grid bounds and "on a voxel centre" are decided with this tolerance (in pixels or voxels):
// positions computed in double carry rounding noise, and a plane along the voxel axes must
// land exactly on voxel centres to return the stored values.
constexpr double kSnap = 1e-4;

double snap(double x) {
  const double r = std::nearbyint(x);
  return std::fabs(x - r) < kSnap ? r : x;
}

// Spacing along each index axis and how far that axis leans out of the plane (|cos| to n).
struct AxisFit {
  double spacing[3];
  double lean[3];
};

AxisFit fit_axes(const Volume& volume, Vec3 n) {
  AxisFit f{};
  for (int a = 0; a < 3; ++a) {
    f.spacing[a] = volume.spacing_mm()[a];
    f.lean[a] = std::fabs(dot(volume.direction().column(a), n));
  }
  return f;
}

// The two axes leaning least out of the plane set the default pixel; the one leaning most,
// the slab's step along the normal.
double default_pixel_mm(const AxisFit& f) {
  int most = 0;
  for (int a = 1; a < 3; ++a)
    if (f.lean[a] > f.lean[most]) most = a;
  double px = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
    if (a != most) px = std::min(px, f.spacing[a]);
  return px;
}

double slab_step_mm(const AxisFit& f) {
  int most = 0;
  for (int a = 1; a < 3; ++a)
    if (f.lean[a] > f.lean[most]) most = a;
  return f.spacing[most];
}

struct Accumulator {
  SlabMode mode;
  double best = NAN, sum = 0;
  int count = 0;
  void add(float v) {
    if (count == 0) best = v;
    else if (mode == SlabMode::mip) best = std::max(best, double(v));
    else if (mode == SlabMode::minip) best = std::min(best, double(v));
    sum += v;
    ++count;
  }
  float result() const {
    if (count == 0) return NAN;
    return static_cast<float>(mode == SlabMode::mean ? sum / count : best);
  }
};

// A plane along the voxel axes whose pixels all land on voxel centres (the viewer's slice panes,
// `dasray slice --index`): pixel (c, r) of slab plane `o` is voxel base[o] + c * dc + r * dr.
struct VoxelLattice {
  std::vector<std::array<std::int64_t, 3>> base;  // per slab offset
  std::array<std::int64_t, 3> dc{}, dr{};
};

// The lattice when every pixel lands on a voxel centre (within kSnap), else nothing. Both filters
// return the voxel itself there (trilinear weights are exactly 0 and 1), so reading it directly
// gives the same values as sampling, bit for bit, several times faster.
template <class T>
std::optional<VoxelLattice> voxel_lattice(const Volume& volume, const std::vector<double>& offsets, Vec3 n,
                                          const SliceImage& out) {
  const Mat3 index_from_world = volume.direction().transposed();
  const Vec3 s = volume.spacing_mm(), origin = volume.origin_mm();
  const auto ijk_at = [&](double c, double r, double off) {
    const Vec3 w = out.origin_mm + out.right * (c * out.pixel_mm) + out.down * (r * out.pixel_mm);
    return div(index_from_world * (w + n * off - origin), s);
  };
  const auto integers = [](Vec3 v, std::array<std::int64_t, 3>* q) {
    for (int a = 0; a < 3; ++a) {
      const double r = std::nearbyint(v[a]);
      if (std::fabs(v[a] - r) >= kSnap) return false;
      (*q)[a] = static_cast<std::int64_t>(r);
    }
    return true;
  };
  VoxelLattice l;
  const Vec3 o = ijk_at(0, 0, 0);
  if (!integers(ijk_at(1, 0, 0) - o, &l.dc) || !integers(ijk_at(0, 1, 0) - o, &l.dr)) return std::nullopt;
  // The far corner too: no drift across the image.
  std::array<std::int64_t, 3> far{};
  if (!integers(ijk_at(out.width - 1, out.height - 1, 0), &far)) return std::nullopt;
  for (double off : offsets) {
    std::array<std::int64_t, 3> b{};
    if (!integers(ijk_at(0, 0, off), &b)) return std::nullopt;
    l.base.push_back(b);
  }
  if constexpr (std::is_floating_point_v<T>) {
    // A non-finite voxel makes trilinear's zero weights NaN: leave float volumes with one to it.
    const T* v = volume.data<T>();
    for (std::int64_t i = 0, n_voxels = volume.dims().voxel_count(); i < n_voxels; ++i)
      if (!std::isfinite(v[i])) return std::nullopt;
  }
  return l;
}

template <class T>
void copy_lattice(const Volume& volume, const ResliceParams& params, const VoxelLattice& l, SliceImage* out) {
  const GridView<T> grid(volume);
  const std::int64_t n[3] = {grid.nx, grid.ny, grid.nz};
  parallel_ranges(0, out->height, [&](int first_row, int last_row) {
    for (int r = first_row; r != last_row; ++r)
      for (int c = 0; c < out->width; ++c) {
        Accumulator acc{params.slab_mode};
        for (const auto& b : l.base) {
          std::int64_t q[3];
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            q[a] = b[a] + c * l.dc[a] + r * l.dr[a];
            inside = inside && q[a] >= 0 && q[a] < n[a];
          }
          if (inside) acc.add(static_cast<float>(grid.voxels[q[0] + grid.stride_y * q[1] + grid.stride_z * q[2]]));
        }
        out->values[std::size_t(r) * out->width + c] = acc.result();
      }
  });
}

template <class T>
void sample_rows(const Volume& volume, const ResliceParams& params, const std::vector<double>& offsets, Vec3 n,
                 SliceImage* out) {
  if (const auto lattice = voxel_lattice<T>(volume, offsets, n, *out)) return copy_lattice<T>(volume, params, *lattice, out);
  const GridView<T> grid(volume);
  const Mat3 index_from_world = volume.direction().transposed();
  const Vec3 s = volume.spacing_mm(), origin = volume.origin_mm();
  const Dims d = volume.dims();
  const Vec3 hi{d.x - 0.5 + kSnap, d.y - 0.5 + kSnap, d.z - 0.5 + kSnap};
  parallel_ranges(0, out->height, [&](int first_row, int last_row) {
    for (int r = first_row; r != last_row; ++r) {
      for (int c = 0; c < out->width; ++c) {
        const Vec3 w = out->origin_mm + out->right * (c * out->pixel_mm) + out->down * (r * out->pixel_mm);
        Accumulator acc{params.slab_mode};
        for (double off : offsets) {
          Vec3 ijk = div(index_from_world * (w + n * off - origin), s);
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            ijk[a] = snap(ijk[a]);
            inside = inside && ijk[a] >= -0.5 - kSnap && ijk[a] <= hi[a];
          }
          if (!inside) continue;
          const Vec3f p{float(ijk.x), float(ijk.y), float(ijk.z)};
          acc.add(params.filter == Filter::nearest ? sample_nearest(grid, p) : sample_trilinear(grid, p));
        }
        out->values[std::size_t(r) * out->width + c] = acc.result();
      }
    }
  });
}

}  // namespace

SliceImage reslice(const Volume& volume, const SlicePlane& plane, const ResliceParams& params) {
  if (volume.bytes().empty()) throw Error(ErrorKind::argument, "cannot reslice an empty volume");
  if (params.filter == Filter::cubic)
    throw Error(ErrorKind::unsupported, "slice: --filter cubic renders in 3D only (slices are nearest or trilinear)");
  const Vec3 right = normalize(plane.right), down = normalize(plane.down);
  const Vec3 n = normalize(cross(right, down));
  if (!(length(n) > 0.5) || std::fabs(dot(right, down)) > 1e-6)
    throw Error(ErrorKind::argument, "slice plane: right and down must be orthogonal, non-zero vectors");
  const AxisFit fit = fit_axes(volume, n);
  const double px = params.pixel_mm > 0 ? params.pixel_mm : default_pixel_mm(fit);
  if (!(px > 0) || !std::isfinite(px) || params.pixel_mm < 0)
    throw Error(ErrorKind::argument, "slice pixel size " + std::to_string(params.pixel_mm) + " mm: expected > 0");
  if (!(params.slab_mm >= 0) || !std::isfinite(params.slab_mm))
    throw Error(ErrorKind::argument, "slab thickness " + std::to_string(params.slab_mm) + " mm: expected >= 0");

  // The volume's box corners, projected onto the image axes, bound the grid; the grid is
  // anchored to voxel (0,0,0) so that aligned planes hit voxel centres.
  const Dims d = volume.dims();
  auto world = [&](Vec3 ijk) { return volume.origin_mm() + volume.direction() * mul(ijk, volume.spacing_mm()); };
  const Vec3 anchor = world({0, 0, 0}) - plane.point;
  const double au = dot(anchor, right), av = dot(anchor, down);
  double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY, nmin = INFINITY, nmax = -INFINITY;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 ijk{corner & 1 ? d.x - 0.5 : -0.5, corner & 2 ? d.y - 0.5 : -0.5, corner & 4 ? d.z - 0.5 : -0.5};
    const Vec3 q = world(ijk) - plane.point;
    umin = std::min(umin, dot(q, right)), umax = std::max(umax, dot(q, right));
    vmin = std::min(vmin, dot(q, down)), vmax = std::max(vmax, dot(q, down));
    nmin = std::min(nmin, dot(q, n)), nmax = std::max(nmax, dot(q, n));
  }
  const double half = params.slab_mm / 2;
  if (nmin > half + 1e-6 || nmax < -half - 1e-6)
    throw Error(ErrorKind::argument, "slice plane misses the volume (it lies " +
                                         std::to_string(nmin > 0 ? nmin : -nmax) + " mm outside the box)");
  const double c0 = std::ceil((umin - au) / px - kSnap), c1 = std::floor((umax - au) / px + kSnap);
  const double r0 = std::ceil((vmin - av) / px - kSnap), r1 = std::floor((vmax - av) / px + kSnap);
  if (c1 < c0 || r1 < r0 || c1 - c0 + 1 > kMaxSide || r1 - r0 + 1 > kMaxSide)
    throw Error(ErrorKind::argument, "slice of " + std::to_string(c1 - c0 + 1) + "x" + std::to_string(r1 - r0 + 1) +
                                         " pixels at " + std::to_string(px) + " mm: expected 1.." +
                                         std::to_string(kMaxSide) + " per side");

  std::vector<double> offsets{0.0};
  if (params.slab_mm > 0) {
    const double step = slab_step_mm(fit);
    const int m = static_cast<int>(std::floor(half / step + kSnap));
    offsets.clear();
    for (int i = -m; i <= m; ++i) offsets.push_back(i * step);
  }

  SliceImage out;
  out.width = static_cast<int>(c1 - c0 + 1);
  out.height = static_cast<int>(r1 - r0 + 1);
  out.pixel_mm = px;
  out.right = right;
  out.down = down;
  out.origin_mm = plane.point + right * (au + c0 * px) + down * (av + r0 * px);
  out.slab_planes = static_cast<int>(offsets.size());
  out.values.assign(std::size_t(out.width) * out.height, NAN);
  visit_scalar(volume.type(), [&](auto tag) { sample_rows<decltype(tag)>(volume, params, offsets, n, &out); });
  return out;
}

Image8 window_level(const SliceImage& slice, double window, double level) {
  if (!(window > 0) || !std::isfinite(window) || !std::isfinite(level))
    throw Error(ErrorKind::argument, "window " + std::to_string(window) + ": expected a positive width");
  Image8 img{slice.width, slice.height, 1, std::vector<std::uint8_t>(slice.values.size(), 0)};
  const double lo = level - window / 2;
  for (std::size_t i = 0; i < slice.values.size(); ++i) {
    const double v = slice.values[i];
    if (std::isnan(v)) continue;
    const double g = std::clamp((v - lo) / window, 0.0, 1.0);
    img.pixels[i] = static_cast<std::uint8_t>(std::lround(g * 255.0));
  }
  return img;
}

}  // namespace dasray
