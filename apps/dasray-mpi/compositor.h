#pragma once
// Sort-last compositing across ranks of the premultiplied partial images.
//
// direct_send: the image is cut into one stripe of rows per rank; each rank clips its partial
// image to its footprint (the rectangle of pixels it drew), sends each stripe's part of it to
// the stripe's owner in one MPI_Alltoallv, the owners blend their <= N fragments in visibility
// order, and MPI_Gatherv collects the stripes on rank 0.
//
// oracle (tests only): a non-commutative MPI_Op "over" reduced on a communicator ordered by
// visibility. Plain collectives, so the result is what MPI guarantees; Open MPI 4.1 runs a
// non-commutative reduction through one rank, which is why it is not the production path.
#include <cstdint>
#include <vector>

#include "dasray/image.h"
#include "dasray/sort_last.h"

namespace dasray::mpi {

struct CompositeStats {
  std::uint64_t bytes_sent = 0;  // to other ranks, exchange and gather together
  double ms = 0;
};

// `order`: the ranks front to back. Returns the full image on rank 0 (an empty one elsewhere).
ImageF composite_direct_send(const ImageF& partial, const std::vector<int>& order, FragmentBlend blend,
                             CompositeStats* stats);
ImageF composite_oracle(const ImageF& partial, const std::vector<int>& order, FragmentBlend blend,
                        CompositeStats* stats);

}  // namespace dasray::mpi
