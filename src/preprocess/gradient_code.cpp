#include "dasray/gradient_code.h"

#include <algorithm>

namespace dasray::gradient_code {
namespace {

// x in [-1, 1] to the nearest snorm8 step (round half away from zero).
inline std::uint32_t snorm8(float x) {
  const int i = static_cast<int>(x * 127.0f + (x >= 0.0f ? 0.5f : -0.5f));
  return static_cast<std::uint32_t>(static_cast<std::uint8_t>(static_cast<std::int8_t>(std::clamp(i, -127, 127))));
}

// A length in units (>= 0) to the byte whose decode is nearest (floats round to nearest in
// their bits' order, so rounding the bits rounds the value, across exponents too).
inline std::uint32_t length_byte(float units) {
  if (!(units >= 0.5f)) return 0;  // below half the smallest length (1 unit): zero
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(units * (1.0f / kLengthLift));
  const std::uint32_t byte = (bits + (1u << 18)) >> 19;
  return std::min<std::uint32_t>(byte, 255u);
}

}  // namespace

std::uint32_t encode(float gx, float gy, float gz, float inv_unit) {
  const float l1 = std::fabs(gx) + std::fabs(gy) + std::fabs(gz);
  if (!(l1 > 0.0f)) return 0;
  float x = gx / l1, y = gy / l1;
  if (gz < 0.0f) {
    const float fx = std::copysign(1.0f - std::fabs(y), x), fy = std::copysign(1.0f - std::fabs(x), y);
    x = fx, y = fy;
  }
  const std::uint32_t direction = snorm8(x) | snorm8(y) << 8;
  const Vec3f o = octahedral(direction);
  const float length = std::sqrt(gx * gx + gy * gy + gz * gz) / std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z);
  const std::uint32_t length_code = length_byte(length * inv_unit);
  return length_code == 0 ? 0 : direction | length_code << 16;
}

double angular_error_deg(float gx, float gy, float gz, float inv_unit) {
  const Vec3f d = decode(encode(gx, gy, gz, inv_unit));
  const double a = std::sqrt(double(gx) * gx + double(gy) * gy + double(gz) * gz);
  const double b = std::sqrt(double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z);
  if (a == 0 || b == 0) return a == b ? 0.0 : 180.0;
  const double c = (double(gx) * d.x + double(gy) * d.y + double(gz) * d.z) / (a * b);
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

}  // namespace dasray::gradient_code
