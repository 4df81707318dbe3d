#pragma once
// dasray-mpi render: the `render` job on every rank, one brick each (docs/DISTRIBUTED.md).
#include <string>

#include "render_job.h"

namespace dasray::mpi {

struct MpiOptions {
  std::string composite = "direct";  // direct (direct send) or oracle (plain collectives, for tests)
};

// Collective. Returns the exit code every rank should return (0, or 1 after one rank printed
// the one-line error); rank 0 writes the PNG (atomically) and the report.
int run_distributed_render(const cli::RenderJob& job, const MpiOptions& options);

}  // namespace dasray::mpi
