// BlockRaySetup::setup (block_ray_setup.h) compiled once per SIMD target by Highway's
// foreach_target and chosen at run time: its plain loops over the block's 16 pixels vectorise
// to the target's width. Built with -ffp-contract=off (as every file here), so each target gives
// the baseline's doubles bit for bit (tests/block_ray_setup_test.cpp).
#include "render/block_ray_setup.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/block_ray_setup.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

void SetupBlock(const BlockRaySetup& setup, int bx, int by, BlockRays* rays) { setup.setup_here(bx, by, rays); }

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray {
namespace packet {
HWY_EXPORT(SetupBlock);
}  // namespace packet

void BlockRaySetup::setup(int bx, int by, BlockRays* r) const { HWY_DYNAMIC_DISPATCH(packet::SetupBlock)(*this, bx, by, r); }

}  // namespace dasray
#endif  // HWY_ONCE
