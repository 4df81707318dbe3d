#pragma once
// The compact gradient table's encoder (gradient_code::encode) in SIMD lanes, for the table
// build: it ran at ~15 ns a voxel in scalar code, a third of a 512^3 first frame.
#include <cstdint>

namespace dasray::packet {

// codes[i] = gradient_code::encode(gx[i], gy[i], gz[i], inv_unit) for i < n, bit for bit.
void encode_gradients(const float* gx, const float* gy, const float* gz, int n, float inv_unit, std::uint32_t* codes);

}  // namespace dasray::packet
