// march_das's length-corrected opacity, 1 - exp(-sigma * length / voxel_mm), for every lane
// at once. The scalar path calls std::exp; called per lane inside the packet step, each call
// made the compiler spill and reload the step's live vectors around it (all vector registers
// are caller-saved) and wrote the lanes' alphas back one by one. Here the exponential is
// glibc's expf (sysdeps/ieee754/flt-32/e_expf.c, the FMA variant its ifunc picks on every CPU
// with AVX2) done in double lanes with the same operations and constants, so each lane gets
// std::exp's float bit for bit. That equality is checked once at run time against std::exp
// (another libm, or a libm that picked another variant, fails it), and the lanes fall back to
// std::exp per lane; lanes outside expf's fast range (|x| >~ 88, NaN) always do. Compiled once
// per Highway target, like packet_ops-inl.h.
#if defined(DASRAY_DAS_ALPHA_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_DAS_ALPHA_INL_H_
#undef DASRAY_DAS_ALPHA_INL_H_
#else
#define DASRAY_DAS_ALPHA_INL_H_
#endif

#include <cmath>
#include <cstdint>
#include <cstring>

#include <hwy/highway.h>

#include "render/packet/packet_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// march_das's length-corrected opacity of a piece of optical density sigma and `length` mm.
inline float das_piece_alpha(const RayContext& ctx, float sigma, float length) {
  return (1.0f - std::exp(-sigma * length / ctx.voxel_mm)) * 1.0f;
}

// Only targets with FMA (AVX2, AVX-512) run the lanes' expf; the others call std::exp.
#undef DASRAY_DAS_EXPF_LANES
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
#define DASRAY_DAS_EXPF_LANES 1
#else
#define DASRAY_DAS_EXPF_LANES 0
#endif

#if DASRAY_DAS_EXPF_LANES
// glibc's __exp2f_data: 2^(i/32) with i << 47 taken off its bits, then N/ln2, the shift and the
// polynomial (C[0], C[1], C[2] scaled for N = 32).
alignas(64) inline constexpr std::uint64_t kExpfTable[32] = {
    0x3ff0000000000000, 0x3fefd9b0d3158574, 0x3fefb5586cf9890f, 0x3fef9301d0125b51, 0x3fef72b83c7d517b,
    0x3fef54873168b9aa, 0x3fef387a6e756238, 0x3fef1e9df51fdee1, 0x3fef06fe0a31b715, 0x3feef1a7373aa9cb,
    0x3feedea64c123422, 0x3feece086061892d, 0x3feebfdad5362a27, 0x3feeb42b569d4f82, 0x3feeab07dd485429,
    0x3feea47eb03a5585, 0x3feea09e667f3bcd, 0x3fee9f75e8ec5f74, 0x3feea11473eb0187, 0x3feea589994cce13,
    0x3feeace5422aa0db, 0x3feeb737b0cdc5e5, 0x3feec49182a3f090, 0x3feed503b23e255d, 0x3feee89f995ad3ad,
    0x3feeff76f2fb5e47, 0x3fef199bdd85529c, 0x3fef3720dcef9069, 0x3fef5818dcfba487, 0x3fef7c97337b9b5f,
    0x3fefa4afa2a490da, 0x3fefd0765b6e4540};
inline constexpr std::uint64_t kExpfInvLn2N = 0x40471547652b82fe, kExpfShift = 0x4338000000000000;
inline constexpr std::uint64_t kExpfC0 = 0x3ebc6af84b912394, kExpfC1 = 0x3f2ebfce50fac4f3, kExpfC2 = 0x3f962e42ff0c52d6;

// expf of half a float vector, in double lanes: e_expf.c's fast path, operation for operation.
template <class DH>
HWY_INLINE hn::Vec<DH> expf_half(DH dh, hn::Vec<DH> x) {
  const hn::Rebind<double, DH> dd;
  const hn::RebindToUnsigned<decltype(dd)> du;
  const hn::RebindToSigned<decltype(dd)> ds;
  auto constant = [&](std::uint64_t bits) { return hn::BitCast(dd, hn::Set(du, bits)); };
  const auto xd = hn::PromoteTo(dd, x);
  const auto inv_ln2n = constant(kExpfInvLn2N), shift = constant(kExpfShift);
  const auto kd_shifted = hn::MulAdd(inv_ln2n, xd, shift);  // z + SHIFT, rounded to an integer
  const auto ki = hn::BitCast(du, kd_shifted);
  const auto kd = hn::Sub(kd_shifted, shift);
  const auto r = hn::MulSub(inv_ln2n, xd, kd);
  const auto index = hn::BitCast(ds, hn::And(ki, hn::Set(du, 31)));
  const auto t = hn::Add(hn::GatherIndex(du, kExpfTable, index), hn::ShiftLeft<47>(ki));
  const auto s = hn::BitCast(dd, t);
  const auto z = hn::MulAdd(r, constant(kExpfC0), constant(kExpfC1));
  const auto r2 = hn::Mul(r, r);
  auto y = hn::MulAdd(r, constant(kExpfC2), hn::Set(dd, 1.0));
  y = hn::MulAdd(z, r2, y);
  y = hn::Mul(y, s);
  return hn::DemoteTo(dh, y);
}

