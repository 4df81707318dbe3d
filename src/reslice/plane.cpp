// Slice planes in patient space with the radiological display conventions (reslice.h).
#include <cmath>

#include "dasray/error.h"
#include "dasray/reslice.h"

namespace dasray {
namespace {

// The standard planes: image right, image down, and the axis a position measures along.
struct Frame {
  Vec3 right, down, axis;
};
constexpr Frame kAxial{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};      // from the feet: R on the left, A on top
constexpr Frame kCoronal{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};   // from the front: R on the left, S on top
constexpr Frame kSagittal{{0, 1, 0}, {0, 0, -1}, {1, 0, 0}};  // from the left: A on the left, S on top

// The volume index axis (0, 1, 2) whose world direction is most nearly parallel to `axis`.
int nearest_index_axis(const Volume& volume, Vec3 axis) {
  int best = 0;
  double best_dot = -1;
  for (int a = 0; a < 3; ++a) {
    const double d = std::fabs(dot(volume.direction().column(a), axis));
    if (d > best_dot) best_dot = d, best = a;
  }
  return best;
}

Vec3 world_of_index(const Volume& volume, Vec3 ijk) {
  return volume.origin_mm() + volume.direction() * mul(ijk, volume.spacing_mm());
}

Vec3 centre_index(const Volume& volume) {
  const Dims d = volume.dims();
  return {(d.x - 1) / 2.0, (d.y - 1) / 2.0, (d.z - 1) / 2.0};
}

}  // namespace

SlicePlane make_plane(SliceOrientation orientation, double position_mm, Vec3 normal) {
  Frame f = kAxial;
  if (orientation == SliceOrientation::coronal) f = kCoronal;
  if (orientation == SliceOrientation::sagittal) f = kSagittal;
  if (orientation == SliceOrientation::oblique) {
    const double len = length(normal);
    if (!(len > 0) || !std::isfinite(len))
      throw Error(ErrorKind::argument, "oblique plane: the normal must be a finite, non-zero vector");
    Vec3 n = normal / len;
    // Start from the standard view whose viewing direction is nearest, seen from its side.
    const Frame* nearest = &kAxial;
    double best = -1;
    for (const Frame* s : {&kAxial, &kCoronal, &kSagittal}) {
      const double d = std::fabs(dot(cross(s->right, s->down), n));
      if (d > best) best = d, nearest = s;
    }
    if (dot(cross(nearest->right, nearest->down), n) < 0) n = -n;
    // Tilt the standard "down" into the plane; right completes right x down = n.
    Vec3 down = normalize(nearest->down - n * dot(n, nearest->down));
    if (length(down) < 0.5) down = normalize(cross(n, nearest->right));
    f = {cross(down, n), down, n};
  }
  return {f.axis * position_mm, f.right, f.down, f.axis};
}

double plane_position_of_index(const Volume& volume, const SlicePlane& plane, std::int64_t index) {
  const int a = nearest_index_axis(volume, plane.axis);
  const Dims d = volume.dims();
  const std::int64_t n = a == 0 ? d.x : (a == 1 ? d.y : d.z);
  if (index < 0 || index >= n)
    throw Error(ErrorKind::argument, "slice index " + std::to_string(index) + ": expected 0.." + std::to_string(n - 1) +
                                         " along volume axis " + "xyz"[a]);
  Vec3 ijk = centre_index(volume);
  ijk[a] = static_cast<double>(index);
  return dot(world_of_index(volume, ijk), plane.axis);
}

double plane_position_of_centre(const Volume& volume, const SlicePlane& plane) {
  return dot(world_of_index(volume, centre_index(volume)), plane.axis);
}

}  // namespace dasray
