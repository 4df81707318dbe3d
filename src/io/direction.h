#pragma once
// Direction cosines from header axis vectors (NRRD "space directions", MetaImage TransformMatrix).
#include <filesystem>
#include <string_view>

#include "dasray/vec.h"

namespace dasray::io {

struct GridAxes {
  Vec3 spacing_mm;
  Mat3 direction;  // orthonormal; columns are the index axes in world (LPS)
};

// Splits three index-axis vectors (world mm per voxel step) into spacing (their lengths) and
// direction cosines (the unit vectors). Throws format for a zero or non-finite vector and
// unsupported for axes that are not orthogonal (a sheared grid the renderer cannot represent).
GridAxes grid_axes_from_columns(const std::filesystem::path& file, std::string_view field, Vec3 c0, Vec3 c1, Vec3 c2);

}  // namespace dasray::io