// expf of every lane whose |x| is in the fast path (e_expf.c: top 12 bits' 0x7ff part <= 0x42a);
// *slow: the others (their results are garbage).
HWY_INLINE VF expf_lanes(VF x, MF* slow) {
  const DF df;
  const DI di;
  const VI top = hn::And(hn::ShiftRight<20>(hn::BitCast(di, x)), hn::Set(di, 0x7ff));
  *slow = hn::RebindMask(df, hn::Gt(top, hn::Set(di, 0x42a)));
  const hn::Half<DF> dh;
  return hn::Combine(df, expf_half(dh, hn::UpperHalf(dh, x)), expf_half(dh, hn::LowerHalf(dh, x)));
}

// How many of x[0, n) (n <= the lane count) expf_lanes gives other bits than std::exp for,
// among the lanes of its fast path.
inline int expf_lane_mismatches(const float* x, int n) {
  const DF df;
  alignas(64) float in[kMaxLanes] = {}, e[kMaxLanes];
  std::memcpy(in, x, sizeof(float) * static_cast<std::size_t>(n));
  MF slow;
  hn::Store(expf_lanes(hn::Load(df, in), &slow), df, e);
  alignas(8) std::uint8_t slow_bits[8] = {};
  hn::StoreMaskBits(df, slow, slow_bits);
  int bad = 0;
  for (int l = 0; l < n; ++l) {
    const float want = std::exp(in[l]);
    const bool lane_slow = (slow_bits[l / 8] >> (l % 8)) & 1;
    bad += !lane_slow && std::memcmp(&want, &e[l], sizeof want) != 0;
  }
  return bad;
}

// Whether expf_lanes gives std::exp's bits (glibc's FMA expf) on a spread of arguments over the
// fast path's range: every binade from 2^-30 to 2^6, both signs, 64 mantissas each.
inline bool expf_lanes_match_libm() {
  const int W = static_cast<int>(hn::Lanes(DF()));
  float x[kMaxLanes];
  int n = 0, bad = 0;
  for (int binade = -30; binade <= 6; ++binade)
    for (int m = 0; m < 64; ++m)
      for (float sign : {-1.0f, 1.0f}) {
        x[n++] = sign * std::ldexp(1.0f + static_cast<float>(m) / 64.0f + 1e-3f * static_cast<float>(m % 7), binade);
        if (n == W) bad += expf_lane_mismatches(x, n), n = 0;
      }
  if (n > 0) bad += expf_lane_mismatches(x, n);
  return bad == 0;
}
#endif

// das_piece_alpha for the lanes of `draw` (0 elsewhere).
class PieceAlpha {
 public:
  explicit PieceAlpha(const RayContext& ctx) : ctx_(ctx), voxel_(hn::Set(DF(), ctx.voxel_mm)) {
#if DASRAY_DAS_EXPF_LANES
    static const bool matches = expf_lanes_match_libm();
    lanes_ = matches;
#endif
  }

  HWY_INLINE VF operator()(MF draw, VF sigma, VF length) const {
    const DF df;
    MF scalar = draw;
    VF alpha = hn::Zero(df);
#if DASRAY_DAS_EXPF_LANES
    if (lanes_) {
      const VF one = hn::Set(df, 1.0f);
      MF slow;
      const VF e = expf_lanes(hn::Div(hn::Mul(hn::Neg(sigma), length), voxel_), &slow);
      alpha = hn::IfThenElseZero(draw, hn::Mul(hn::Sub(one, e), one));
      scalar = hn::And(draw, slow);
    }
#endif
    if (hn::AllFalse(df, scalar)) return alpha;
    alignas(64) float alpha_l[kMaxLanes], sigma_l[kMaxLanes], len_l[kMaxLanes];
    hn::Store(alpha, df, alpha_l);
    hn::Store(sigma, df, sigma_l);
    hn::Store(length, df, len_l);
    for_each_lane(df, scalar, [&](int l) { alpha_l[l] = das_piece_alpha(ctx_, sigma_l[l], len_l[l]); });
    return hn::Load(df, alpha_l);
  }

 private:
  const RayContext& ctx_;
  VF voxel_;
  [[maybe_unused]] bool lanes_ = false;  // read only on targets with FMA lanes
};

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_DAS_ALPHA_INL_H_
