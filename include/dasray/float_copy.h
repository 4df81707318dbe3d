#pragma once
// A float32 copy of a volume with the same geometry: the working copy of the filters that
// compute in float (Gaussian smoothing, the B-spline prefilter).
#include "dasray/volume.h"

namespace dasray {

Volume float32_copy(const Volume& volume);

}  // namespace dasray
