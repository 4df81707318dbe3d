// gradient_code::encode in lanes, compiled once per SIMD target by Highway (like the packet
// core, with contraction off) and written in encode's operation order with IEEE division and
// square root, so every lane gives the scalar code bit for bit (tests/gradient_code_test.cpp).
#include "gradient_encode.h"

#include "dasray/gradient_code.h"

#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/gradient_encode.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// snorm8 of encode: round half away from zero, clamped to +-127.
HWY_INLINE VI snorm8(VF x) {
  const DF df;
  const DI di;
  const VF bias = hn::IfThenElse(hn::Ge(x, hn::Zero(df)), hn::Set(df, 0.5f), hn::Set(df, -0.5f));
  const VI i = hn::ConvertTo(di, hn::Add(hn::Mul(x, hn::Set(df, 127.0f)), bias));
  return hn::Min(hn::Max(i, hn::Set(di, -127)), hn::Set(di, 127));
}

void EncodeGradients(const float* gx, const float* gy, const float* gz, int n, float inv_unit, std::uint32_t* codes) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), step = hn::Set(df, gradient_code::kOctStep);
  int i = 0;
  for (; i + W <= n; i += W) {
    const VF x0 = hn::LoadU(df, gx + i), y0 = hn::LoadU(df, gy + i), z0 = hn::LoadU(df, gz + i);
    const VF l1 = hn::Add(hn::Add(hn::Abs(x0), hn::Abs(y0)), hn::Abs(z0));
    const VF x = hn::Div(x0, l1), y = hn::Div(y0, l1);  // l1 = 0: masked below
    const auto lower = hn::Lt(z0, zero);
    const VI u = snorm8(hn::IfThenElse(lower, hn::CopySign(hn::Sub(one, hn::Abs(y)), x), x));
    const VI v = snorm8(hn::IfThenElse(lower, hn::CopySign(hn::Sub(one, hn::Abs(x)), y), y));
    const VI direction = hn::Or(hn::And(u, hn::Set(di, 0xff)), hn::ShiftLeft<8>(hn::And(v, hn::Set(di, 0xff))));
    // gradient_code::octahedral of those bytes.
    const VF ox0 = hn::Mul(hn::ConvertTo(df, u), step), oy0 = hn::Mul(hn::ConvertTo(df, v), step);
    const VF oz = hn::Sub(hn::Sub(one, hn::Abs(ox0)), hn::Abs(oy0));
    const auto folded = hn::Lt(oz, zero);
    const VF ox = hn::IfThenElse(folded, hn::CopySign(hn::Sub(one, hn::Abs(oy0)), ox0), ox0);
    const VF oy = hn::IfThenElse(folded, hn::CopySign(hn::Sub(one, hn::Abs(ox0)), oy0), oy0);
    const VF g_len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(x0, x0), hn::Mul(y0, y0)), hn::Mul(z0, z0)));
    const VF o_len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(ox, ox), hn::Mul(oy, oy)), hn::Mul(oz, oz)));
    const VF units = hn::Mul(hn::Div(g_len, o_len), hn::Set(df, inv_unit));
    // length_byte: round the bits of units / 2^126 to 8 (float bits 19..26), saturate.
    const VI bits = hn::BitCast(di, hn::Mul(units, hn::Set(df, 1.0f / gradient_code::kLengthLift)));
    VI length = hn::Min(hn::ShiftRight<19>(hn::Add(bits, hn::Set(di, 1 << 18))), hn::Set(di, 255));
    length = hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(units, hn::Set(df, 0.5f))), length);
    const auto kept = hn::And(hn::RebindMask(di, hn::Gt(l1, zero)), hn::Ne(length, hn::Zero(di)));
    const VI code = hn::IfThenElseZero(kept, hn::Or(direction, hn::ShiftLeft<16>(length)));
    hn::StoreU(code, di, reinterpret_cast<std::int32_t*>(codes + i));
  }
  for (; i < n; ++i) codes[i] = gradient_code::encode(gx[i], gy[i], gz[i], inv_unit);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(EncodeGradients);

void encode_gradients(const float* gx, const float* gy, const float* gz, int n, float inv_unit, std::uint32_t* codes) {
  HWY_DYNAMIC_DISPATCH(EncodeGradients)(gx, gy, gz, n, inv_unit, codes);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
