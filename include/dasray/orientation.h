#pragma once
// Three-letter orientation codes and axis flips for the voxel-to-patient mapping, for files whose
// header has none (raw) or a wrong one. A code names where each index axis points, in the
// DICOM / NIfTI / Slicer sense: "RAS" means i runs to the patient's Right, j to Anterior, k to
// Superior; "LPS" is the identity in dasray's LPS world. (ITK's enum names the opposite end.)
#include <string>
#include <string_view>

#include "dasray/volume.h"

namespace dasray {

// The direction matrix of `code` (three letters, one of L/R, P/A, S/I each, any order, any
// case). Throws argument naming the code otherwise.
Mat3 direction_from_code(std::string_view code);
// The code of the nearest axis-aligned orientation of `direction` (each column's largest
// component), e.g. "LPS" for the identity.
std::string orientation_code(const Mat3& direction);
// Sets the direction to `code`, keeping the box's centre where it was in the world.
void set_orientation(Volume& volume, std::string_view code);
// Reverses index axis `axis` (0 = x/i, 1 = y/j, 2 = z/k) in the world: its direction column is
// negated and the origin moved so the box's centre stays put. The voxels are not touched.
void flip_axis(Volume& volume, int axis);
// 'x', 'y', 'z' (or i, j, k) -> 0, 1, 2; throws argument otherwise.
int parse_axis(std::string_view name);

}  // namespace dasray
