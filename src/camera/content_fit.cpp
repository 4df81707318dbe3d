// Framing to the content: the box of the macrocells the transfer function makes visible, and a
// camera whose sphere makes that box fill a given share of the frame from the chosen view.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "dasray/first_picture.h"

namespace dasray {
namespace {

Vec3 world_of(const Volume& volume, Vec3 p_index) {
  return volume.origin_mm() + volume.direction() * mul(p_index, volume.spacing_mm());
}

}  // namespace

Box crop_index_box(const Volume& volume, const std::optional<CropBox>& crop) {
  Box box = index_box(volume);
  if (!crop) return box;
  const double lo[3] = {crop->x0 - 0.5, crop->y0 - 0.5, crop->z0 - 0.5};
  const double hi[3] = {crop->x1 + 0.5, crop->y1 + 0.5, crop->z1 + 0.5};
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = std::max(box.lo[a], lo[a]);
    box.hi[a] = std::min(box.hi[a], hi[a]);
  }
  return box;
}

std::optional<Box> visible_index_box(const Volume& volume, const MacrocellGrid& cells, const TransferFunction& tf,
                                     RenderMode mode, double isovalue, const std::optional<CropBox>& crop,
                                     std::vector<Vec3>* points, std::size_t max_points) {
  const bool iso = mode == RenderMode::iso || mode == RenderMode::das_iso;
  const double t = std::isnan(isovalue) ? tf.first_opaque_value() : isovalue;
  // Which values are visible: above the isovalue (iso modes), above 4 % of the MIP window, or
  // with at least 10 % of the TF's largest opacity (composite; a faint fringe, which renders
  // nearly black, does not count).
  std::vector<std::uint8_t> visible(cells.cell_count(), 0);
  float max_opacity = 0;
  for (const TfPoint& point : tf.points()) max_opacity = std::max(max_opacity, point.color.a);
  auto value_visible = [&](double v) {
    if (iso) return v > t;
    if (mode == RenderMode::mip) return v > tf.value_lo() + 0.04 * (tf.value_hi() - tf.value_lo());
    return tf.evaluate(v).a >= 0.10f * max_opacity && max_opacity > 0;
  };
  // Cells first (their range says whether any voxel can be visible), then the voxels of those
  // cells, so the box is exact to the voxel at the cost of the occupied cells only.
  const TfTable table = TfTable::build(tf, volume.value_min(), volume.value_max());
  const CellOccupancy occupancy(cells, table, SkipRule{!iso, iso, float(t)});
  for (std::size_t i = 0; i < visible.size(); ++i) {
    const MacrocellGrid::Range r = cells.ranges()[i];
    visible[i] = mode == RenderMode::mip ? value_visible(r.hi) : (iso ? r.hi > t : occupancy.occupied(i));
  }
  const Box limit = crop_index_box(volume, crop);
  const Dims d = volume.dims();
  std::int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max<std::int64_t>(0, std::int64_t(std::ceil(limit.lo[a])));
    hi[a] = std::min<std::int64_t>((a == 0 ? d.x : a == 1 ? d.y : d.z) - 1, std::int64_t(std::floor(limit.hi[a])));
    if (hi[a] < lo[a]) return std::nullopt;
  }
  // Per-axis counts of visible voxels, to trim the 0.1 % outermost on each side (noise specks).
  std::vector<double> count[3] = {std::vector<double>(d.x, 0), std::vector<double>(d.y, 0), std::vector<double>(d.z, 0)};
  double total = 0;
  constexpr int n = MacrocellGrid::kCellSize;
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* voxels = volume.data<T>();
    for (int cz = 0; cz < cells.cells_z(); ++cz)
      for (int cy = 0; cy < cells.cells_y(); ++cy)
        for (int cx = 0; cx < cells.cells_x(); ++cx) {
          if (!visible[cells.index(cx, cy, cz)]) continue;
          for (std::int64_t k = std::max<std::int64_t>(lo[2], n * cz); k <= std::min<std::int64_t>(hi[2], n * cz + n - 1); ++k)
            for (std::int64_t j = std::max<std::int64_t>(lo[1], n * cy); j <= std::min<std::int64_t>(hi[1], n * cy + n - 1); ++j)
              for (std::int64_t i = std::max<std::int64_t>(lo[0], n * cx); i <= std::min<std::int64_t>(hi[0], n * cx + n - 1); ++i)
                if (value_visible(double(voxels[volume.index(i, j, k)]))) {
                  count[0][i] += 1, count[1][j] += 1, count[2][k] += 1;
                  total += 1;
                }
        }
  });
  if (total == 0) return std::nullopt;
  Box box;
  for (int a = 0; a < 3; ++a) {
    const double cut = 0.001 * total;
    double seen = 0;
    std::size_t first = 0, last = count[a].size() - 1;
    for (; first < count[a].size(); ++first)
      if ((seen += count[a][first]) > cut) break;
    seen = 0;
    for (; last > first; --last)
      if ((seen += count[a][last]) > cut) break;
    box.lo[a] = double(first) - 0.5;
    box.hi[a] = double(last) + 0.5;
  }
  if (points) {
    // A second pass over the occupied cells inside the box, every `stride`-th visible voxel.
    points->clear();
    const std::int64_t stride = std::max<std::int64_t>(1, std::int64_t(total / double(max_points)) + 1);
    std::int64_t seen = 0;
    visit_scalar(volume.type(), [&](auto tag) {
      using T = decltype(tag);
      const T* voxels = volume.data<T>();
      for (std::int64_t k = std::int64_t(box.lo.z + 0.5); k <= std::int64_t(box.hi.z - 0.5); ++k)
        for (std::int64_t j = std::int64_t(box.lo.y + 0.5); j <= std::int64_t(box.hi.y - 0.5); ++j)
          for (std::int64_t i = std::int64_t(box.lo.x + 0.5); i <= std::int64_t(box.hi.x - 0.5); ++i) {
            if (!visible[cells.index(int(i / n), int(j / n), int(k / n))]) {
              i = (i / n) * n + n - 1;  // jump to the cell's last voxel on this row
              continue;
            }
            if (value_visible(double(voxels[volume.index(i, j, k)])) && seen++ % stride == 0)
              points->push_back({double(i), double(j), double(k)});
          }
    });
  }
  return box;
}

