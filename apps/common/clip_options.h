#pragma once
// --crop x0,x1,y0,y1,z0,z1 and --clip nx,ny,nz,d: comma lists of numbers turned into the
// renderer's CropBox and ClipPlane (header-only so tests can use it without the CLI).
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "dasray/error.h"
#include "dasray/render.h"

namespace dasray::cli {

// Exactly `count` finite comma-separated numbers; throws argument naming `option` otherwise.
inline std::vector<double> parse_number_list(const std::string& text, std::size_t count, const std::string& option,
                                             const std::string& expected) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  auto fail = [&] { throw Error(ErrorKind::argument, option + " '" + text + "': expected " + expected); };
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v)) fail();
    values.push_back(v);
  }
  if (values.size() != count || (!text.empty() && text.back() == ',')) fail();
  return values;
}

inline CropBox parse_crop(const std::string& text) {
  const std::vector<double> v = parse_number_list(text, 6, "--crop", "x0,x1,y0,y1,z0,z1 (voxel indices, inclusive)");
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

inline ClipPlane parse_clip(const std::string& text) {
  const std::vector<double> v = parse_number_list(text, 4, "--clip", "nx,ny,nz,d (keeps n.p <= d, world mm)");
  return {{v[0], v[1], v[2]}, v[3]};
}

}  // namespace dasray::cli
