#pragma once
// The bounded DAS rule (march_das_bounded.h) in the packet core's lanes: its own entry point
// beside packet_batch.h's, so the fixed and paper-rule marches stay as they are.
#include "packet_batch.h"

namespace dasray::packet {

// Marches every ray of `batch` with the bounded rule (scene.ctx->das_bounds set; with or
// without pre-integration; das or das-iso): the image, depths and counters of
// march_das_bounded, bit for bit.
void march_das_bounded(const FixedScene& scene, const RayBatch& batch, BatchOut* out);

}  // namespace dasray::packet
