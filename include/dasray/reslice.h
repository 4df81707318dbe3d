#pragma once
// Slices (multiplanar reformatting, MPR): a plane through the volume sampled on a square pixel
// grid, optionally a thick slab projected along the plane's normal (MIP, MinIP, mean), then
// mapped to grey with a radiology window/level.
//
// Planes are in patient space (LPS mm) and follow the radiological display conventions:
//   axial    seen from the feet:          image right = patient's left (+L), image down = posterior (+P)
//   coronal  seen from the front:         image right = patient's left (+L), image down = inferior (-S)
//   sagittal seen from the patient's left: image right = posterior (+P),     image down = inferior (-S)
// so the patient's right is on the image left in axial and coronal views, and the face looks
// left in sagittal views (3D Slicer's and every PACS's default).
#include <cstdint>
#include <vector>

#include "dasray/image.h"
#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

enum class SliceOrientation { axial, coronal, sagittal, oblique };
enum class SlabMode { mip, minip, mean };

// A plane in world (LPS) mm. `right` and `down` are orthonormal image axes; the view looks
// along normal() = right x down (from the feet for axial: +S).
struct SlicePlane {
  Vec3 point;  // any point on the plane
  Vec3 right{1, 0, 0};
  Vec3 down{0, 1, 0};
  // What a position measures along: +S (axial), +P (coronal), +L (sagittal), or the normal
  // (oblique); position = dot(point, axis).
  Vec3 axis{0, 0, 1};
  Vec3 normal() const { return cross(right, down); }
};

// The plane of `orientation` at `position_mm`: the world S coordinate for axial, P for
// coronal, L for sagittal (LPS mm, as the scan's header places it), dot(p, normal) for oblique.
// For `oblique`, `normal` gives the direction; the image axes are those of the standard
// orientation nearest to it, tilted into the plane (and the normal is flipped, if needed, to
// look from the same side as that orientation). Throws argument on a zero or non-finite normal.
SlicePlane make_plane(SliceOrientation orientation, double position_mm, Vec3 normal = {0, 0, 1});
// The position of voxel plane `index` along the volume axis nearest to the plane's normal
// (the plane through the centres of the voxels with that index). Throws argument when the
// index is outside the volume.
double plane_position_of_index(const Volume& volume, const SlicePlane& plane, std::int64_t index);
// The position of the volume's centre.
double plane_position_of_centre(const Volume& volume, const SlicePlane& plane);

struct ResliceParams {
  double pixel_mm = 0;  // 0: the smallest spacing of the volume axes lying in the plane
  Filter filter = Filter::trilinear;
  double slab_mm = 0;   // 0: a thin slice; else the slab [-slab/2, +slab/2] along the normal
  SlabMode slab_mode = SlabMode::mip;
};

// Values of a plane: row-major, rows top to bottom, NaN where the pixel lies outside the
// volume's box [-0.5, n - 0.5]. Pixel (c, r) sits at world origin_mm + right*c*pixel_mm +
// down*r*pixel_mm.
struct SliceImage {
  int width = 0, height = 0;
  double pixel_mm = 1;
  Vec3 origin_mm, right, down;
  int slab_planes = 1;  // planes sampled per pixel (1 for a thin slice)
  std::vector<float> values;
  float at(int c, int r) const { return values[std::size_t(r) * width + c]; }
};

// Samples `plane` over the volume's extent projected onto it. The pixel grid is anchored to the
// projection of voxel (0,0,0), so a plane along the voxel axes hits voxel centres and returns
// the stored values exactly. A slab samples the planes at multiples of the spacing along the
// normal whose offsets lie within [-slab/2, +slab/2], skipping samples outside the box, and
// keeps their max (mip), min (minip) or mean. Throws argument for a bad pixel size or slab,
// or a plane that misses the volume.
SliceImage reslice(const Volume& volume, const SlicePlane& plane, const ResliceParams& params = {});

// Grey = clamp((v - (level - window/2)) / window, 0, 1) * 255, rounded; NaN (outside) -> 0.
// Throws argument when window <= 0.
Image8 window_level(const SliceImage& slice, double window, double level);

}  // namespace dasray
