#pragma once
// Trilinear resampling to new dims over the same box: for benchmarks that need a 256^3 or
// 512^3 version of a real scan, and for users who want isotropic voxels.
#include "dasray/volume.h"

namespace dasray {

// The box [-0.5, n - 0.5] of each axis keeps its place in the world: spacing becomes
// spacing * n / n', voxel i' samples the source at (i' + 0.5) n / n' - 0.5, and the origin
// and direction follow. Integer types round to nearest. Throws as Volume's constructor does
// (non-positive or absurd dims, too little memory).
Volume resample(const Volume& source, Dims dims);

}  // namespace dasray
