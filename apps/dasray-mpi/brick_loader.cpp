#include "brick_loader.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>

#include "dasray/error.h"
#include "dasray/io_box.h"
#include "dasray/phantom.h"
#include "mpi_util.h"

namespace dasray::mpi {

const char* load_path_name(LoadPath p) {
  return p == LoadPath::phantom ? "phantom" : (p == LoadPath::partial_read ? "partial-read" : "rank0-scatter");
}

GlobalGrid open_grid(const cli::VolumeSource& source) {
  if (source.input.empty() == source.phantom.empty())
    throw Error(ErrorKind::argument, "give either an input file or --phantom NAME (not both)");
  GlobalGrid g;
  if (!source.phantom.empty()) {
    // One voxel of the phantom gives its placement (shepp-logan builds just that voxel).
    const Volume corner = make_phantom_box(source.phantom, source.phantom_size, VoxelBox{{0, 0, 0}, {1, 1, 1}});
    const std::int64_t n = source.phantom_size;
    g.grid = {{n, n, n}, corner.origin_mm(), corner.spacing_mm(), corner.direction()};
    g.type = corner.type();
    g.path = LoadPath::phantom;
    return g;
  }
  if (source.resample_dims.empty() && !source.is_dicom()) {
    if (const std::optional<VolumeHeader> h = read_partial_header(source.input, source.raw_layout())) {
      g.grid = h->grid;
      g.type = h->type;
      g.path = LoadPath::partial_read;
      return g;
    }
  }
  // Rank 0 reads it whole and tells the others the grid.
  g.path = LoadPath::rank0_scatter;
  std::string error;
  std::vector<double> header(17, 0.0);
  if (world().rank == 0) {
    try {
      g.whole = source.load();
      const Volume& v = *g.whole;
      const Dims d = v.dims();
      header = {double(d.x), double(d.y), double(d.z), double(int(v.type())), v.origin_mm().x, v.origin_mm().y,
                v.origin_mm().z, v.spacing_mm().x, v.spacing_mm().y, v.spacing_mm().z};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) header.push_back(v.direction().m[r][c]);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (any_failed(error)) throw Error(ErrorKind::io, "reported above");
  broadcast_doubles(&header);
  g.grid.dims = {std::int64_t(header[0]), std::int64_t(header[1]), std::int64_t(header[2])};
  g.type = ScalarType(int(header[3]));
  g.grid.origin_mm = {header[4], header[5], header[6]};
  g.grid.spacing_mm = {header[7], header[8], header[9]};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g.grid.direction.m[r][c] = header[10 + 3 * r + c];
  return g;
}

CostGrid split_cost(const cli::VolumeSource& source, const GlobalGrid& g, const TransferFunction& tf) {
  const Dims d = g.grid.dims;
  if (g.path == LoadPath::phantom) {
    constexpr int kCell = 16;
    const int m = int((source.phantom_size + kCell - 1) / kCell);
    if (m < 2) return uniform_cost(d);
    return rescale_cost(visible_cost(make_phantom(source.phantom, m), tf, 1), d, kCell);
  }
  if (g.path == LoadPath::rank0_scatter) {
    CostGrid c = uniform_cost(d);
    if (world().rank == 0) c = visible_cost(*g.whole, tf);
    broadcast_doubles(&c.cost);
    return c;
  }
  return uniform_cost(d);
}

Volume load_brick(const cli::VolumeSource& source, GlobalGrid* g, const std::vector<VoxelBox>& stored,
                  std::uint64_t* bytes_read) {
  const World w = world();
  const VoxelBox& box = stored[std::size_t(w.rank)];
  *bytes_read = 0;
  if (g->path == LoadPath::phantom) return box.empty() ? Volume{} : make_phantom_box(source.phantom, source.phantom_size, box);
  if (g->path == LoadPath::partial_read) return box.empty() ? Volume{} : read_volume_box(source.input, source.raw_layout(), box, bytes_read);
  // Rank 0 sends each rank its box, in pieces under 1 GiB (MPI counts are ints).
  constexpr std::size_t kPiece = std::size_t(1) << 30;
  Volume mine;
  if (w.rank == 0) {
    for (int r = 0; r < w.size; ++r) {
      if (stored[std::size_t(r)].empty()) continue;
      Volume part = copy_box(*g->whole, stored[std::size_t(r)]);
      if (r == 0) {
        mine = std::move(part);
        continue;
      }
      const auto bytes = part.bytes();
      for (std::size_t at = 0; at < bytes.size(); at += kPiece)
        MPI_Send(bytes.data() + at, int(std::min(kPiece, bytes.size() - at)), MPI_BYTE, r, 7, MPI_COMM_WORLD);
    }
    g->whole.reset();
  } else if (!box.empty()) {
    const Vec3 lo{double(box.lo[0]), double(box.lo[1]), double(box.lo[2])};
    mine = Volume({box.extent(0), box.extent(1), box.extent(2)}, g->type, g->grid.spacing_mm,
                  g->grid.origin_mm + g->grid.direction * mul(lo, g->grid.spacing_mm));
    mine.set_direction(g->grid.direction);
    const auto bytes = mine.bytes();
    for (std::size_t at = 0; at < bytes.size(); at += kPiece)
      MPI_Recv(bytes.data() + at, int(std::min(kPiece, bytes.size() - at)), MPI_BYTE, 0, 7, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
    mine.update_range();
  }
  return mine;
}

}  // namespace dasray::mpi
