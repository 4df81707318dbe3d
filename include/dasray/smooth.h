#pragma once
// Gaussian smoothing of a volume, for shading gradients of thick-slice scans: terraces between
// 1.5 mm slices at 0.96 mm in-plane show as rings in the shading, and a gradient table built
// from a field smoothed by about one slice spacing along z removes them (the reconstructed
// values, and so the classification, stay trilinear).
#include "dasray/volume.h"

namespace dasray {

// A float32 copy of `volume` (same geometry) convolved with a Gaussian of standard deviation
// `sigma_mm` millimetres along each thick axis (spacing >= 1.25x the finest; sigma in voxels =
// sigma_mm / spacing; under 0.3 voxel is left alone), truncated at 3 sigma, edges clamped.
// The finer axes are not smoothed: their detail is real.
// Throws argument for sigma_mm <= 0 or not finite.
Volume gaussian_smoothed(const Volume& volume, double sigma_mm);

}  // namespace dasray
