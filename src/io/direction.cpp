#include "io/direction.h"

#include <cmath>
#include <string>

#include "io/header_text.h"

namespace dasray::io {

GridAxes grid_axes_from_columns(const std::filesystem::path& file, std::string_view field, Vec3 c0, Vec3 c1, Vec3 c2) {
  // Tolerates the ~1e-16 rounding noise that ITK writes into near-identity matrices.
  constexpr double kOrthogonalityTolerance = 1e-4;
  const Vec3 columns[3] = {c0, c1, c2};
  Vec3 units[3];
  GridAxes axes;
  for (int axis = 0; axis < 3; ++axis) {
    const double len = length(columns[axis]);
    if (!std::isfinite(len) || len <= 0)
      fail(ErrorKind::format, file,
           io::quoted(field) + " vector for axis " + "xyz"[axis] + " has length " + std::to_string(len) +
               ", expected a finite non-zero vector");
    units[axis] = columns[axis] / len;
    axes.spacing_mm[axis] = len;
  }
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      if (std::abs(dot(units[a], units[b])) > kOrthogonalityTolerance)
        fail(ErrorKind::unsupported, file,
             io::quoted(field) + " axes " + "xyz"[a] + " and " + "xyz"[b] +
                 " are not orthogonal, expected an orthogonal grid (sheared grids are unsupported)");
    }
  }
  axes.direction = Mat3::from_columns(units[0], units[1], units[2]);
  return axes;
}

}  // namespace dasray::io
