#pragma once
// The packet core's ray set-up, one 4 x 4 pixel block at a time: Camera::ray, to_index (render.cpp),
// intersect_box and make_shading_ray with the same double operations in the same order, so the
// same floats come out, but with what is fixed for a frame (the camera's vectors, the inverse
// direction matrix, the spacing) read once, nothing called out of line, and each step a loop
// over the block's pixels with selects instead of branches, which the compiler can vectorise.
// The per-ray path keeps the originals as the reference; the packet core's tests compare the
// two paths' images bit for bit. setup() runs the loops compiled for the best SIMD target
// (packet/block_ray_setup.cpp, through Highway's dispatch: 4 or 8 doubles a vector instead of
// SSE2's 2), built with -ffp-contract=off as the packet core is, so no FMA changes a result.
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "dasray/camera.h"
#include "dasray/volume.h"
#include "ray_context.h"

namespace dasray {

inline constexpr int kSetupBlock = 16;  // 4 x 4 pixels

// One block's rays, lane k = pixel (bx + k % 4, by + k / 4).
struct BlockRays {
  double wox[kSetupBlock], woy[kSetupBlock], woz[kSetupBlock];  // world ray
  double wdx[kSetupBlock], wdy[kSetupBlock], wdz[kSetupBlock];
  float ox[kSetupBlock], oy[kSetupBlock], oz[kSetupBlock];  // index ray (to_index)
  float dx[kSetupBlock], dy[kSetupBlock], dz[kSetupBlock];
  double t_enter[kSetupBlock], t_exit[kSetupBlock];  // intersect_box with the frame's box
  bool hit[kSetupBlock];
  float vx[kSetupBlock], vy[kSetupBlock], vz[kSetupBlock];  // ShadingRay::view_index

  Ray world_ray(int k) const { return {{wox[k], woy[k], woz[k]}, {wdx[k], wdy[k], wdz[k]}}; }
  IndexRay index_ray(int k) const { return {{ox[k], oy[k], oz[k]}, {dx[k], dy[k], dz[k]}}; }
};

class BlockRaySetup {
 public:
  // `origin_mm` and `box`: the RayFrame's; `world_from_index_gradient`: RayContext's.
  BlockRaySetup(const Camera& camera, const Volume& geometry, Vec3 origin_mm, const Box& box,
                const Mat3& world_from_index_gradient)
      : camera_(camera),
        index_from_world_(geometry.direction().transposed()),
        spacing_(geometry.spacing_mm()),
        origin_mm_(origin_mm),
        box_(box),
        view_from_world_(world_from_index_gradient.transposed()) {}

  // Sets up pixels [bx, bx + 4) x [by, by + 4); the caller drops those outside the image.
  void setup(int bx, int by, BlockRays* r) const;

  // setup()'s body, inlined into each target's copy (kept inline so a target's code is generated
  // where it is inlined).
  [[gnu::always_inline]] inline void setup_here(int bx, int by, BlockRays* r) const {
    constexpr int n = kSetupBlock;
    camera_rays(bx, by, r);
    index_rays(r);
    intersect(r);
    const Mat3& m = view_from_world_;
    for (int k = 0; k < n; ++k) {  // make_shading_ray
      const double x = r->wdx[k], y = r->wdy[k], z = r->wdz[k];
      r->vx[k] = float(m.m[0][0] * x + m.m[0][1] * y + m.m[0][2] * z);
      r->vy[k] = float(m.m[1][0] * x + m.m[1][1] * y + m.m[1][2] * z);
      r->vz[k] = float(m.m[2][0] * x + m.m[2][1] * y + m.m[2][2] * z);
    }
  }

 private:
  // Camera::ray.
  [[gnu::always_inline]] inline void camera_rays(int bx, int by, BlockRays* r) const {
    const Camera& c = camera_;
    const double width = c.width(), height = c.height(), hw = c.half_width(), hh = c.half_height();
    double u[kSetupBlock], v[kSetupBlock];
    for (int k = 0; k < kSetupBlock; ++k) {
      u[k] = ((bx + (k & 3) + 0.5) / width * 2.0 - 1.0) * hw;
      v[k] = (1.0 - (by + (k >> 2) + 0.5) / height * 2.0) * hh;
    }
    const Vec3 e = c.eye(), f = c.forward(), rt = c.right(), up = c.up();
    if (c.orthographic()) {
      for (int k = 0; k < kSetupBlock; ++k) {
        r->wox[k] = e.x + rt.x * u[k] + up.x * v[k];
        r->woy[k] = e.y + rt.y * u[k] + up.y * v[k];
        r->woz[k] = e.z + rt.z * u[k] + up.z * v[k];
        r->wdx[k] = f.x, r->wdy[k] = f.y, r->wdz[k] = f.z;
      }
      return;
    }
    double ax[kSetupBlock], ay[kSetupBlock], az[kSetupBlock], len[kSetupBlock];
    for (int k = 0; k < kSetupBlock; ++k) {  // normalize(forward + right u + up v)
      ax[k] = f.x + rt.x * u[k] + up.x * v[k];
      ay[k] = f.y + rt.y * u[k] + up.y * v[k];
      az[k] = f.z + rt.z * u[k] + up.z * v[k];
      len[k] = ax[k] * ax[k] + ay[k] * ay[k] + az[k] * az[k];
    }
    square_roots(len);
    for (int k = 0; k < kSetupBlock; ++k) {
      // Divided unconditionally, then selected: a division inside the select would stay scalar.
      const double qx = ax[k] / len[k], qy = ay[k] / len[k], qz = az[k] / len[k];
      const bool ok = len[k] > 0;
      r->wox[k] = e.x, r->woy[k] = e.y, r->woz[k] = e.z;
      r->wdx[k] = ok ? qx : 0.0, r->wdy[k] = ok ? qy : 0.0, r->wdz[k] = ok ? qz : 0.0;
    }
  }

