#pragma once
// The compact gradient code: a voxel's gradient in 3 bytes (half of the int16 x 3 table),
// so the table meets the peak-memory target and a SIMD lane fetches a corner's whole
// gradient with one 32-bit gather instead of two.
//
//   byte 0, byte 1: the direction as an octahedral point (Cigolle et al., JCGT 2014), int8
//                   snorm x and y in steps of 1/127; the lower hemisphere folded;
//   byte 2:         the length along that (unnormalised) octahedral vector as a tiny
//                   float: 4 exponent and 4 mantissa bits, i.e. float bits 19..26.
//
// decode() is x * m, y * m, z * m with (x, y, z) the octahedral point and m the length, so
// no normalisation is needed per corner, and corners keep their magnitudes as weights when
// interpolated (unlike a unit-normal code). Worst angular error 0.6-1 degree (8+8 bits,
// tested), length within 1/32. The scalar decode below and the packet core's SIMD decode
// perform the same float operations, so both paths give the same gradient bit for bit.
#include <bit>
#include <cmath>
#include <cstdint>

#include "dasray/sampling.h"

namespace dasray::gradient_code {

inline constexpr float kOctStep = 1.0f / 127.0f;
// The length byte, shifted into float bits 19..26, reads as 2^(e - 127) (1 + f / 16) with
// e in 1..15; times 2^126 that is 1 .. 31744 units (code 0: exactly 0).
inline constexpr std::uint32_t kLengthMask = 0x07f80000u;
inline constexpr float kLengthLift = 0x1p126f;
// The length unit is range / kLengthUnits: a central difference is at most range / 2 per
// axis, so the length along the octahedral vector (|g| / |o| <= 1.5 range) stays below
// 24576 units, inside the code's range.
inline constexpr float kLengthUnits = 16384.0f;

// The octahedral point (unnormalised) of the direction bytes.
[[gnu::always_inline]] inline Vec3f octahedral(std::uint32_t code) {
  const float x = static_cast<float>(static_cast<std::int8_t>(code & 0xffu)) * kOctStep;
  const float y = static_cast<float>(static_cast<std::int8_t>((code >> 8) & 0xffu)) * kOctStep;
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float z = (1.0f - ax) - ay;
  if (z < 0.0f) return {std::copysign(1.0f - ay, x), std::copysign(1.0f - ax, y), z};
  return {x, y, z};
}

// The gradient of a code in length units (multiply by the table's unit for index units).
[[gnu::always_inline]] inline Vec3f decode(std::uint32_t code) {
  const Vec3f o = octahedral(code);
  const float m = std::bit_cast<float>((code << 3) & kLengthMask) * kLengthLift;
  return {o.x * m, o.y * m, o.z * m};
}

// The code of gradient g (index units) for a table whose unit is 1 / inv_unit.
std::uint32_t encode(float gx, float gy, float gz, float inv_unit);

// The angle in degrees between g and its decoded gradient (0 for a zero gradient coded as 0);
// for tests and the table's error statement.
double angular_error_deg(float gx, float gy, float gz, float inv_unit);

}  // namespace dasray::gradient_code
