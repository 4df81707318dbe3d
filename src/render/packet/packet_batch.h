#pragma once
// The packet core's interface: a tile's rays, set up by the scalar code exactly as the per-ray
// path sets them up, marched W at a time in SIMD lanes (W = 8 on AVX2, 16 on AVX-512), one
// ray per lane. A lane that finishes takes the tile's next ray, so a long ray does not idle
// the others. What it marches is a pure function of each ray, so the image does not depend
// on the lane a ray ran in, the thread or the tile order.
//
// It knows the fixed-step composite mode (uint8/int16/uint16 voxels, trilinear, shading from the
// gradient table or none, no distance weights), MIP, first-hit iso and DAS / das-iso (the same voxels, the
// nearest step gradient); render() keeps every other case on the scalar per-ray path, the
// tested reference.
#include <cstdint>

#include "dasray/gradient_table.h"
#include "dasray/sampling.h"
#include "../empty_space.h"
#include "../ray_context.h"

namespace dasray::packet {

inline constexpr int kMaxRays = 256;  // one 16 x 16 tile

// Rays of one tile in structure-of-arrays form, in the order lanes take them (4 x 4 pixel
// blocks, so a packet's first rays are neighbours: a 2 x 4 or 4 x 4 footprint).
struct RayBatch {
  int count = 0;
  alignas(64) float ox[kMaxRays], oy[kMaxRays], oz[kMaxRays];  // index space
  alignas(64) float dx[kMaxRays], dy[kMaxRays], dz[kMaxRays];  // per mm of t
  alignas(64) float t0[kMaxRays], t1[kMaxRays], offset[kMaxRays];
  alignas(64) float vx[kMaxRays], vy[kMaxRays], vz[kMaxRays];  // ShadingRay::view_index
  int pixel[kMaxRays];  // y * width + x
};

struct BatchOut {
  alignas(64) float r[kMaxRays], g[kMaxRays], b[kMaxRays], a[kMaxRays];
  float depth_mm[kMaxRays];  // das-iso's hit; +inf otherwise
  std::int64_t samples = 0, terminated_early = 0, bisection_iterations = 0;
  std::int64_t lane_steps = 0, busy_lane_steps = 0;  // lane utilisation = busy / lane_steps
};

// Copies ray i's path of `batch` into lane l of a lane-state struct with the batch's field
// names: origin and direction (ox..dz), exit t1 and view vector (vx..vz).
template <class Lanes>
void take_ray_path(const RayBatch& batch, int i, int l, Lanes* s) {
  s->ox[l] = batch.ox[i], s->oy[l] = batch.oy[i], s->oz[l] = batch.oz[i];
  s->dx[l] = batch.dx[i], s->dy[l] = batch.dy[i], s->dz[l] = batch.dz[i];
  s->t1[l] = batch.t1[i];
  s->vx[l] = batch.vx[i], s->vy[l] = batch.vy[i], s->vz[l] = batch.vz[i];
}

// Lane l's index-space ray, from the same ox..dz fields.
template <class Lanes>
IndexRay lane_ray(const Lanes& s, int l) {
  return {{s.ox[l], s.oy[l], s.oz[l]}, {s.dx[l], s.dy[l], s.dz[l]}};
}

// take_ray_path() plus the fixed-step lattice's t0 and offset and the per-lane RayInverse
// (ix, iy, iz) of the cell walk.
template <class Lanes>
void take_ray(const RayBatch& batch, int i, int l, Lanes* s) {
  take_ray_path(batch, i, l, s);
  s->t0[l] = batch.t0[i], s->off[l] = batch.offset[i];
  const RayInverse inverse(lane_ray(*s, l));
  s->ix[l] = inverse.inv.x, s->iy[l] = inverse.inv.y, s->iz[l] = inverse.inv.z;
}

// A DAS lane (paper or bounded rule) hands its ray's colour, depth and early termination back
// to the batch's output and frees itself.
template <class Lanes>
void hand_back_ray(int l, Lanes* s, BatchOut* out) {
  const int i = s->ray[l];
  out->r[i] = s->r[l], out->g[i] = s->g[l], out->b[i] = s->b[l], out->a[i] = s->a[l];
  out->depth_mm[i] = s->depth[l];
  if (s->opaque[l]) ++out->terminated_early;
  s->ray[l] = -1;
}

// Everything a fixed-step march reads that is the same for every ray of a render.
struct FixedScene {
  const void* voxels = nullptr;  // int16 or uint16, x fastest
  bool is_signed = true;
  int nx = 0, ny = 0, nz = 0;
  const std::int16_t* gradients = nullptr;  // GradientTable::raw(); nullptr: shading off
  float gradient_scale = 1;
  // The compact table's codes (GradientTable::codes()) instead of `gradients`; nullptr: exact.
  const std::uint8_t* gradient_codes = nullptr;
  const RayContext* ctx = nullptr;
  bool mip = false;  // march_mip instead of march_fixed
  // DAS: `gradients` is the step table (always set), `shaded` says whether to shade from it;
  // the volume serves the scalar samples of single lanes (the bounded rule's and pre-integration's).
  bool shaded = false;
  bool first_hit = false;  // das-iso
  const Volume* volume = nullptr;
  const GradientTable* gradient_table = nullptr;
  int voxel_bytes = 2;  // 1: uint8 voxels; 2: int16 / uint16 (is_signed)
  // DAS: the classification table's entries with sigma > 0 as index ranges [absorbing_lo[k],
  // absorbing_hi[k]], k < absorbing_runs (find_absorbing_runs), so a step's material cap
  // compares its entry instead of gathering sigma; -1: the march gathers sigma.
  static constexpr int kMaxAbsorbingRuns = 4;
  int absorbing_runs = -1;
  std::int32_t absorbing_lo[kMaxAbsorbingRuns] = {}, absorbing_hi[kMaxAbsorbingRuns] = {};
};

// Sets scene->absorbing_runs and the ranges from `table`: the maximal runs of entries with
// sigma > 0, if there are at most kMaxAbsorbingRuns and every other entry's sigma is zero
// (so a piece with it adds exactly nothing); otherwise -1.
void find_absorbing_runs(const TfTable& table, FixedScene* scene);

// Whether a SIMD target the packet core was built for (AVX2, AVX-512) runs on this CPU.
bool fixed_available();
// The lanes a packet has on the chosen target (0 when unavailable).
int lanes();
// "AVX2", "AVX3" (AVX-512) or "none".
const char* target_name();
// Limits dispatch to one target ("avx2", "avx512") or lifts the limit ("auto"); returns false
// for an unknown name or a target this CPU lacks. For tests and benchmarks.
bool force_target(const char* name);

// Marches every ray of `batch` with DAS (march_das with the nearest step gradient, no
// distance weights): each lane predicts its own steps (eq. 8-9) and composites in SIMD; the
// crossings its rays meet are refined (Algorithm 1) and drawn W at a time in lanes.
void march_das(const FixedScene& scene, const RayBatch& batch, BatchOut* out);

// march_iso for every ray of `batch`: lattice steps and the macrocell walk in lanes, the
// refinement and shading of each ray's hit per lane; colour and depth to `out`.
void march_iso(const FixedScene& scene, const RayBatch& batch, BatchOut* out);

// Marches every ray of `batch` at a fixed step and writes its premultiplied colour to `out`.
void march(const FixedScene& scene, const RayBatch& batch, BatchOut* out);

}  // namespace dasray::packet