CameraParams fit_camera_to_points(const CameraParams& params, const Volume& volume, const std::vector<Vec3>& points,
                                  int width, int height, double fill) {
  if (points.empty()) return params;
  Box bounds{points.front(), points.front()};
  for (const Vec3& p : points)
    for (int a = 0; a < 3; ++a) bounds.lo[a] = std::min(bounds.lo[a], p[a]), bounds.hi[a] = std::max(bounds.hi[a], p[a]);
  CameraParams out = params;
  const Vec3 center = world_of(volume, (bounds.lo + bounds.hi) * 0.5);
  // The view's axes do not depend on the sphere: take them from a unit camera.
  CameraParams unit = params;
  unit.fit_radius_mm = 0;
  unit.zoom = 1;
  unit.pan_x = unit.pan_y = 0;
  const Camera axes(unit, center, 1.0, width, height);
  const double aspect = double(width) / double(height);
  const double half_fov = params.fov_deg * std::numbers::pi / 360.0;
  const double tan_h = std::tan(half_fov), tan_w = tan_h * aspect;
  // Half a voxel's world diagonal: each point stands for a voxel, not a dot.
  const double pad = 0.5 * length(volume.spacing_mm());
  double up = 0, right = 0, depth = 0, distance = 0;
  for (const Vec3& p : points) {
    const Vec3 q = world_of(volume, p) - center;
    const double u = std::fabs(dot(q, axes.up())) + pad, r = std::fabs(dot(q, axes.right())) + pad;
    const double toward = -dot(q, axes.forward());
    up = std::max(up, u), right = std::max(right, r), depth = std::max(depth, std::fabs(toward) + pad);
    distance = std::max({distance, toward + u / (fill * tan_h), toward + r / (fill * tan_w)});
  }
  const double radius = params.orthographic ? std::max(up, right / aspect) / fill
                                            : std::max(distance, 1.5 * depth) * std::sin(half_fov);
  out.fit_center_mm = center;
  out.fit_radius_mm = std::max(radius, 1e-6);
  return out;
}

CameraParams fit_camera_to_box(const CameraParams& params, const Volume& volume, const Box& b, int width, int height,
                               double fill) {
  // The box's eight corners, less the half voxel fit_camera_to_points adds back around each point.
  std::vector<Vec3> corners;
  for (int corner = 0; corner < 8; ++corner)
    corners.push_back({corner & 1 ? b.hi.x - 0.5 : b.lo.x + 0.5, corner & 2 ? b.hi.y - 0.5 : b.lo.y + 0.5,
                       corner & 4 ? b.hi.z - 0.5 : b.lo.z + 0.5});
  return fit_camera_to_points(params, volume, corners, width, height, fill);
}

bool too_few_slices_to_shade(const Volume& volume, std::string* why) {
  const Dims d = volume.dims();
  const std::int64_t fewest = std::min({d.x, d.y, d.z});
  if (fewest >= 8) return false;
  if (why)
    *why = "only " + std::to_string(fewest) + " voxels along one axis: shading off (central differences across so few "
           "slices, and the clamped half-voxel border, give meaningless normals)";
  return true;
}

CameraParams default_view_for_shape(const Volume& volume, CameraParams params, std::string* why) {
  const Dims d = volume.dims();
  const Vec3 edge = mul(Vec3{double(d.x), double(d.y), double(d.z)}, volume.spacing_mm());
  // World extent along L, P, S of the volume's box.
  Vec3 world{0, 0, 0};
  const Mat3& m = volume.direction();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) world[i] += std::fabs(m.m[i][j]) * edge[j];
  int thin = 0;
  for (int a = 1; a < 3; ++a)
    if (world[a] < world[thin]) thin = a;
  double middle = 0;
  for (int a = 0; a < 3; ++a)
    if (a != thin) middle = middle == 0 ? world[a] : std::min(middle, world[a]);
  if (!(world[thin] * 4 < middle)) return params;
  static const char* names[3] = {"left-right", "anterior-posterior", "superior-inferior"};
  if (thin == 0) params.azimuth_deg = 90;       // from the patient's left
  else if (thin == 2) params.elevation_deg = 90;  // from above
  if (why)
    *why = std::string("the scan is thin along ") + names[thin] + " (" + number_text(std::round(world[thin] * 10) / 10) +
           " mm against " + number_text(std::round(middle * 10) / 10) + " mm): viewed along that axis";
  return params;
}

}  // namespace dasray
