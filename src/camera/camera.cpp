#include "dasray/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dasray/error.h"

namespace dasray {

bool intersect_box(const Ray& ray, const Box& box, double* t_enter, double* t_exit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const double o = ray.origin[axis], d = ray.direction[axis];
    if (d == 0.0) {
      // Parallel to this slab: inside it (boundary included) or a miss.
      if (o < box.lo[axis] || o > box.hi[axis]) return false;
      continue;
    }
    const double inv = 1.0 / d;
    double near = (box.lo[axis] - o) * inv, far = (box.hi[axis] - o) * inv;
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
  }
  if (!(t1 >= t0)) return false;
  *t_enter = t0;
  *t_exit = t1;
  return true;
}

Camera::Camera(const CameraParams& params, Vec3 center, double radius, int width, int height)
    : orthographic_(params.orthographic), width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw Error(ErrorKind::argument, "image size must be positive");
  if (!(params.zoom > 0) || !std::isfinite(params.zoom))
    throw Error(ErrorKind::argument, "zoom " + std::to_string(params.zoom) + ": expected a positive number");
  if (!(radius > 0)) throw Error(ErrorKind::argument, "camera radius must be positive");
  if (!(params.fov_deg > 0 && params.fov_deg < 180))
    throw Error(ErrorKind::argument, "fov " + std::to_string(params.fov_deg) + ": expected (0, 180) degrees");
  const Vec3 w = normalize(params.up);
  if (length(w) == 0) throw Error(ErrorKind::argument, "camera up vector has zero length");

  // Orbit frame: `front` points from the centre to an anterior eye (LPS -y), `side` to the
  // patient's left, both perpendicular to up.
  Vec3 front = Vec3{0, -1, 0} - w * dot(Vec3{0, -1, 0}, w);
  if (length(front) < 1e-6) front = Vec3{0, 0, 1} - w * dot(Vec3{0, 0, 1}, w);
  front = normalize(front);
  const Vec3 side = cross(w, front);

  const double az = params.azimuth_deg * std::numbers::pi / 180.0;
  const double el = params.elevation_deg * std::numbers::pi / 180.0;
  const Vec3 horizontal = front * std::cos(az) + side * std::sin(az);
  const Vec3 to_eye = horizontal * std::cos(el) + w * std::sin(el);
  // The derivative of to_eye in elevation: a camera up that stays valid at the poles.
  up_ = normalize(w * std::cos(el) - horizontal * std::sin(el));
  forward_ = -to_eye;
  right_ = normalize(cross(forward_, up_));

  const double half_fov = params.fov_deg * std::numbers::pi / 360.0;
  const double aspect = double(width) / double(height);
  if (orthographic_) {
    half_height_ = radius / params.zoom;
    eye_ = center + to_eye * (radius * 2.0);
  } else {
    // Distance at which the bounding sphere just fits the vertical field of view.
    eye_ = center + to_eye * (radius / std::sin(half_fov));
    half_height_ = std::tan(half_fov) / params.zoom;
  }
  half_width_ = half_height_ * aspect;
  if (!std::isfinite(params.pan_x) || !std::isfinite(params.pan_y))
    throw Error(ErrorKind::argument, "camera pan: expected finite numbers");
  eye_ = eye_ + (right_ * params.pan_x + up_ * params.pan_y) * radius;
}

Camera Camera::fit(const CameraParams& params, const Volume& volume, int width, int height) {
  if (params.fit_radius_mm > 0) return Camera(params, params.fit_center_mm, params.fit_radius_mm, width, height);
  return Camera(params, world_center(volume), world_radius(volume), width, height);
}

Ray Camera::ray(int px, int py) const {
  const double u = ((px + 0.5) / width_ * 2.0 - 1.0) * half_width_;
  const double v = (1.0 - (py + 0.5) / height_ * 2.0) * half_height_;
  if (orthographic_) return {eye_ + right_ * u + up_ * v, forward_};
  return {eye_, normalize(forward_ + right_ * u + up_ * v)};
}

Box index_box(const Volume& volume) {
  const Dims d = volume.dims();
  return {{-0.5, -0.5, -0.5}, {d.x - 0.5, d.y - 0.5, d.z - 0.5}};
}

static Vec3 world_from_index(const Volume& volume, Vec3 p_index) {
  return volume.origin_mm() + volume.direction() * mul(p_index, volume.spacing_mm());
}

Vec3 world_center(const Volume& volume) {
  const Dims d = volume.dims();
  return world_from_index(volume, {(d.x - 1) / 2.0, (d.y - 1) / 2.0, (d.z - 1) / 2.0});
}

double world_radius(const Volume& volume) {
  const Dims d = volume.dims();
  return 0.5 * length(mul(Vec3{double(d.x), double(d.y), double(d.z)}, volume.spacing_mm()));
}

}  // namespace dasray
