#pragma once
// The packet DAS march's lane expf (das_alpha-inl.h), for its test.
#include <cstdint>

namespace dasray::packet {

// Over the float bit patterns from_bits, from_bits + stride, ... <= to_bits: how many the
// dispatched target's lane expf gives other bits than std::exp for (lanes of expf's fast path);
// -1 when that target takes std::exp per lane (no FMA lanes, or its run-time check failed).
std::int64_t expf_lane_mismatches(std::uint32_t from_bits, std::uint32_t to_bits, std::uint32_t stride);

}  // namespace dasray::packet
