#pragma once
// Where a rank's brick comes from: synthesised (--phantom), read in part from the file
// (raw, raw NRRD, raw MetaImage), or read whole by rank 0 and sent out (everything else).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dasray/brick.h"
#include "dasray/sort_last.h"
#include "volume_source.h"

namespace dasray::mpi {

enum class LoadPath { phantom, partial_read, rank0_scatter };
const char* load_path_name(LoadPath path);

// The grid, and how its bricks will be loaded. Collective; throws dasray::Error (the same on
// every rank for a bad source, since every rank reads the same header).
struct GlobalGrid {
  GridPlacement grid;
  ScalarType type = ScalarType::uint8;
  LoadPath path = LoadPath::partial_read;
  std::optional<Volume> whole;  // rank 0 only, for rank0_scatter
};
GlobalGrid open_grid(const cli::VolumeSource& source);

// The cost the split balances: the visible voxels of a 1/16-scale phantom, of the whole
// volume (rank 0 has it), or the voxel count where only bricks are ever read.
CostGrid split_cost(const cli::VolumeSource& source, const GlobalGrid& g, const TransferFunction& proxy_tf);

// This rank's voxels `stored` (collective for rank0_scatter). `bytes_read` counts file bytes.
Volume load_brick(const cli::VolumeSource& source, GlobalGrid* g, const std::vector<VoxelBox>& stored_of_rank,
                  std::uint64_t* bytes_read);

}  // namespace dasray::mpi
