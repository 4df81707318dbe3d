// The camera of the whole grid, and the leaves' visibility order seen from it.
#include "dasray/brick.h"

namespace dasray {

GridPlacement placement_of(const Volume& volume) {
  return {volume.dims(), volume.origin_mm(), volume.spacing_mm(), volume.direction()};
}

Camera fitted_camera(const CameraParams& params, const GridPlacement& g, int width, int height) {
  const Dims d = g.dims;
  // world_center() and world_radius() of a volume with this placement.
  const Vec3 centre = g.origin_mm + g.direction * mul(Vec3{(d.x - 1) / 2.0, (d.y - 1) / 2.0, (d.z - 1) / 2.0}, g.spacing_mm);
  const double radius = 0.5 * length(mul(Vec3{double(d.x), double(d.y), double(d.z)}, g.spacing_mm));
  return Camera(params, centre, radius, width, height);
}

std::vector<int> visibility_order(const KdTree& tree, const Camera& camera, bool orthographic, const GridPlacement& g) {
  const Mat3 index_from_world = g.direction.transposed();
  const Vec3 eye = div(index_from_world * (camera.eye() - g.origin_mm), g.spacing_mm);
  const Vec3 view = div(index_from_world * camera.forward(), g.spacing_mm);
  return visibility_order(tree, eye, orthographic, view);
}

}  // namespace dasray
