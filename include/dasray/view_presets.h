#pragma once
// --view NAME: the standard radiological views as camera azimuth/elevation in the patient LPS
// world (camera.h: azimuth 0 / elevation 0 is the anterior view, +90 azimuth = from the
// patient's left, elevation towards superior). The table is the one list of view names: the
// CLI's --view, bench specs and the viewer's /api/info read it.
//
//   view       azimuth elevation  image left / right          image top
//   anterior      0       0       patient's right / left      superior
//   posterior   180       0       patient's left / right      superior
//   left         90       0       anterior / posterior        superior
//   right       -90       0       posterior / anterior        superior
//   superior    180      90       patient's left / right      anterior  (seen from above the head)
//   inferior      0     -90       patient's right / left      anterior  (seen from the feet, as
//                                                                        radiology shows axial slices)
// So superior and inferior both put the face at the image top; superior is the mirror image of
// the radiological axial display (the patient's right is on the image right), inferior matches it.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "dasray/camera.h"
#include "dasray/first_picture.h"
#include "dasray/error.h"

namespace dasray {

struct ViewPreset {
  std::string_view name;
  double azimuth_deg;
  double elevation_deg;
  std::string_view layout;  // what the image shows where, for --help
};

inline constexpr std::array<ViewPreset, 6> kViewPresets{{
    {"anterior", 0, 0, "from the front: patient's right on the image left, superior up"},
    {"posterior", 180, 0, "from behind: patient's right on the image right, superior up"},
    {"left", 90, 0, "from the patient's left: anterior on the image left, superior up"},
    {"right", -90, 0, "from the patient's right: anterior on the image right, superior up"},
    {"superior", 180, 90, "from above the head: anterior up, patient's right on the image right"},
    {"inferior", 0, -90, "from the feet: anterior up, patient's right on the image left (radiological axial)"},
}};

inline std::vector<std::string> view_names() {
  std::vector<std::string> names;
  for (const ViewPreset& v : kViewPresets) names.emplace_back(v.name);
  return names;
}

// The preset called `name`; throws argument for an unknown name.
inline const ViewPreset& find_view(std::string_view name) {
  for (const ViewPreset& v : kViewPresets)
    if (v.name == name) return v;
  std::string known;
  for (const ViewPreset& v : kViewPresets) known += (known.empty() ? "" : ", ") + std::string(v.name);
  throw Error(ErrorKind::argument, "--view '" + std::string(name) + "': expected one of " + known);
}

// Turns `camera` to view `name`. The azimuth and elevation already in `camera` (the user's
// --azimuth/--elevation, 0 by default) are offsets added to the preset's, so
// "--view left --azimuth 20" turns 20 degrees further, towards posterior. Throws argument when
// the summed elevation leaves [-90, 90] (e.g. "--view superior --elevation 10").
inline void apply_view(std::string_view name, CameraParams& camera) {
  const ViewPreset& v = find_view(name);
  const double elevation = v.elevation_deg + camera.elevation_deg;
  if (elevation < -90 || elevation > 90)
    throw Error(ErrorKind::argument, "--view " + std::string(name) + " with --elevation " +
                                         number_text(camera.elevation_deg) + " gives elevation " +
                                         number_text(elevation) + ", expected -90 to 90");
  camera.azimuth_deg += v.azimuth_deg;
  camera.elevation_deg = elevation;
}

}  // namespace dasray
