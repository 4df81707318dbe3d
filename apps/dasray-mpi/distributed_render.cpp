#include "distributed_render.h"

#include <mpi.h>

#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "brick_loader.h"
#include "compositor.h"
#include "dasray/error.h"
#include "dasray/image.h"
#include "mpi_util.h"

namespace dasray::mpi {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// A two-voxel stand-in carrying the whole volume's value range, so the transfer function
// (presets window by the range) is chosen as for the whole volume on every rank.
Volume range_stand_in(ScalarType type, double lo, double hi) {
  Volume v({2, 1, 1}, type);
  v.set_value(0, 0, 0, lo);
  v.set_value(1, 0, 0, hi);
  v.update_range();
  return v;
}

// Per-rank figures for --json, gathered on rank 0.
constexpr int kFigures = 14;

}  // namespace

int run_distributed_render(const cli::RenderJob& job, const MpiOptions& options) {
  const World w = world();
  std::string error;
  const auto load_start = Clock::now();
  GlobalGrid grid;
  try {
    grid = open_grid(job.source);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (any_failed(error)) return 1;
  const bool iso = job.params.mode == RenderMode::iso;
  KdTree tree;
  std::vector<VoxelBox> stored;
  TransferFunction tf;
  Volume brick;
  std::uint64_t bytes_read = 0;
  try {
    // The split's cost needs a transfer function before the value range is known: the
    // stand-in of the type's own range picks the same preset as the data will, near enough.
    const TransferFunction proxy_tf = cli::choose_transfer_function(
        job.tf, grid.whole ? *grid.whole
                           : range_stand_in(grid.type, grid.type == ScalarType::int16 ? -1024 : 0,
                                            grid.type == ScalarType::uint8 ? 255 : 3071));
    tree = kd_split(split_cost(job.source, grid, proxy_tf), w.size);
    const int apron = brick_apron(job.params.step_voxels, iso);
    for (const VoxelBox& b : tree.leaves) stored.push_back(b.empty() ? VoxelBox{} : grow_box(b, apron, grid.grid.dims));
    brick = load_brick(job.source, &grid, stored, &bytes_read);
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double load_ms = ms_since(load_start);  // this rank's own, before waiting for the others
  if (any_failed(error)) return 1;
  // The whole volume's value range, from the bricks (together they hold every voxel).
  const bool has_brick = !tree.leaves[std::size_t(w.rank)].empty();
  double range[2] = {has_brick ? -brick.value_min() : -INFINITY, has_brick ? brick.value_max() : -INFINITY};
  MPI_Allreduce(MPI_IN_PLACE, range, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);

  const auto render_start = Clock::now();
  RenderParams p = job.params;
  ImageF partial{p.width, p.height, 4, std::vector<float>(std::size_t(p.width) * p.height * 4, 0.0f)};
  RenderStats stats;
  try {
    tf = cli::choose_transfer_function(job.tf, range_stand_in(grid.type, -range[0], range[1]));
    if (has_brick) {
      // One rank holds the whole volume: the ordinary render (with empty-space skipping).
      if (w.size > 1)
        p.brick = BrickRegion{grid.grid.dims, grid.grid.origin_mm, tree.leaves[std::size_t(w.rank)],
                              stored[std::size_t(w.rank)], -range[0], range[1]};
      RenderResult r = render(brick, tf, p);
      partial = std::move(r.image);
      stats = r.stats;
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double render_ms = ms_since(render_start);
  if (any_failed(error)) return 1;

  const Camera camera = fitted_camera(p.camera, grid.grid, p.width, p.height);
  const std::vector<int> order = visibility_order(tree, camera, p.camera.orthographic, grid.grid);
  CompositeStats cs;
  const ImageF image = options.composite == "oracle" ? composite_oracle(partial, order, fragment_blend(p.mode), &cs)
                                                     : composite_direct_send(partial, order, fragment_blend(p.mode), &cs);

  const VoxelBox& own = tree.leaves[std::size_t(w.rank)];
  const double mine[kFigures] = {load_ms, render_ms, cs.ms, double(cs.bytes_sent), double(bytes_read),
                                 double(peak_rss_bytes()), double(stats.samples), double(stats.rays),
                                 double(own.lo[0]), double(own.lo[1]), double(own.lo[2]),
                                 double(own.hi[0]), double(own.hi[1]), double(own.hi[2])};
  std::vector<double> all(std::size_t(kFigures) * w.size);
  MPI_Gather(mine, kFigures, MPI_DOUBLE, all.data(), kFigures, MPI_DOUBLE, 0, MPI_COMM_WORLD);

  if (w.rank == 0) {
    try {
      write_png(job.output, to_rgb8(image));
      if (!job.float_output.empty()) write_float_image(job.float_output, image);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (any_failed(error)) return 1;
  if (w.rank != 0) return 0;
  if (job.json) {
    nlohmann::json ranks = nlohmann::json::array();
    for (int r = 0; r < w.size; ++r) {
      const double* f = &all[std::size_t(r) * kFigures];
      ranks.push_back({{"rank", r},
                       {"times_ms", {{"load", f[0]}, {"render", f[1]}, {"composite", f[2]}}},
                       {"bytes_sent", std::uint64_t(f[3])},
                       {"bytes_read", std::uint64_t(f[4])},
                       {"peak_rss_bytes", std::uint64_t(f[5])},
                       {"samples", std::int64_t(f[6])},
                       {"rays", std::int64_t(f[7])},
                       {"brick", {{"lo", {std::int64_t(f[8]), std::int64_t(f[9]), std::int64_t(f[10])}}, {"hi", {std::int64_t(f[11]), std::int64_t(f[12]), std::int64_t(f[13])}}}}});
    }
    const Dims d = grid.grid.dims;
    const nlohmann::json report = {{"mode", job.mode},
                                   {"ranks", w.size},
                                   {"dims", {d.x, d.y, d.z}},
                                   {"transfer_function", tf.name()},
                                   {"load", load_path_name(grid.path)},
                                   {"composite", options.composite},
                                   {"output", job.output},
                                   {"per_rank", ranks}};
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    std::printf("%s -> %s (%dx%d, %s, %s, %d ranks, %s)\n", job.source.describe().c_str(), job.output.c_str(),
                p.width, p.height, job.mode.c_str(), tf.name().c_str(), w.size, load_path_name(grid.path));
  }
  return 0;
}

}  // namespace dasray::mpi
