#pragma once
// Orbit camera around a volume, pixel-centre rays, and the ray–box slab test.
#include "dasray/vec.h"
#include "dasray/volume.h"

namespace dasray {

// A ray in world (patient LPS, mm) space; `direction` is unit length, so t is in mm.
struct Ray {
  Vec3 origin;
  Vec3 direction;
};

struct Box {
  Vec3 lo, hi;
};

// Slab test. Returns true and the parametric range [t_enter, t_exit] (t_enter clamped to 0,
// so a ray starting inside enters at 0) when the ray meets the box with t_exit > t_enter.
// Rays parallel to a slab are handled with IEEE infinities; a graze along an edge counts.
bool intersect_box(const Ray& ray, const Box& box, double* t_enter, double* t_exit);

// Camera parameters as a user gives them. Azimuth 0 / elevation 0 looks at the patient's
// face from the front (anterior view, patient's right on the image left); azimuth turns about
// `up` (degrees, +90 = from the patient's left), elevation tilts towards `up`.
struct CameraParams {
  double azimuth_deg = 0;
  double elevation_deg = 0;
  double zoom = 1;  // > 1 magnifies
  Vec3 up{0, 0, 1};  // superior in LPS
  bool orthographic = false;
  double fov_deg = 30;  // vertical field of view, perspective only
  // Pan: moves the eye (and so the point looked at) along the image's right and up axes, in
  // units of the fitted bounding-sphere radius (0.5 shifts the volume half a radius left/down).
  double pan_x = 0, pan_y = 0;
  // What Camera::fit frames: when fit_radius_mm > 0, the sphere (fit_center_mm, fit_radius_mm)
  // instead of the volume's bounding sphere (framing to the visible content or a crop).
  Vec3 fit_center_mm{0, 0, 0};
  double fit_radius_mm = 0;
};

class Camera {
 public:
  // A camera orbiting `center` whose view just fits a sphere of `radius` mm at zoom 1.
  // Throws argument on a non-positive zoom, size or radius, or an `up` of zero length.
  Camera(const CameraParams& params, Vec3 center, double radius, int width, int height);
  // The default view that fits `volume` (its bounding sphere), in world space.
  static Camera fit(const CameraParams& params, const Volume& volume, int width, int height);

  // Ray through the centre of pixel (px, py); py = 0 is the top row.
  Ray ray(int px, int py) const;
  Vec3 eye() const { return eye_; }
  Vec3 forward() const { return forward_; }
  Vec3 right() const { return right_; }
  Vec3 up() const { return up_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // The image plane's half extents (mm orthographic, tan perspective) and projection: what
  // ray() reads, for set-ups that repeat its arithmetic a block of pixels at a time.
  double half_width() const { return half_width_; }
  double half_height() const { return half_height_; }
  bool orthographic() const { return orthographic_; }

 private:
  Vec3 eye_, forward_, right_, up_;
  double half_width_, half_height_;  // image-plane extent: mm (ortho) or tan (perspective)
  bool orthographic_;
  int width_, height_;
};

// The volume's box in index space: voxel centres at integers, the half-voxel border included,
// so [-0.5, n - 0.5] on each axis.
Box index_box(const Volume& volume);
// World position of the volume's centre and the radius of its bounding sphere (mm).
Vec3 world_center(const Volume& volume);
double world_radius(const Volume& volume);

}  // namespace dasray
