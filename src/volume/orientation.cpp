#include "dasray/orientation.h"

#include <cctype>
#include <cmath>

#include "dasray/error.h"

namespace dasray {
namespace {

// The box centre in world mm, and the origin that puts it there for a direction.
Vec3 centre_index_mm(const Volume& v) {
  const Dims d = v.dims();
  return mul(Vec3{(d.x - 1) / 2.0, (d.y - 1) / 2.0, (d.z - 1) / 2.0}, v.spacing_mm());
}

void set_direction_keeping_centre(Volume& v, const Mat3& direction) {
  const Vec3 centre = v.origin_mm() + v.direction() * centre_index_mm(v);
  v.set_direction(direction);
  v.set_origin_mm(centre - direction * centre_index_mm(v));
}

}  // namespace

Mat3 direction_from_code(std::string_view code) {
  auto bad = [&] {
    throw Error(ErrorKind::argument, "orientation '" + std::string(code) +
                                         "': expected three letters, one each of L/R, P/A and S/I (e.g. RAS, LPS, LPI)");
  };
  if (code.size() != 3) bad();
  Mat3 m{};
  bool used[3] = {false, false, false};
  for (int col = 0; col < 3; ++col) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(code[col])));
    int axis = -1;
    double sign = 1;
    switch (c) {
      case 'L': axis = 0; break;
      case 'R': axis = 0, sign = -1; break;
      case 'P': axis = 1; break;
      case 'A': axis = 1, sign = -1; break;
      case 'S': axis = 2; break;
      case 'I': axis = 2, sign = -1; break;
      default: bad();
    }
    if (used[axis]) bad();
    used[axis] = true;
    for (int row = 0; row < 3; ++row) m.m[row][col] = row == axis ? sign : 0.0;
  }
  return m;
}

std::string orientation_code(const Mat3& direction) {
  static const char plus[3] = {'L', 'P', 'S'}, minus[3] = {'R', 'A', 'I'};
  std::string code;
  for (int col = 0; col < 3; ++col) {
    int best = 0;
    for (int row = 1; row < 3; ++row)
      if (std::fabs(direction.m[row][col]) > std::fabs(direction.m[best][col])) best = row;
    code += direction.m[best][col] >= 0 ? plus[best] : minus[best];
  }
  return code;
}

void set_orientation(Volume& volume, std::string_view code) { set_direction_keeping_centre(volume, direction_from_code(code)); }

void flip_axis(Volume& volume, int axis) {
  if (axis < 0 || axis > 2) throw Error(ErrorKind::argument, "flip axis: expected 0, 1 or 2");
  Mat3 m = volume.direction();
  for (int row = 0; row < 3; ++row) m.m[row][axis] = -m.m[row][axis];
  set_direction_keeping_centre(volume, m);
}

int parse_axis(std::string_view name) {
  if (name == "x" || name == "i") return 0;
  if (name == "y" || name == "j") return 1;
  if (name == "z" || name == "k") return 2;
  throw Error(ErrorKind::argument, "--flip '" + std::string(name) + "': expected x, y or z");
}

}  // namespace dasray
