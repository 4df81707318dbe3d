// Phantoms by name, for the CLI and Python.
#include <string>

#include "dasray/phantom.h"

namespace dasray {

Volume make_phantom(std::string_view name, int n) {
  if (name == "shepp-logan") return make_shepp_logan(n);
  if (name == "marschner-lobb") return make_marschner_lobb(n);
  // 0.35 n leaves a margin of 0.15 n to the faces, so the whole sphere is inside the grid.
  if (name == "sphere") return make_sphere_distance(n, 0.35 * n);
  throw Error(ErrorKind::argument,
              "unknown phantom '" + std::string(name) + "', expected shepp-logan, marschner-lobb or sphere");
}

Volume make_phantom_box(std::string_view name, int n, const VoxelBox& box) {
  if (name == "shepp-logan") return make_shepp_logan_box(n, box);
  return copy_box(make_phantom(name, n), box);
}

}  // namespace dasray
