#pragma once
// The one-call renderer: volume + transfer function + parameters -> image + counters.
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "dasray/brick.h"
#include "dasray/camera.h"
#include "dasray/das_rule.h"
#include "dasray/distance_function.h"
#include "dasray/fuzzy.h"
#include "dasray/image.h"
#include "dasray/sampling.h"
#include "dasray/transfer_function.h"
#include "dasray/volume.h"

namespace dasray {

// fixed: Levoy-style emission-absorption at a fixed step; mip: maximum intensity projection;
// iso: first-hit isosurface at `isovalue`, refined by bisection; das: the paper's dynamic
// adaptive sampling (eq. 7-9) with crossings refined by Algorithm 1 and composited by
// eq. 12-14; das_iso: the first DAS crossing only, as an opaque surface; minip / aip: the
// minimum / length-weighted mean value along the ray, windowed to grey as mip is; additive:
// VTK's additive blend, the sum of opacity x windowed value per voxel length, clamped to 1.
enum class RenderMode { fixed, mip, iso, das, das_iso, minip, aip, additive };

// Parameters of ray-casting DAS (docs/ALGORITHM.md explains the defaults).
struct DasParams {
  float d1 = 0.25f;  // smallest step, voxels (eq. 9's D1)
  float d2 = 2.0f;   // largest step, voxels (eq. 9's D2)
  // Our extension: the largest step where the current sample is not transparent. Eq. 9 alone
  // takes D2 inside material (x < 0 there), which undersamples the TF; 0 disables the cap
  // (the paper's behaviour).
  float d_material = 0.5f;
  float epsilon = 0.01f;  // bisection stops when the bracket is shorter (voxels)
  int max_iterations = 10;  // bisection cap (Algorithm 1's "Total")
  Filter step_gradient = Filter::nearest;  // the paper takes the nearest table entry
  // The step rule (das_rule.h). bounded ignores d_material and step_gradient: its step comes
  // from a per-block gradient bound and `tolerance`, the largest opacity error of a piece.
  DasRule rule = DasRule::paper;
  float tolerance = 0.001f;
};

// Blinn–Phong with a headlight (light at the eye, so the half vector is the view vector).
struct Shading {
  bool enabled = true;
  float ambient = 0.25f, diffuse = 0.70f, specular = 0.30f, shininess = 24.0f;
};

// A crop box in voxel indices, inclusive at both ends: x0..x1 keeps the voxels whose centres
// have index x0 to x1 (the box [x0 - 0.5, x1 + 0.5], so cropping 0..n/2-1 keeps exactly half of an
// n-voxel axis). Rays are cut to the box; voxels outside are never sampled.
struct CropBox {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0, z1 = 0;
};

// A clip plane in world (patient LPS) mm. The renderer keeps the half-space n . p <= d and
// removes the other side, so the normal points towards what is cut away.
struct ClipPlane {
  Vec3 normal{1, 0, 0};
  double d = 0;
};

class LabelScene;

struct RenderParams {
  RenderMode mode = RenderMode::fixed;
  Filter filter = Filter::trilinear;
  int width = 512, height = 512;
  CameraParams camera;
  double step_voxels = 0.5;  // step along the ray, in units of the smallest spacing
  bool jitter = true;        // per-pixel hashed offset of the first sample (kills wood grain)
  bool early_termination = true;
  double termination_opacity = 0.99;
  // Jump over macrocells that cannot contribute (fixed, iso, das, das_iso; not mip). Exact for
  // fixed and iso (same image, fewer samples); for DAS it lengthens steps through cells that
  // are transparent and exclude T ("safe DAS"); false gives the paper's rule alone.
  bool empty_space_skipping = true;
  Shading shading;
  // Shade with the trilinear gradient table (eq. 10 at the voxels, interpolated), built as
  // preprocessing if not passed in: the same central differences as computing them from the
  // reconstructed field at each sample (exactly so away from the faces, up to the table's
  // quantisation), at a third of the reads. false: differences of the field at each sample.
  bool shade_from_table = true;
  // The gradient table render() builds when none is passed: false, the compact 3-byte codes
  // (gradient_code.h: ~1 degree worst direction error, half the memory, faster); true, the
  // exact int16 x 3 table of before (6 bytes a voxel). A table passed in keeps its own format.
  bool exact_gradients = false;
  double isovalue = std::numeric_limits<double>::quiet_NaN();  // iso mode; NaN: TF's first opaque value
  int iso_refine_iterations = 12;
  DasParams das;
  // Pre-integrated classification (preintegration.h) for fixed and das: each segment between
  // two samples is classified from both end values, exactly for a linear value.
  bool preintegrate = false;
  // §3.1 preprocessing: fuzzy-enhance a copy of the volume first (timed as preprocessing).
  // Its automatic threshold then becomes the isovalue when `isovalue` is NaN.
  bool enhance = false;
  FuzzyParams fuzzy;
  // Eq. 15–19: a weight on each sample's opacity by its depth past the volume entry point.
  DistanceParams distance;
  int threads = 0;  // 0: all cores
  std::optional<CropBox> crop;   // none: the whole volume
  std::optional<ClipPlane> clip; // none: no plane
  // Checked once per 16x16 tile: when it reads true, the remaining tiles are skipped and the
  // result comes back early with stats.cancelled set (its image is partly drawn: do not show
  // it). An interactive caller sets it when a newer request makes this render stale.
  const std::atomic<bool>* cancel = nullptr;
  // Sort-last rendering (dasray-mpi): the volume is one brick of a larger one; rays are cut to
  // the brick's owned box on the global sample lattice and the result is its partial image
  // (brick.h says what is exact). Renders it on the scalar path; of the global-lattice modes
  // only fixed skips empty space (with the brick's own macrocells).
  std::optional<BrickRegion> brick;
  // Label surfaces (include/dasray/label_map.h) on the volume's grid, drawn inside the scan's
  // compositing (fixed mode; a transparent TF shows them alone). nullptr: none. Not owned.
  const LabelScene* labels = nullptr;
};

// Time per stage, in milliseconds of wall time. sampling and drawing are summed over the
// worker threads and divided by their number, so preprocess + sampling + drawing ~ total.
struct StageTimes {
  double preprocess_ms = 0, sampling_ms = 0, drawing_ms = 0, total_ms = 0;
};

struct RenderStats {
  std::int64_t pixels = 0;
  std::int64_t rays = 0;             // rays that met the volume's box
  std::int64_t samples = 0;          // field evaluations that placed a sample on a ray
  std::int64_t terminated_early = 0; // rays stopped by the opacity threshold
  std::int64_t bisection_iterations = 0;  // field evaluations spent refining isosurface hits
  int threads = 0;
  double isovalue = 0;  // the T the iso and DAS modes used
  // The packet core (set_packet_core): lane-steps it ran and those whose lane held a ray;
  // busy / total is its lane utilisation. Both 0 when every ray took the scalar path.
  std::int64_t packet_lane_steps = 0, packet_busy_lane_steps = 0;
  bool cancelled = false;  // RenderParams::cancel stopped the render before every tile was drawn
  StageTimes times;
  double samples_per_ray() const { return rays ? double(samples) / double(rays) : 0.0; }
};

struct RenderResult {
  ImageF image;                 // premultiplied RGBA, width x height
  std::vector<float> depth_mm;  // iso mode: distance from the ray origin to the hit; +inf on a miss
  RenderStats stats;
};

class PreparedVolume;

// Renders the prepared volume (prepared_volume.h) as seen by a camera fitted to it. The parts
// the render needs -- the gradient table for shading and DAS, the macrocell grid for
// empty-space skipping, the bounded DAS rule's block bounds, the cubic filter's coefficients --
// are the prepared volume's, built on the first render that needs them (timed as that render's
// preprocessing; a concurrent render that waits for the build counts its wait) and reused by
// the next. Throws argument on bad parameters.
RenderResult render(const PreparedVolume& volume, const TransferFunction& tf, const RenderParams& params);
// The same for a caller that renders a volume once: prepares it here (without copying it) and
// builds every part the render needs as its preprocessing. Throws as PreparedVolume does too.
RenderResult render(const Volume& volume, const TransferFunction& tf, const RenderParams& params);

// The slow reference path: the same renderer, but every sample evaluates `field` at the
// sample's world position (mm) instead of interpolating voxels. `geometry` supplies the box,
// spacing and camera fit (its voxels are not read).
using WorldField = std::function<double(Vec3 p_world)>;
RenderResult render_analytic(const Volume& geometry, const WorldField& field, const TransferFunction& tf,
                             const RenderParams& params);

// The fixed-step sampling stage uses AVX2 + FMA kernels where the CPU has them (16-bit
// voxels, trilinear); they give the same values as the scalar path. For tests and
// benchmarks: turn them off or on for renders that start afterwards.
void set_simd_kernels(bool enabled);
bool simd_kernels_available();

// The packet core (src/render/packet/): rays marched 8 (AVX2) or 16 (AVX-512) at a time in
// SIMD lanes, chosen at run time through Google Highway. It renders what it knows -- fixed,
// mip, das and das-iso on 16-bit voxels, trilinear, shaded from the gradient table or
// unshaded, without distance weights, DAS with the nearest step gradient -- bit-identical to
// the scalar per-ray path, which renders everything else and stays the reference. For tests
// and benchmarks: turn it off or on, limit it to one target ("avx2", "avx512"; "auto" lifts
// the limit; false if unknown or absent), and ask which target and width it runs ("AVX2" /
// "AVX3" / "none", 0 lanes when unavailable). DASRAY_PACKET=off|avx2|avx512|auto in the
// environment sets the same for a whole process.
void set_packet_core(bool enabled);
bool packet_core_available();
bool set_packet_target(const char* name);
const char* packet_core_target();
int packet_core_lanes();

}  // namespace dasray