  // std::sqrt in place. Without -fno-math-errno the compiler keeps std::sqrt scalar (it may set
  // errno), so on x86 the lanes go through SSE2's sqrtpd; both are IEEE correctly rounded.
  [[gnu::always_inline]] inline static void square_roots(double* x) {
#if defined(__SSE2__)
    for (int k = 0; k < kSetupBlock; k += 2) _mm_storeu_pd(x + k, _mm_sqrt_pd(_mm_loadu_pd(x + k)));
#else
    for (int k = 0; k < kSetupBlock; ++k) x[k] = std::sqrt(x[k]);
#endif
  }

  // to_index: div(index_from_world * (origin - origin_mm), spacing), then to float.
  [[gnu::always_inline]] inline void index_rays(BlockRays* r) const {
    constexpr int n = kSetupBlock;
    const Mat3& m = index_from_world_;
    const Vec3 s = spacing_, c = origin_mm_;
    for (int k = 0; k < n; ++k) {
      const double x = r->wox[k] - c.x, y = r->woy[k] - c.y, z = r->woz[k] - c.z;
      r->ox[k] = float((m.m[0][0] * x + m.m[0][1] * y + m.m[0][2] * z) / s.x);
      r->oy[k] = float((m.m[1][0] * x + m.m[1][1] * y + m.m[1][2] * z) / s.y);
      r->oz[k] = float((m.m[2][0] * x + m.m[2][1] * y + m.m[2][2] * z) / s.z);
      const double dx = r->wdx[k], dy = r->wdy[k], dz = r->wdz[k];
      r->dx[k] = float((m.m[0][0] * dx + m.m[0][1] * dy + m.m[0][2] * dz) / s.x);
      r->dy[k] = float((m.m[1][0] * dx + m.m[1][1] * dy + m.m[1][2] * dz) / s.y);
      r->dz[k] = float((m.m[2][0] * dx + m.m[2][1] * dy + m.m[2][2] * dz) / s.z);
    }
  }

  // intersect_box of the index ray (in double) with the frame's box: the slab test with the
  // branches as selects (a zero direction tests containment and leaves t0, t1; the swap
  // happens only where near > far, as std::swap under that test does, NaN included).
  [[gnu::always_inline]] inline void intersect(BlockRays* r) const {
    constexpr int n = kSetupBlock;
    double t0[kSetupBlock], t1[kSetupBlock];
    bool miss[kSetupBlock];
    for (int k = 0; k < n; ++k) t0[k] = 0.0, t1[k] = std::numeric_limits<double>::infinity(), miss[k] = false;
    const float* const origin[3] = {r->ox, r->oy, r->oz};
    const float* const direction[3] = {r->dx, r->dy, r->dz};
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = box_.lo[axis], hi = box_.hi[axis];
      for (int k = 0; k < n; ++k) {
        const double o = origin[axis][k], d = direction[axis][k];
        const bool parallel = d == 0.0;
        const double inv = 1.0 / d;
        const double a = (lo - o) * inv, b = (hi - o) * inv;
        const bool swap = a > b;
        const double near = swap ? b : a, far = swap ? a : b;
        miss[k] = miss[k] || (parallel && (o < lo || o > hi));
        t0[k] = parallel || !(t0[k] < near) ? t0[k] : near;  // std::max(t0, near)
        t1[k] = parallel || !(far < t1[k]) ? t1[k] : far;    // std::min(t1, far)
      }
    }
    for (int k = 0; k < n; ++k) {
      r->hit[k] = !miss[k] && t1[k] >= t0[k];
      r->t_enter[k] = t0[k], r->t_exit[k] = t1[k];
    }
  }

  const Camera& camera_;
  Mat3 index_from_world_;
  Vec3 spacing_, origin_mm_;
  Box box_;
  Mat3 view_from_world_;
};

}  // namespace dasray
