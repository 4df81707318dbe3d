#pragma once
// Fixed-step compositing with pre-integrated classification (march_preintegrated.h) in the
// packet core's lanes: its own entry point beside packet_batch.h's march().
#include "packet_batch.h"

namespace dasray::packet {

// Marches every ray of `batch` as march_fixed_preintegrated does (scene.ctx->preintegration
// set, fixed mode): the image and counters of that march, bit for bit.
void march_fixed_preintegrated(const FixedScene& scene, const RayBatch& batch, BatchOut* out);

}  // namespace dasray::packet
