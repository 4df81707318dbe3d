#pragma once
// Built-in volumes: a CT-like head phantom, the analytic Marschner–Lobb signal, test shapes.
#include <string_view>

#include "dasray/brick.h"
#include "dasray/volume.h"

namespace dasray {

// 3D Shepp–Logan head phantom (Kak & Slaney's ten ellipsoids, original densities) in
// Hounsfield-like units: HU = 1000 * (density - 1), so air -1000, skull ~1000, brain ~20.
// int16, n^3 voxels, isotropic spacing 1 mm, origin -(n-1)/2 so the centre is at world 0.
// Phantom +y (the frontal bone) is anterior, i.e. LPS -y (low j); +z is superior.
// Throws argument if n < 2 or n > 1024.
Volume make_shepp_logan(int n = 256);

// Marschner & Lobb (1994) test signal on [-1, 1]^3, f_M = 6, alpha = 0.25; values in [0, 1],
// the classic isovalue is 0.5. Exact at any point, so renders can sample it analytically.
double marschner_lobb(double x, double y, double z);
// The signal sampled at n^3 grid points spanning [-1, 1]^3 (float32, spacing 2/(n-1) mm,
// origin (-1,-1,-1) mm), so voxel centres coincide with the analytic function's domain.
Volume make_marschner_lobb(int n = 41);

// Simple shapes for tests, float32, spacing 1, origin 0.
// Signed distance from the grid centre minus radius: negative inside (smooth, so
// trilinear isosurfaces are accurate). The isosurface at 0 is the sphere.
Volume make_sphere_distance(int n, double radius_voxels);
// 1 inside the axis-aligned box [lo, hi] (voxel indices, inclusive), 0 outside.
Volume make_box(Dims dims, Dims lo, Dims hi);
// value = a + gx*i + gy*j + gz*k at voxel (i, j, k): trilinear is exact on it.
Volume make_ramp(Dims dims, double a, Vec3 gradient_per_voxel);
// Every voxel equals `value`.
Volume make_constant(Dims dims, double value);

// The voxels `box` of make_shepp_logan(n), computed without the rest (a rank of dasray-mpi
// synthesises its brick only); the same values and world positions. Throws argument on a box
// outside the grid.
Volume make_shepp_logan_box(int n, const VoxelBox& box);

// Names accepted by make_phantom: "shepp-logan", "marschner-lobb", "sphere".
Volume make_phantom(std::string_view name, int n);
// The voxels `box` of make_phantom(name, n): shepp-logan builds the box alone, the others
// (analytic test signals) build the whole grid and copy the box out.
Volume make_phantom_box(std::string_view name, int n, const VoxelBox& box);

}  // namespace dasray
