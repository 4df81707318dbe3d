// render(): validates parameters, builds the per-render context (the preprocessing stage),
// then casts one ray per pixel over 16x16 tiles in parallel.
#include "dasray/render.h"


#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <thread>

#include "dasray/error.h"
#include "dasray/names.h"
#include "fields.h"
#include "dasray/gradient_table.h"
#include "dasray/macrocell_grid.h"
#include "dasray/pixel_ray.h"
#include "dasray/prepared_volume.h"
#include "march.h"
#include "brick_march.h"
#include "cell_levels.h"
#include "march_das.h"
#include "march_das_bounded.h"
#include "packet/march_das_bounded_packet.h"
#include "packet/march_fixed_preint_packet.h"
#include "march_preintegrated.h"
#include "das_bounded_rule.h"
#include "dasray/das_bounds.h"
#include "dasray/preintegration.h"
#include "march_gradient_opacity.h"
#include "march_labels.h"
#include "march_projection.h"
#include "block_ray_setup.h"
#include "packet/packet_batch.h"
#include "ray_clip.h"
#include "util/parallel.h"

namespace dasray {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kTile = 16;
// DASRAY_PACKET=off|avx2|avx512|auto picks the packet core's use for a whole process (for
// benchmarks and comparisons through the CLI); set_packet_core() overrides it.
bool packet_core_from_environment() {
  const char* env = std::getenv("DASRAY_PACKET");
  if (env == nullptr) return true;
  if (std::string_view(env) == "off") return false;
  if (!packet::force_target(env))
    std::fprintf(stderr, "dasray: DASRAY_PACKET=%s: expected off, avx2, avx512 or auto (or the CPU lacks it)\n", env);
  return true;
}
std::atomic<bool> g_packet_core{packet_core_from_environment()};

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void validate(const RenderParams& p) {
  auto bad = [](const std::string& what) { throw Error(ErrorKind::argument, what); };
  if (p.width <= 0 || p.height <= 0 || p.width > 16384 || p.height > 16384)
    bad("image size " + std::to_string(p.width) + "x" + std::to_string(p.height) + ": expected 1..16384 per side");
  if (!(p.step_voxels >= 1e-3 && p.step_voxels <= 64))
    bad("step " + std::to_string(p.step_voxels) + ": expected 0.001..64 voxels");
  if (!(p.termination_opacity > 0 && p.termination_opacity <= 1))
    bad("termination opacity " + std::to_string(p.termination_opacity) + ": expected (0, 1]");
  if (p.threads < 0 || p.threads > 1024) bad("threads " + std::to_string(p.threads) + ": expected 0..1024");
  if (p.iso_refine_iterations < 0 || p.iso_refine_iterations > 64)
    bad("iso refinement iterations: expected 0..64");
  validate_distance_params(p.distance);
  validate_clip(p);
  const DasParams& d = p.das;
  if (!(d.d1 > 0 && d.d2 >= d.d1 && d.d2 <= 64))
    bad("DAS steps D1 " + std::to_string(d.d1) + ", D2 " + std::to_string(d.d2) + ": expected 0 < D1 <= D2 <= 64 voxels");
  if (!(d.d_material >= 0)) bad("DAS material step: expected >= 0 voxels");
  if (!(d.epsilon > 0) || d.max_iterations < 0 || d.max_iterations > 64)
    bad("DAS bisection: expected epsilon > 0 and 0..64 iterations");
  if (!(d.tolerance > 0 && d.tolerance <= 1)) bad("DAS tolerance " + std::to_string(d.tolerance) + ": expected (0, 1]");
  if (d.step_gradient == Filter::cubic) bad("DAS step gradient: nearest or trilinear (the gradient table's lookups)");
  if (p.filter == Filter::cubic && p.brick) throw Error(ErrorKind::unsupported, "--filter cubic: not in brick (sort-last) renders");
  // The bounded rule's block bounds hold for the trilinear field; the spline can overshoot them.
  if (p.filter == Filter::cubic && (p.mode == RenderMode::das || p.mode == RenderMode::das_iso) && d.rule == DasRule::bounded)
    throw Error(ErrorKind::unsupported, "--filter cubic: not with --das-rule bounded (its bounds are the trilinear field's)");
}

// The preprocessing stage of the baseline: classification table and ray-space constants.
RayContext make_context(const Volume& geometry, const TransferFunction& tf, const RenderParams& p,
                        const TfTable& table, double isovalue) {
  RayContext ctx;
  ctx.table = &table;
  ctx.voxel_mm = static_cast<float>(voxel_length_mm(geometry));
  ctx.step_mm = static_cast<float>(p.step_voxels) * ctx.voxel_mm;
  ctx.nominal_alpha.resize(table.entries.size());
  for (std::size_t i = 0; i < table.entries.size(); ++i)
    ctx.nominal_alpha[i] = 1.0f - std::exp(-table.entries[i].a * ctx.step_mm / ctx.voxel_mm);
  ctx.termination_depth_mm = p.early_termination && p.termination_opacity < 1
                                 ? static_cast<float>(-std::log(1.0 - p.termination_opacity)) * ctx.voxel_mm
                                 : INFINITY;
  ctx.shading = p.shading;
  for (int i = 0; i <= RayContext::kSpecularSteps; ++i)
    ctx.specular_table[i] = std::pow(float(i) / RayContext::kSpecularSteps, p.shading.shininess);
  const Vec3 sp = geometry.spacing_mm();
  ctx.inv_spacing2 = {float(1 / (sp.x * sp.x)), float(1 / (sp.y * sp.y)), float(1 / (sp.z * sp.z))};
  const double iso = std::isnan(isovalue) ? tf.first_opaque_value() : isovalue;
  ctx.isovalue = static_cast<float>(iso);
  const Rgba c = tf.evaluate(iso);
  ctx.iso_color = {c.r, c.g, c.b, 1.0f};
  ctx.iso_refine_iterations = p.iso_refine_iterations;
  ctx.das_d1_mm = p.das.d1 * ctx.voxel_mm;
  ctx.das_d2_mm = p.das.d2 * ctx.voxel_mm;
  ctx.das_material_mm = (p.das.d_material > 0 ? std::fmin(p.das.d_material, p.das.d2) : p.das.d2) * ctx.voxel_mm;
  ctx.das_epsilon_mm = p.das.epsilon * ctx.voxel_mm;
  ctx.das_max_iterations = p.das.max_iterations;
  ctx.distance = p.distance;
  ctx.distance_weighted = p.distance.fn != DistanceFunction::none;
  ctx.inv_diagonal_mm = static_cast<float>(1.0 / (2.0 * world_radius(geometry)));
  ctx.mip_lo = static_cast<float>(tf.value_lo());
  ctx.mip_scale = tf.value_hi() > tf.value_lo() ? static_cast<float>(1.0 / (tf.value_hi() - tf.value_lo())) : 1.0f;
  // das-iso draws a surface and the projections read values only: for them it changes nothing.
  if (tf.has_gradient_opacity() && (p.mode == RenderMode::fixed || p.mode == RenderMode::das)) {
    if (p.brick) throw Error(ErrorKind::unsupported, "gradient opacity: not in brick (sort-last) renders yet");
    if (p.mode == RenderMode::das && p.das.rule == DasRule::bounded)
      throw Error(ErrorKind::unsupported, "gradient opacity: not with --das-rule bounded yet (use --das-rule paper)");
    ctx.gradient_opacity = &tf;
  }
  // A gradient in index units (value per voxel) becomes value per mm: divide by spacing,
  // then rotate by the direction cosines.
  const Vec3 s = geometry.spacing_mm();
  const Mat3& d = geometry.direction();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ctx.world_from_index_gradient.m[i][j] = d.m[i][j] / s[j];
  return ctx;
}

// Where the rays come from and what box they meet: the volume's own camera fit and box, or for
// a brick (RenderParams::brick) the whole volume's camera and either the whole box (the
// global-lattice modes) or the brick's owned box in its own index space (DAS).
struct RayFrame {
  Camera camera;
  Box box;
  Vec3 origin_mm;  // world position of the index space's voxel (0, 0, 0)
  // DAS bricks: the whole volume's box in the brick's index space. A ray entering the brick
  // through an inner face starts its chain on the face (no jitter), so no piece is lost there.
  std::optional<Box> whole_box;
};

RayFrame volume_frame(const Volume& v, const RenderParams& p) {
  return {Camera::fit(p.camera, v, p.width, p.height), index_box(v), v.origin_mm(), std::nullopt};
}

RayFrame brick_frame(const Volume& v, const RenderParams& p) {
  const BrickRegion& b = *p.brick;
  const Dims g = b.global_dims;
  const GridPlacement grid{g, b.global_origin_mm, v.spacing_mm(), v.direction()};
  RayFrame f{fitted_camera(p.camera, grid, p.width, p.height), {{-0.5, -0.5, -0.5}, {g.x - 0.5, g.y - 0.5, g.z - 0.5}},
             b.global_origin_mm, std::nullopt};
  if (p.mode == RenderMode::das || p.mode == RenderMode::das_iso) {
    const Vec3 shift{double(b.stored.lo[0]), double(b.stored.lo[1]), double(b.stored.lo[2])};
    for (int a = 0; a < 3; ++a) {
      f.box.lo[a] = std::max(f.box.lo[a], double(b.owned.lo[a]) - 0.5) - shift[a];
      f.box.hi[a] = std::min(f.box.hi[a], double(b.owned.hi[a]) - 0.5) - shift[a];
    }
    f.origin_mm = b.global_origin_mm + v.direction() * mul(shift, v.spacing_mm());
    f.whole_box = Box{{-0.5 - shift.x, -0.5 - shift.y, -0.5 - shift.z}, {g.x - 0.5 - shift.x, g.y - 0.5 - shift.y, g.z - 0.5 - shift.z}};
  }
  return f;
}

// World ray -> index-space ray; t keeps measuring world mm.
IndexRay to_index(const Ray& ray, const Volume& geometry, const RayFrame& frame) {
  const Mat3 index_from_world = geometry.direction().transposed();
  const Vec3 s = geometry.spacing_mm();
  const Vec3 o = div(index_from_world * (ray.origin - frame.origin_mm), s);
  const Vec3 d = div(index_from_world * ray.direction, s);
  return {{float(o.x), float(o.y), float(o.z)}, {float(d.x), float(d.y), float(d.z)}};
}

bool is_das(RenderMode mode) { return mode == RenderMode::das || mode == RenderMode::das_iso; }

template <class Field>
struct IsPacketField : std::false_type {};
template <class T>
struct IsPacketField<VoxelField<T, Filter::trilinear>>
    : std::bool_constant<std::is_same_v<T, std::int16_t> || std::is_same_v<T, std::uint16_t> ||
                         std::is_same_v<T, std::uint8_t>> {};

// "Packet core only for what it knows": the fixed, iso, das and das-iso modes on 8- and 16-bit voxels,
// trilinear, shaded from the gradient table or unshaded, no distance weights, DAS with the
// nearest step gradient or the bounded rule (with or without pre-integration); and MIP on the
// same voxels; all within 32-bit gather offsets.
// Anything else (other modes, options added later) stays on the scalar per-ray path.
template <class Field>
bool packet_scene_for(const Field& field, const Volume& volume, const RayContext& ctx, const RenderParams& p,
                      const GradientTable* gradients, packet::FixedScene* scene) {
  if constexpr (IsPacketField<Field>::value) {
    const auto& g = field.grid;
    const std::int64_t voxels = std::int64_t(g.nx) * g.ny * g.nz;
    const bool fits = g.nx >= 2 && voxels >= 4 && voxels < (std::int64_t(1) << 31) / 6;
    if (!g_packet_core.load() || !packet::fixed_available() || !fits) return false;
    // Bricks of a sort-last render and gradient-magnitude opacity have their own scalar loops.
    if (p.brick || ctx.gradient_opacity || ctx.labels) return false;
    // The bounded DAS rule and pre-integrated fixed steps have their own marches in lanes;
    // the paper's rule with pre-integration runs on the scalar path.
    const bool bounded = ctx.das_bounds != nullptr;
    if (ctx.preintegration && !bounded && p.mode != RenderMode::fixed) return false;
    const bool mip = p.mode == RenderMode::mip, das = is_das(p.mode);
    const bool table_shading = !ctx.shading.enabled || ctx.shading_table != nullptr;
    if (!mip && !table_shading) return false;
    if (ctx.distance_weighted && !mip) return false;
    if (das && !bounded &&
        (p.das.step_gradient != Filter::nearest || gradients == nullptr || gradients->empty() ||
         std::isnan(ctx.isovalue)))
      return false;
    if (!mip && !das && p.mode != RenderMode::fixed && p.mode != RenderMode::iso) return false;
    const bool shaded = !mip && ctx.shading.enabled;
    // The paper's rule steps with `gradients` and shades with it; the bounded rule reads
    // gradients only to shade.
    const GradientTable* table = das && !bounded ? gradients : (shaded ? ctx.shading_table : nullptr);
    const bool compact = table && table->format() == GradientFormat::compact;
    *scene = {g.voxels, std::is_signed_v<std::remove_cv_t<std::remove_pointer_t<decltype(g.voxels)>>>, g.nx, g.ny, g.nz,
              table && !compact ? table->raw() : nullptr, table ? table->scale() : 1.0f, compact ? table->codes() : nullptr,
              &ctx, mip};
    scene->shaded = shaded;
    scene->first_hit = p.mode == RenderMode::das_iso;
    scene->volume = &volume;
    scene->gradient_table = table;
    scene->voxel_bytes = static_cast<int>(sizeof(*g.voxels));
    if (das && !bounded && ctx.table) packet::find_absorbing_runs(*ctx.table, scene);
    return true;
  }
  return false;
}

// One pixel's ray on the scalar path, set up and marched as every render does it (camera,
// index space, box, crop and clip, jitter; the mode's own loop), cut at `t_limit` mm from the
// ray's origin (INFINITY: the whole ray). The pick probes it with cuts (pixel_ray.h).
struct PixelMarch {
  bool met = false;  // the ray meets what the box, crop and clip keep
  Ray ray;           // the world ray
  double t_enter = 0, t_exit = 0;  // the marched interval, mm along `ray` (after the cut)
  PixelOut out;
};

template <class Field>
PixelMarch march_pixel(const Field& field, const Volume& geometry, const RayFrame& frame, const RayClip& clip,
                       const RayContext& ctx, const RenderParams& p, const GradientTable* gradients, int px, int py,
                       float t_limit, RayCounters* counters) {
  PixelMarch m;
  const std::uint64_t setup = stage_ticks();
  const Ray world_ray = frame.camera.ray(px, py);
  m.ray = world_ray;
  const IndexRay ray = to_index(world_ray, geometry, frame);
  double t_enter, t_exit;
  const Ray index_ray{{ray.origin.x, ray.origin.y, ray.origin.z}, {ray.direction.x, ray.direction.y, ray.direction.z}};
  const bool hit = intersect_box(index_ray, frame.box, &t_enter, &t_exit);
  counters->sampling_ticks += stage_ticks() - setup;
  if (!hit || !clip.narrow(ray, world_ray, &t_enter, &t_exit)) return m;
  m.met = true;
  if (t_limit < t_exit) {
    t_exit = t_limit;
    if (t_exit <= t_enter) return m;  // cut before the entry: nothing marched
  }
  m.t_enter = t_enter, m.t_exit = t_exit;
  ++counters->rays;
  float offset = p.jitter ? pixel_jitter(px, py) : 0.5f;
  double whole_enter, whole_exit;
  if (frame.whole_box && intersect_box(index_ray, *frame.whole_box, &whole_enter, &whole_exit) &&
      t_enter > whole_enter + 1e-4)
    offset = 0.0f;
  const ShadingRay view = make_shading_ray(ctx, world_ray.direction);
  PixelOut& out = m.out;
  if constexpr (requires { field.owned_interval(ray, &t_enter, &t_exit); }) {
    out = march_brick(field, ctx, ray, view, float(t_enter), float(t_exit), offset, p.mode, counters);
  } else switch (p.mode) {
    case RenderMode::fixed:
      out = ctx.labels ? march_fixed_labels(field, ctx, ray, view, float(t_enter), float(t_exit), offset, counters)
            : ctx.preintegration
                ? march_fixed_preintegrated(field, ctx, ray, view, float(t_enter), float(t_exit), offset, counters)
            : ctx.gradient_opacity
                ? march_fixed_gradient_opacity(field, ctx, ray, view, float(t_enter), float(t_exit), offset, counters)
                : march_fixed(field, ctx, ray, view, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::mip:
      out = march_mip(field, ctx, ray, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::minip:
      out = march_minip(field, ctx, ray, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::aip:
      out = march_aip(field, ctx, ray, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::additive:
      out = march_additive(field, ctx, ray, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::iso:
      out = march_iso(field, ctx, ray, view, float(t_enter), float(t_exit), offset, counters);
      break;
    case RenderMode::das:
    case RenderMode::das_iso: {
      const bool first_hit = p.mode == RenderMode::das_iso;
      if (ctx.das_bounds) {
        out = march_das_bounded(field, ctx, ray, view, float(t_enter), float(t_exit), offset, first_hit, counters);
        break;
      }
      out = p.das.step_gradient == Filter::nearest
                ? march_das<Field, Filter::nearest>(field, *gradients, ctx, ray, view, float(t_enter),
                                                    float(t_exit), offset, first_hit, counters)
                : march_das<Field, Filter::trilinear>(field, *gradients, ctx, ray, view, float(t_enter),
                                                      float(t_exit), offset, first_hit, counters);
      break;
    }
  }
  return m;
}

template <class Field>
RenderResult cast_all(const Field& field, const Volume& geometry, const RayContext& ctx, const RenderParams& p,
                      const GradientTable* gradients, Clock::time_point start, double preprocess_ms) {
  const RayFrame frame = p.brick ? brick_frame(geometry, p) : volume_frame(geometry, p);
  const Camera& camera = frame.camera;
  const Box& box = frame.box;
  RenderResult result;
  result.image = {p.width, p.height, 4, std::vector<float>(std::size_t(p.width) * p.height * 4, 0.0f)};
  result.depth_mm.assign(std::size_t(p.width) * p.height, INFINITY);

  const int tiles_x = (p.width + kTile - 1) / kTile, tiles_y = (p.height + kTile - 1) / kTile;
  const int threads = resolve_thread_count(p.threads);
  PerThread<RayCounters> per_thread;
  TickCalibration calibration;
  const RayClip clip(p);
  std::atomic<bool> cancelled{false};
  packet::FixedScene scene;
  const bool packets = packet_scene_for(field, geometry, ctx, p, gradients, &scene);

  // The packet core's tile: the same per-pixel setup as below, done a 4 x 4 pixel block at a
  // time (block_ray_setup.h) into a batch, then marched in lanes.
  const BlockRaySetup block_setup(camera, geometry, frame.origin_mm, box, ctx.world_from_index_gradient);
  auto render_tile_packets = [&](int x0, int y0, RayCounters& counters) {
    const std::uint64_t c0 = stage_ticks();
    packet::RayBatch batch;
    BlockRays rays;
    for (int by = y0; by < std::min(y0 + kTile, p.height); by += 4)
      for (int bx = x0; bx < std::min(x0 + kTile, p.width); bx += 4) {
        const int w = std::min(4, p.width - bx), h = std::min(4, p.height - by);
        block_setup.setup(bx, by, &rays);
        for (int k = 0; k < kSetupBlock; ++k) {
          if ((k & 3) >= w || (k >> 2) >= h) continue;  // outside the image
          double t_enter = rays.t_enter[k], t_exit = rays.t_exit[k];
          if (!rays.hit[k] || !clip.narrow(rays.index_ray(k), rays.world_ray(k), &t_enter, &t_exit)) continue;
          ++counters.rays;
          const int px = bx + (k & 3), py = by + (k >> 2);
          const int i = batch.count++;
          batch.ox[i] = rays.ox[k], batch.oy[i] = rays.oy[k], batch.oz[i] = rays.oz[k];
          batch.dx[i] = rays.dx[k], batch.dy[i] = rays.dy[k], batch.dz[i] = rays.dz[k];
          batch.t0[i] = float(t_enter), batch.t1[i] = float(t_exit);
          batch.offset[i] = p.jitter ? pixel_jitter(px, py) : 0.5f;
          batch.vx[i] = rays.vx[k], batch.vy[i] = rays.vy[k], batch.vz[i] = rays.vz[k];
          batch.pixel[i] = py * p.width + px;
        }
      }
    packet::BatchOut out;
    if (ctx.das_bounds) packet::march_das_bounded(scene, batch, &out);
    else if (is_das(p.mode)) packet::march_das(scene, batch, &out);
    else if (ctx.preintegration) packet::march_fixed_preintegrated(scene, batch, &out);
    else if (p.mode == RenderMode::iso) packet::march_iso(scene, batch, &out);
    else packet::march(scene, batch, &out);
    for (int i = 0; i < batch.count; ++i) {
      float* dst = &result.image.pixels[std::size_t(batch.pixel[i]) * 4];
      dst[0] = out.r[i], dst[1] = out.g[i], dst[2] = out.b[i], dst[3] = out.a[i];
      result.depth_mm[std::size_t(batch.pixel[i])] = out.depth_mm[i];
    }
    counters.bisection_iterations += out.bisection_iterations;
    counters.samples += out.samples;
    counters.terminated_early += out.terminated_early;
    counters.lane_steps += out.lane_steps;
    counters.busy_lane_steps += out.busy_lane_steps;
    counters.sampling_ticks += stage_ticks() - c0;  // the packet core does not split the stages
  };

  auto render_tile = [&](int tile) {
    if (p.cancel && p.cancel->load(std::memory_order_relaxed)) return cancelled.store(true);
    RayCounters& counters = per_thread.local();
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    if (packets) return render_tile_packets(x0, y0, counters);
    for (int py = y0; py < std::min(y0 + kTile, p.height); ++py) {
      for (int px = x0; px < std::min(x0 + kTile, p.width); ++px) {
        const PixelMarch m = march_pixel(field, geometry, frame, clip, ctx, p, gradients, px, py, INFINITY, &counters);
        if (!m.met) continue;
        const PixelOut& out = m.out;
        float* dst = &result.image.pixels[(std::size_t(py) * p.width + px) * 4];
        dst[0] = out.color.r;
        dst[1] = out.color.g;
        dst[2] = out.color.b;
        dst[3] = out.color.a;
        result.depth_mm[std::size_t(py) * p.width + px] = out.depth_mm;
      }
    }
  };
  parallel_ranges(0, tiles_x * tiles_y, [&](int first, int last) {
    for (int tile = first; tile != last; ++tile) render_tile(tile);
  }, threads);

  RenderStats& stats = result.stats;
  stats.pixels = std::int64_t(p.width) * p.height;
  stats.threads = threads;
  stats.isovalue = ctx.isovalue;
  stats.cancelled = cancelled.load();
  std::uint64_t sampling_ticks = 0, drawing_ticks = 0;
  per_thread.for_each([&](const RayCounters& c) {
    stats.rays += c.rays;
    stats.samples += c.samples;
    stats.terminated_early += c.terminated_early;
    stats.bisection_iterations += c.bisection_iterations;
    stats.packet_lane_steps += c.lane_steps;
    stats.packet_busy_lane_steps += c.busy_lane_steps;
    sampling_ticks += c.sampling_ticks;
    drawing_ticks += c.drawing_ticks;
  });
  const double tick_ms = calibration.ticks_per_ms() * threads;
  stats.times.preprocess_ms = preprocess_ms;
  stats.times.sampling_ms = double(sampling_ticks) / tick_ms;
  stats.times.drawing_ms = double(drawing_ticks) / tick_ms;
  stats.times.total_ms = ms_since(start);
  return result;
}

template <class T, Filter F, class Cast>
decltype(auto) render_voxels(const Volume& volume, const RayContext& ctx, const RenderParams& p,
                             const GradientTable* gradients, Clock::time_point start, double preprocess_ms,
                             const Cast& cast) {
  if (p.brick && !(p.mode == RenderMode::das || p.mode == RenderMode::das_iso))
    return cast(BrickField<T, F>(volume, *p.brick, gradients), volume, ctx, p, nullptr, start, preprocess_ms);
  return cast(VoxelField<T, F>(volume), volume, ctx, p, gradients, start, preprocess_ms);
}

// The projections read values only: no shading, no gradients.
bool is_projection(RenderMode mode) {
  return mode == RenderMode::mip || mode == RenderMode::minip || mode == RenderMode::aip ||
         mode == RenderMode::additive;
}

// What a ray looks for decides which cells it may skip; MIP looks at every value.
bool skip_rule_for(RenderMode mode, float isovalue, SkipRule* rule) {
  switch (mode) {
    case RenderMode::fixed: *rule = {true, false, isovalue}; return true;
    case RenderMode::iso: *rule = {false, true, isovalue}; return true;
    case RenderMode::das: *rule = {true, true, isovalue}; return true;
    case RenderMode::das_iso: *rule = {false, true, isovalue}; return true;
    case RenderMode::mip:
    case RenderMode::minip:
    case RenderMode::aip:
    case RenderMode::additive: return false;
  }
  return false;
}

// A brick's volume must hold exactly its stored box, which must hold the owned box, and the
// preprocessing that needs the whole volume (fuzzy enhancement) cannot run on a brick.
void check_brick(const Volume& volume, const RenderParams& p) {
  const BrickRegion& b = *p.brick;
  const Dims d = volume.dims();
  const std::int64_t g[3] = {b.global_dims.x, b.global_dims.y, b.global_dims.z};
  bool ok = d.x == b.stored.extent(0) && d.y == b.stored.extent(1) && d.z == b.stored.extent(2);
  for (int a = 0; a < 3; ++a)
    ok = ok && b.stored.lo[a] >= 0 && b.stored.hi[a] <= g[a] && b.stored.lo[a] <= b.owned.lo[a] &&
         b.owned.lo[a] <= b.owned.hi[a] && b.owned.hi[a] <= b.stored.hi[a];
  if (!ok) throw Error(ErrorKind::argument, "brick: the volume's dims, the stored box and the owned box do not nest");
  if (p.enhance) throw Error(ErrorKind::unsupported, "brick: fuzzy enhancement needs the whole volume");
  // march_brick knows fixed, mip and iso (DAS bricks march as a whole volume does); the other
  // projections would composite as fixed does.
  if (p.mode == RenderMode::minip || p.mode == RenderMode::aip || p.mode == RenderMode::additive)
    throw Error(ErrorKind::unsupported, "brick: mode " + render_mode_name(p.mode) +
                                            ": sort-last renders take fixed, mip, iso, das and das-iso");
}

float brick_inverse_diagonal(const Volume& v, const BrickRegion& b) {
  const Dims g = b.global_dims;
  return static_cast<float>(1.0 / length(mul(Vec3{double(g.x), double(g.y), double(g.z)}, v.spacing_mm())));
}

RenderParams shift_crop(const RenderParams& p) {
  RenderParams q = p;
  if (q.crop) {
    const auto& s = p.brick->stored.lo;
    q.crop = CropBox{p.crop->x0 - s[0], p.crop->x1 - s[0], p.crop->y0 - s[1], p.crop->y1 - s[1], p.crop->z0 - s[2], p.crop->z1 - s[2]};
  }
  return q;
}

// `cell_bytes`: cell_levels' bytes, or the occupancy's own where no march reads the radii.
CellSkipper make_skipper(const MacrocellGrid& grid, const std::uint8_t* cell_bytes, const Volume& volume) {
  const Dims d = volume.dims();
  return {cell_bytes, grid.cells_x(), grid.cells_y(), grid.cells_z(),
          float(d.x - 1), float(d.y - 1), float(d.z - 1)};
}

// Label surfaces are drawn by the fixed mode's per-ray loop, on the volume's own grid.
void check_labels(const LabelScene& labels, const Volume& volume, const RenderParams& p) {
  const Dims l = labels.dims(), v = volume.dims();
  if (!(l == v))
    throw Error(ErrorKind::argument, "labels: grid " + std::to_string(l.x) + "x" + std::to_string(l.y) + "x" +
                                         std::to_string(l.z) + " is not the volume's " + std::to_string(v.x) + "x" +
                                         std::to_string(v.y) + "x" + std::to_string(v.z) + " (labels_on_grid first)");
  if (p.mode != RenderMode::fixed)
    throw Error(ErrorKind::unsupported, "labels: drawn in the fixed (composite) mode only");
  if (p.brick) throw Error(ErrorKind::unsupported, "labels: not drawn in sort-last bricks");
}

// What every render sets up (validation, fuzzy enhancement, the classification table, the
// context, gradients, empty-space skipping, labels, pre-integration: the preprocessing stage),
// then `cast(field, geometry, ctx, params, gradients, start, preprocess_ms)` on the volume's
// own field: cast_all for a whole image, one pixel's ray for a probe (probe_pixel_ray).
template <class Cast>
decltype(auto) set_up_and_cast(const PreparedVolume& prepared, const TransferFunction& tf, const RenderParams& params,
                               const Cast& cast) {
  const Clock::time_point start = Clock::now();
  validate(params);
  if (params.brick) check_brick(prepared.volume(), params);
  // Preprocessing: fuzzy enhancement (§3.1), the classification table and, for DAS, the
  // gradient table (eq. 10). An enhanced copy is prepared afresh, with parts of its own.
  double isovalue = params.isovalue;
  std::optional<PreparedVolume> enhanced;
  if (params.enhance) {
    Volume copy = prepared.volume();
    const FuzzyResult fuzzy = fuzzy_enhance(copy, params.fuzzy);
    if (std::isnan(isovalue)) isovalue = fuzzy.threshold;
    enhanced.emplace(std::move(copy));
  }
  const PreparedVolume& prep = enhanced ? *enhanced : prepared;
  const Volume* source = &prep.volume();
  const TfTable table = params.brick ? TfTable::build(tf, params.brick->value_min, params.brick->value_max)
                                     : TfTable::build(tf, source->value_min(), source->value_max());
  RayContext ctx = make_context(*source, tf, params, table, isovalue);
  if (params.brick) ctx.inv_diagonal_mm = brick_inverse_diagonal(*source, *params.brick);
  // --filter cubic: the spline's coefficients. It shades from its own gradient, and its
  // macrocells hold the coefficients' ranges, which bound every sample of the spline
  // (bspline.h), so skipping stays exact.
  const bool cubic = params.filter == Filter::cubic;
  const Volume* coefficients = cubic ? &prep.bspline_coefficients() : nullptr;
  const GradientTable* gradients = nullptr;
  const bool shade_from_table =
      params.shading.enabled && params.shade_from_table && !is_projection(params.mode) && !cubic;
  if (is_das(params.mode) || shade_from_table)
    gradients = &prep.gradients(params.exact_gradients ? GradientFormat::exact : GradientFormat::compact);
  if (shade_from_table) ctx.shading_table = gradients;
  // A global-lattice brick's field shades from the table itself, in the brick's index space.
  const bool lattice_brick = params.brick && !is_das(params.mode);
  if (lattice_brick) {
    gradients = ctx.shading_table;
    ctx.shading_table = nullptr;
  }
  CellOccupancy occupancy;
  std::vector<std::uint8_t> levels;  // the occupancy with its empty blocks (cell_levels.h)
  std::vector<std::uint8_t> octants;  // iso, fixed: each occupied cell's octants a ray must sample
  SkipRule rule;
  // Lattice bricks skip in the fixed mode only (march_brick); iso brackets must stay as the
  // single-process march without skipping places them.
  if (params.empty_space_skipping && !(lattice_brick && params.mode != RenderMode::fixed) &&
      skip_rule_for(params.mode, ctx.isovalue, &rule)) {
    const MacrocellGrid& cells = cubic ? prep.bspline_macrocells() : prep.macrocells();
    occupancy = CellOccupancy(cells, table, rule);
    // Only the lattice modes read the empty radii (visit_interval); the DAS rules walk the 8^3
    // cells alone (visit_cell reads bit 0, which the occupancy's own 0/1 bytes already are).
    const bool reads_radii = params.mode == RenderMode::fixed || params.mode == RenderMode::iso;
    if (reads_radii) levels = cell_levels(cells, occupancy);
    ctx.skipper = make_skipper(cells, reads_radii ? levels.data() : occupancy.data(), *source);
    // iso and the plain fixed march (march_fixed and its packet core) walk occupied cells by
    // their 4^3 octants (visit_crossing), whose ranges bound the voxels, not the cubic
    // spline's coefficients.
    const bool plain_fixed = params.mode == RenderMode::fixed && !params.brick && !params.labels &&
                             !params.preintegrate && !ctx.gradient_opacity;
    if ((params.mode == RenderMode::iso || plain_fixed) && !cubic) {
      octants = occupied_octants(prep.octant_ranges(), occupancy, table, rule);
      ctx.skipper.octants = octants.data();
    }
  }
  std::optional<LabelMarch> label_march;
  if (params.labels) {
    check_labels(*params.labels, *source, params);
    label_march.emplace(*params.labels, ctx);
    ctx.labels = &*label_march;
  }
  // Pre-integration and the bounded rule's tables (timed as preprocessing).
  PreintegrationTable preintegration;
  SigmaRange sigma_range;
  if (params.preintegrate || (is_das(params.mode) && params.das.rule == DasRule::bounded)) {
    if (params.brick) throw Error(ErrorKind::unsupported, "brick: --preintegrate and --das-rule bounded render whole volumes only");
    if (params.preintegrate && ctx.gradient_opacity)
      throw Error(ErrorKind::unsupported, "--preintegrate: not with gradient-magnitude opacity");
    if (params.preintegrate && params.labels) throw Error(ErrorKind::unsupported, "--preintegrate: not with --labels");
  }
  if (params.preintegrate && (params.mode == RenderMode::fixed || params.mode == RenderMode::das)) {
    preintegration = PreintegrationTable(table);
    ctx.preintegration = &preintegration;
  }
  if (is_das(params.mode) && params.das.rule == DasRule::bounded) {
    sigma_range = SigmaRange(table);
    ctx.das_bounds = &prep.das_bounds();
    ctx.sigma_range = &sigma_range;
    ctx.das_tolerance = params.das.tolerance;
  }
  const double preprocess_ms = ms_since(start);
  // DAS bricks march in the brick's own index space: the crop box moves with it.
  const RenderParams shifted = params.brick && is_das(params.mode) ? shift_crop(params) : RenderParams{};
  const RenderParams& run = params.brick && is_das(params.mode) ? shifted : params;
  if (cubic) return cast(CubicField(*coefficients), *source, ctx, run, gradients, start, preprocess_ms);
  return visit_scalar(source->type(), [&](auto tag) {
    using T = decltype(tag);
    return params.filter == Filter::nearest
               ? render_voxels<T, Filter::nearest>(*source, ctx, run, gradients, start, preprocess_ms, cast)
               : render_voxels<T, Filter::trilinear>(*source, ctx, run, gradients, start, preprocess_ms, cast);
  });
}

}  // namespace

RenderResult render(const PreparedVolume& prepared, const TransferFunction& tf, const RenderParams& params) {
  return set_up_and_cast(prepared, tf, params, [](const auto& field, auto&&... rest) { return cast_all(field, rest...); });
}

void probe_pixel_ray(const PreparedVolume& prepared, const TransferFunction& tf, const RenderParams& params, int px,
                     int py, const PixelRayVisitor& visit) {
  if (px < 0 || py < 0 || px >= params.width || py >= params.height)
    throw Error(ErrorKind::argument, "pixel (" + std::to_string(px) + ", " + std::to_string(py) + ") is outside the " +
                                         std::to_string(params.width) + "x" + std::to_string(params.height) + " image");
  if (params.brick) throw Error(ErrorKind::unsupported, "a pixel's ray: not in brick (sort-last) renders");
  set_up_and_cast(prepared, tf, params, [&](const auto& field, const Volume& geometry, const RayContext& ctx,
                                            const RenderParams& p, const GradientTable* gradients, auto, double) {
    const RayFrame frame = volume_frame(geometry, p);
    const RayClip clip(p);
    RayCounters counters;
    const PixelMarch whole = march_pixel(field, geometry, frame, clip, ctx, p, gradients, px, py, INFINITY, &counters);
    PixelRay ray{whole.met, whole.ray, whole.t_enter, whole.t_exit, ctx.isovalue};
    visit(ray, [&](double t_limit_mm) {
      const PixelMarch cut = march_pixel(field, geometry, frame, clip, ctx, p, gradients, px, py, float(t_limit_mm), &counters);
      return PixelRaySample{cut.out.color, cut.out.depth_mm};
    });
    return 0;
  });
}

RenderResult render(const Volume& volume, const TransferFunction& tf, const RenderParams& params) {
  validate(params);  // bad parameters are named before anything about the volume
  return render(PreparedVolume::borrow(volume), tf, params);
}

RenderResult render_analytic(const Volume& geometry, const WorldField& field, const TransferFunction& tf,
                             const RenderParams& params) {
  const Clock::time_point start = Clock::now();
  validate(params);
  if (is_das(params.mode))
    throw Error(ErrorKind::unsupported, "the analytic reference renders fixed, mip and iso modes only");
  const TfTable table = TfTable::build(tf, tf.value_lo(), tf.value_hi());
  RayContext ctx = make_context(geometry, tf, params, table, params.isovalue);
  PreintegrationTable preintegration;
  if (params.preintegrate && params.mode == RenderMode::fixed && !ctx.gradient_opacity) {
    preintegration = PreintegrationTable(table);
    ctx.preintegration = &preintegration;
  }
  const Dims d = geometry.dims();
  const AnalyticField analytic{&field, geometry.origin_mm(), geometry.direction(), geometry.spacing_mm(),
                               {float(d.x - 1), float(d.y - 1), float(d.z - 1)}};
  return cast_all(analytic, geometry, ctx, params, nullptr, start, ms_since(start));
}

void set_packet_core(bool enabled) { g_packet_core.store(enabled); }
bool packet_core_available() { return packet::fixed_available(); }
bool set_packet_target(const char* name) { return packet::force_target(name); }
const char* packet_core_target() { return packet::target_name(); }
int packet_core_lanes() { return packet::lanes(); }

}  // namespace dasray
