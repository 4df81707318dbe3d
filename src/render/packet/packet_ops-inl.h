// The packet core's vector pieces, shared by its marches and compiled once per Highway target
// (the "-inl.h" include-guard idiom of Highway's foreach_target). Each piece performs the
// scalar path's operations in its order (sampling.h, GradientTable, shading.h, march.h), so
// with contraction off a lane gives the scalar result bit for bit.
#if defined(DASRAY_PACKET_OPS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_PACKET_OPS_INL_H_
#undef DASRAY_PACKET_OPS_INL_H_
#else
#define DASRAY_PACKET_OPS_INL_H_
#endif

#include <cstdint>
#include <cstring>
#include <type_traits>

#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "dasray/gradient_code.h"
#include "packet_batch.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;

constexpr int kMaxLanes = 16;

// Calls fn(l) for every lane l set in `mask`, lowest first: the per-lane scalar control
// touches only the lanes that need it instead of testing all W each step.
template <class D, class Fn>
HWY_INLINE void for_each_lane(D d, hn::Mask<D> mask, Fn&& fn) {
  alignas(8) std::uint8_t bytes[8] = {};
  hn::StoreMaskBits(d, mask, bytes);
  std::uint64_t bits;
  std::memcpy(&bits, bytes, sizeof bits);
  for (; bits != 0; bits &= bits - 1) fn(__builtin_ctzll(bits));
}

// Hardware gathers or scalar loads into an aligned lane buffer and one vector load (the
// issue's "scalar loads + inserts"), measured on Zen 4 in docs/PERFORMANCE.md (issue 12,
// round 6) at both widths: for 32-bit words the two tie, so the words stay hardware gathers;
// for pairs the scalar loads win by 3-7 % (the hardware pair takes two 64-bit gathers, two
// index widenings and two lane shuffles), so pairs are loaded. 1 selects the other way.
#ifndef DASRAY_EMULATED_GATHERS
#define DASRAY_EMULATED_GATHERS 0
#endif
#ifndef DASRAY_EMULATED_PAIRS
#define DASRAY_EMULATED_PAIRS 1
#endif
constexpr bool kEmulatedGathers = DASRAY_EMULATED_GATHERS != 0;

// The 32-bit words at base + offset[l] (byte offsets).
HWY_INLINE VI gather_word(const void* base, VI offset) {
  const DI di;
  if constexpr (kEmulatedGathers) {
    alignas(64) std::int32_t off[kMaxLanes], word[kMaxLanes];
    hn::Store(offset, di, off);
    const auto* bytes = static_cast<const std::uint8_t*>(base);
    const int W = static_cast<int>(hn::Lanes(di));
    for (int l = 0; l < W; ++l) std::memcpy(&word[l], bytes + off[l], sizeof(word[l]));
    return hn::Load(di, word);
  } else {
    return hn::GatherOffset(di, static_cast<const std::int32_t*>(base), offset);
  }
}

// A pair gather: the 8 bytes at base + offset[l], one load a lane (or one 64-bit gather
// element: two half-width gathers over the lanes), split into *lo = bytes [0, 4) and
// *hi = bytes [kHiByte, kHiByte + 4). Two values adjacent in memory cost one load a lane
// instead of two (Zen 4's gathers cost about one load per element, whatever the width).
template <int kHiByte>
HWY_INLINE void gather_pair(const void* base, VI offset, VI* lo, VI* hi) {
  static_assert(kHiByte >= 1 && kHiByte <= 4, "hi starts inside the 8 bytes");
  const DI di;
#if DASRAY_EMULATED_PAIRS || HWY_TARGET == HWY_SCALAR  // one lane: the load is the gather
  {
    alignas(64) std::int32_t off[kMaxLanes], w0[kMaxLanes], w1[kMaxLanes];
    hn::Store(offset, di, off);
    const auto* bytes = static_cast<const std::uint8_t*>(base);
    const int W = static_cast<int>(hn::Lanes(di));
    for (int l = 0; l < W; ++l) {
      std::uint64_t word;
      std::memcpy(&word, bytes + off[l], sizeof(word));
      w0[l] = static_cast<std::int32_t>(word);
      w1[l] = static_cast<std::int32_t>(word >> (8 * kHiByte));
    }
    *lo = hn::Load(di, w0);
    *hi = hn::Load(di, w1);
  }
#else
  {
    const hn::Repartition<std::uint64_t, DI> du64;
    const hn::Repartition<std::int64_t, DI> di64;
    const hn::Half<DI> dh;
    const auto* words = static_cast<const std::uint64_t*>(base);
    const auto a = hn::GatherOffset(du64, words, hn::PromoteTo(di64, hn::LowerHalf(dh, offset)));
    const auto b = hn::GatherOffset(du64, words, hn::PromoteTo(di64, hn::UpperHalf(dh, offset)));
    // The low 32 bits of each 64-bit lane are its even 32-bit lane: ConcatEven keeps lane order.
    *lo = hn::ConcatEven(di, hn::BitCast(di, b), hn::BitCast(di, a));
    if constexpr (kHiByte == 4)
      *hi = hn::ConcatOdd(di, hn::BitCast(di, b), hn::BitCast(di, a));
    else
      *hi = hn::ConcatEven(di, hn::BitCast(di, hn::ShiftRight<8 * kHiByte>(b)),
                           hn::BitCast(di, hn::ShiftRight<8 * kHiByte>(a)));
  }
#endif
}

// The adjacent floats (p[index], p[index + 1]) of every lane.
HWY_INLINE void gather_float_pair(const float* p, VI index, VF* lo, VF* hi) {
  const DF df;
  VI a, b;
  gather_pair<4>(p, hn::ShiftLeft<2>(index), &a, &b);
  *lo = hn::BitCast(df, a);
  *hi = hn::BitCast(df, b);
}

HWY_INLINE VF lerp(VF a, VF b, VF t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); }

// The two 16-bit halves of 32-bit lanes as floats.
template <bool Signed>
HWY_INLINE void unpack(VI pair, VF* lo, VF* hi) {
  const DF df;
  const DI di;
  if constexpr (Signed) {
    *lo = hn::ConvertTo(df, hn::ShiftRight<16>(hn::ShiftLeft<16>(pair)));
    *hi = hn::ConvertTo(df, hn::ShiftRight<16>(pair));
  } else {
    const DU du;
    *lo = hn::ConvertTo(df, hn::And(pair, hn::Set(di, 0xffff)));
    *hi = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, pair))));
  }
}

// A lane's trilinear cell: the lower corner's voxel index and the fractions.
struct Cell {
  VI index;
  VF u, v, w;
};

struct Gradient {
  VF x, y, z;
};

// The voxel grid, the gradient table beside it, and the addressing both share.
class Grid {
 public:
  explicit Grid(const FixedScene& sc)
      : voxels_(reinterpret_cast<const std::int32_t*>(sc.voxels)),
        gradients_(reinterpret_cast<const std::int32_t*>(sc.gradients)),
        codes_(reinterpret_cast<const std::int32_t*>(sc.gradient_codes)) {
    const DF df;
    const DI di;
    const int n[3] = {sc.nx, sc.ny, sc.nz};
    int step[3];
    for (int a = 0; a < 3; ++a) {
      hi_[a] = hn::Set(df, static_cast<float>(n[a] - 1));
      last_[a] = hn::Set(di, n[a] > 1 ? n[a] - 2 : 0);
      step[a] = n[a] > 1 ? 1 : 0;
      n_[a] = n[a];
    }
    stride_y_ = hn::Set(di, sc.nx);
    stride_z_ = hn::Set(di, sc.nx * sc.ny);
    vox_oy_ = hn::Set(di, sc.voxel_bytes * step[1] * sc.nx);
    vox_oz_ = hn::Set(di, sc.voxel_bytes * step[2] * sc.nx * sc.ny);
    grad_ox_ = hn::Set(di, 6 * step[0]);
    grad_oy_ = hn::Set(di, 6 * step[1] * sc.nx);
    grad_oz_ = hn::Set(di, 6 * step[2] * sc.nx * sc.ny);
    code_oy_ = hn::Set(di, 3 * step[1] * sc.nx);
    code_oz_ = hn::Set(di, 3 * step[2] * sc.nx * sc.ny);
    grad_scale_ = hn::Set(df, sc.gradient_scale);
  }

  bool compact() const { return codes_ != nullptr; }

  // detail::split on the three axes.
  HWY_INLINE Cell locate(VF px, VF py, VF pz) const {
    VI ix, iy, iz;
    Cell c;
    split(px, 0, &ix, &c.u);
    split(py, 1, &iy, &c.v);
    split(pz, 2, &iz, &c.w);
    c.index = hn::Add(ix, hn::Add(hn::Mul(iy, stride_y_), hn::Mul(iz, stride_z_)));
    return c;
  }

  // sample_trilinear: four 32-bit gathers, each a pair of x-neighbours, then seven lerps.
  // T is the voxel type (uint8_t, int16_t, uint16_t).
  template <class T>
  HWY_INLINE VF value(const Cell& c) const {
    VF a0, a1, b0, b1, c0, c1, d0, d1;
    if constexpr (sizeof(T) == 1) {
      const VI bytes = c.index;
      pair8(bytes, &a0, &a1);
      pair8(hn::Add(bytes, vox_oy_), &b0, &b1);
      pair8(hn::Add(bytes, vox_oz_), &c0, &c1);
      pair8(hn::Add(bytes, hn::Add(vox_oy_, vox_oz_)), &d0, &d1);
    } else {
      constexpr bool Signed = std::is_signed_v<T>;
      const VI bytes = hn::ShiftLeft<1>(c.index);
      unpack<Signed>(gather_word(voxels_, bytes), &a0, &a1);
      unpack<Signed>(gather_word(voxels_, hn::Add(bytes, vox_oy_)), &b0, &b1);
      unpack<Signed>(gather_word(voxels_, hn::Add(bytes, vox_oz_)), &c0, &c1);
      unpack<Signed>(gather_word(voxels_, hn::Add(bytes, hn::Add(vox_oy_, vox_oz_))), &d0, &d1);
    }
    return lerp(lerp(lerp(a0, a1, c.u), lerp(b0, b1, c.u), c.v), lerp(lerp(c0, c1, c.u), lerp(d0, d1, c.u), c.v),
                c.w);
  }

  // GradientTable::trilinear: two gathers a corner ((g0, g1) and (g1, g2); the second starts
  // 2 bytes in, so the last voxel's read ends inside the table), seven lerps a component.
  HWY_INLINE Gradient gradient(const Cell& c) const {
    if (compact()) return compact_gradient(c);
    const DI di;
    const VI b = hn::Mul(c.index, hn::Set(di, 6));
    const VI off[8] = {b,
                       hn::Add(b, grad_ox_),
                       hn::Add(b, grad_oy_),
                       hn::Add(b, hn::Add(grad_ox_, grad_oy_)),
                       hn::Add(b, grad_oz_),
                       hn::Add(b, hn::Add(grad_ox_, grad_oz_)),
                       hn::Add(b, hn::Add(grad_oy_, grad_oz_)),
                       hn::Add(b, hn::Add(grad_ox_, hn::Add(grad_oy_, grad_oz_)))};
    VF gx[8], gy[8], gz[8];
    for (int k = 0; k < 8; ++k) {
      VF unused;
      unpack<true>(hn::GatherOffset(di, gradients_, off[k]), &gx[k], &gy[k]);
      unpack<true>(hn::GatherOffset(di, gradients_, hn::Add(off[k], hn::Set(di, 2))), &unused, &gz[k]);
    }
    auto tri = [&](const VF* g) {
      const VF c0 = lerp(lerp(g[0], g[1], c.u), lerp(g[2], g[3], c.u), c.v);
      const VF c1 = lerp(lerp(g[4], g[5], c.u), lerp(g[6], g[7], c.u), c.v);
      return hn::Mul(lerp(c0, c1, c.w), grad_scale_);
    };
    return {tri(gx), tri(gy), tri(gz)};
  }

  // Prefetches the cache lines of the compact codes that gradient(c) will read (the four
  // (y, z) rows of the cell; the x-neighbour shares its line but at a line's end).
  HWY_INLINE void prefetch_gradient(const Cell& c) const {
    if (!compact()) return;
    const DI di;
    const VI b = hn::Mul(c.index, hn::Set(di, 3));
    alignas(64) std::int32_t off[4][kMaxLanes];
    hn::Store(b, di, off[0]);
    hn::Store(hn::Add(b, code_oy_), di, off[1]);
    hn::Store(hn::Add(b, code_oz_), di, off[2]);
    hn::Store(hn::Add(b, hn::Add(code_oy_, code_oz_)), di, off[3]);
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(codes_);
    const int W = static_cast<int>(hn::Lanes(di));
    for (int r = 0; r < 4; ++r)
      for (int l = 0; l < W; ++l) hwy::Prefetch(bytes + off[r][l]);
  }

  // GradientTable::nearest: the entry at the voxel nearest to p (clamped, +0.5, truncated).
  HWY_INLINE Gradient nearest_gradient(VF px, VF py, VF pz) const {
    const DF df;
    const DI di;
    const VF half = hn::Set(df, 0.5f);
    auto round = [&](VF x, int a) { return hn::ConvertTo(di, hn::Add(hn::Min(hn::Max(x, hn::Zero(df)), hi_[a]), half)); };
    const VI index = hn::Add(round(px, 0), hn::Add(hn::Mul(round(py, 1), stride_y_), hn::Mul(round(pz, 2), stride_z_)));
    Gradient g;
    if (compact()) {
      decode(gather_word(codes_, hn::Mul(index, hn::Set(di, 3))), &g);
      return {hn::Mul(g.x, grad_scale_), hn::Mul(g.y, grad_scale_), hn::Mul(g.z, grad_scale_)};
    }
    const VI b = hn::Mul(index, hn::Set(di, 6));
    VF unused;
    unpack<true>(hn::GatherOffset(di, gradients_, b), &g.x, &g.y);
    unpack<true>(hn::GatherOffset(di, gradients_, hn::Add(b, hn::Set(di, 2))), &unused, &g.z);
    g.x = hn::Mul(g.x, grad_scale_);
    g.y = hn::Mul(g.y, grad_scale_);
    g.z = hn::Mul(g.z, grad_scale_);
    return g;
  }

 private:
  // The uint8 pair (v[off], v[off + 1]) as floats. The 32-bit read starts 2 bytes early (so it
  // ends at v[off + 1] and never runs past the volume), or at 0 for off < 2 (the render
  // keeps volumes of fewer than 4 voxels on the scalar path).
  HWY_INLINE void pair8(VI off, VF* lo, VF* hi) const {
    const DF df;
    const DI di;
    const DU du;
    const VI base = hn::Max(hn::Sub(off, hn::Set(di, 2)), hn::Zero(di));
    const auto shift = hn::BitCast(du, hn::ShiftLeft<3>(hn::Sub(off, base)));
    const VI word = hn::BitCast(di, hn::BitCast(du, gather_word(voxels_, base)) >> shift);
    *lo = hn::ConvertTo(df, hn::And(word, hn::Set(di, 0xff)));
    *hi = hn::ConvertTo(df, hn::And(hn::ShiftRight<8>(word), hn::Set(di, 0xff)));
  }

  // gradient_code::decode of the low 3 bytes of each lane's word (in length units).
  HWY_INLINE static void decode(VI word, Gradient* g) {
    const DF df;
    const DI di;
    const VF one = hn::Set(df, 1.0f), step = hn::Set(df, gradient_code::kOctStep);
    const VF x = hn::Mul(hn::ConvertTo(df, hn::ShiftRight<24>(hn::ShiftLeft<24>(word))), step);
    const VF y = hn::Mul(hn::ConvertTo(df, hn::ShiftRight<24>(hn::ShiftLeft<16>(word))), step);
    const VF ax = hn::Abs(x), ay = hn::Abs(y);
    const VF z = hn::Sub(hn::Sub(one, ax), ay);
    const MF lower = hn::Lt(z, hn::Zero(df));
    const VF ox = hn::IfThenElse(lower, hn::CopySign(hn::Sub(one, ay), x), x);
    const VF oy = hn::IfThenElse(lower, hn::CopySign(hn::Sub(one, ax), y), y);
    const VI length_bits = hn::And(hn::ShiftLeft<3>(word), hn::Set(di, static_cast<std::int32_t>(gradient_code::kLengthMask)));
    const VF m = hn::Mul(hn::BitCast(df, length_bits), hn::Set(df, gradient_code::kLengthLift));
    g->x = hn::Mul(ox, m);
    g->y = hn::Mul(oy, m);
    g->z = hn::Mul(z, m);
  }

  // GradientTable::compact_trilinear: one pair gather a row of x-neighbours (6 bytes of the 8
  // at 3 * index; the table's 2 padding bytes keep the far corner's read inside it), decode,
  // the same lerps, then the scale.
  HWY_INLINE Gradient compact_gradient(const Cell& c) const {
    const DI di;
    const VI b = hn::Mul(c.index, hn::Set(di, 3));
    const VI oyz[4] = {b, hn::Add(b, code_oy_), hn::Add(b, code_oz_), hn::Add(b, hn::Add(code_oy_, code_oz_))};
    Gradient row[4];  // the x-lerps of the corner pairs (j, k) = (0,0), (1,0), (0,1), (1,1)
    for (int r = 0; r < 4; ++r) {
      Gradient g0, g1;
      VI w0, w1;
      gather_pair<3>(codes_, oyz[r], &w0, &w1);  // the x-neighbour's code 3 bytes on (nx >= 2)
      decode(w0, &g0);
      decode(w1, &g1);
      row[r] = {lerp(g0.x, g1.x, c.u), lerp(g0.y, g1.y, c.u), lerp(g0.z, g1.z, c.u)};
    }
    auto tri = [&](VF Gradient::*a) {
      const VF c0 = lerp(row[0].*a, row[1].*a, c.v), c1 = lerp(row[2].*a, row[3].*a, c.v);
      return hn::Mul(lerp(c0, c1, c.w), grad_scale_);
    };
    return {tri(&Gradient::x), tri(&Gradient::y), tri(&Gradient::z)};
  }

  HWY_INLINE void split(VF x, int a, VI* cell, VF* frac) const {
    const DF df;
    const DI di;
    x = hn::Min(hn::Max(x, hn::Zero(df)), hi_[a]);
    const VI c = hn::Min(hn::ConvertTo(di, x), last_[a]);
    *cell = c;
    *frac = hn::Sub(x, hn::ConvertTo(df, c));
  }

  const std::int32_t* voxels_;
  const std::int32_t* gradients_;
  const std::int32_t* codes_;
  VF hi_[3];
  VI last_[3];
  int n_[3];
  VI stride_y_, stride_z_, vox_oy_, vox_oz_, grad_ox_, grad_oy_, grad_oz_, code_oy_, code_oz_;
  VF grad_scale_;
};

// shade(): two-sided Blinn-Phong with the headlight, the specular power from the pow table;
// the colour stays unshaded where the gradient vanishes.
class Shader {
 public:
  explicit Shader(const RayContext& ctx) : table_(ctx.specular_table) {
    const DF df;
    const DI di;
    isx_ = hn::Set(df, ctx.inv_spacing2.x);
    isy_ = hn::Set(df, ctx.inv_spacing2.y);
    isz_ = hn::Set(df, ctx.inv_spacing2.z);
    ambient_ = hn::Set(df, ctx.shading.ambient);
    diffuse_ = hn::Set(df, ctx.shading.diffuse);
    specular_ = hn::Set(df, ctx.shading.specular);
    steps_ = hn::Set(df, float(RayContext::kSpecularSteps));
    below_last_ = hn::Set(di, RayContext::kSpecularSteps - 1);
    top_ = hn::Set(df, ctx.specular_table[RayContext::kSpecularSteps]);
  }

  HWY_INLINE void shade(const Gradient& g, VF vx, VF vy, VF vz, VF* r, VF* gr, VF* b) const {
    const DF df;
    const DI di;
    const VF one = hn::Set(df, 1.0f);
    const VF len2 = hn::Add(hn::Add(hn::Mul(hn::Mul(g.x, g.x), isx_), hn::Mul(hn::Mul(g.y, g.y), isy_)),
                            hn::Mul(hn::Mul(g.z, g.z), isz_));
    const MF lit = hn::Not(hn::Lt(len2, hn::Set(df, 1e-12f)));
    const VF dot = hn::Add(hn::Add(hn::Mul(g.x, vx), hn::Mul(g.y, vy)), hn::Mul(g.z, vz));
    const VF n_dot_l = hn::Min(hn::Div(hn::Abs(dot), hn::Sqrt(len2)), one);
    const VF diffuse = hn::Add(ambient_, hn::Mul(diffuse_, n_dot_l));
    const VF f = hn::Mul(n_dot_l, steps_);
    const VI i = hn::ConvertTo(di, f);
    const VI ic = hn::Min(i, below_last_);
    VF lo, hi;
    gather_float_pair(table_, ic, &lo, &hi);  // ic + 1 <= kSpecularSteps: inside the table
    const VF power = hn::IfThenElse(hn::RebindMask(df, hn::Gt(i, below_last_)), top_,
                                    hn::Add(lo, hn::Mul(hn::Sub(hi, lo), hn::Sub(f, hn::ConvertTo(df, i)))));
    const VF specular = hn::Mul(specular_, power);
    auto channel = [&](VF c) { return hn::IfThenElse(lit, hn::Min(hn::Add(hn::Mul(c, diffuse), specular), one), c); };
    *r = channel(*r);
    *gr = channel(*gr);
    *b = channel(*b);
  }

 private:
  const float* table_;
  VF isx_, isy_, isz_, ambient_, diffuse_, specular_, steps_, top_;
  VI below_last_;
};

// TfTable::entries (4 floats an entry: r, g, b, sigma) at entry * 4 = entry4. Every sample
// needs sigma, a drawn one the colour: sigma alone stays a hardware gather (most samples are
// transparent; a (b, sigma) pair read for every sample measured 0.92-0.97x on the no-skip
// rows), the colour is the (r, g) pair and b.
HWY_INLINE VF entry_sigma(const float* entries, VI entry4) {
  return hn::GatherIndex(DF(), entries, hn::Add(entry4, hn::Set(DI(), 3)));
}
HWY_INLINE void entry_color(const float* entries, VI entry4, VF* r, VF* g, VF* b) {
  gather_float_pair(entries, entry4, r, g);
  *b = hn::GatherIndex(DF(), entries, hn::Add(entry4, hn::Set(DI(), 2)));
}

// TfTable::index: clamp to the table, round half up.
HWY_INLINE VI table_index(const TfTable& table, VF value) {
  const DF df;
  const DI di;
  VF x = hn::Mul(hn::Sub(value, hn::Set(df, table.value_lo)), hn::Set(df, table.scale));
  x = hn::Min(hn::Max(x, hn::Zero(df)), hn::Set(df, static_cast<float>(table.entries.size() - 1)));
  return hn::ConvertTo(di, hn::Add(x, hn::Set(df, 0.5f)));
}

// composite_over() on the lanes of `draw`: C += (1 - A) a c, A += (1 - A) a.
HWY_INLINE void composite(MF draw, VF alpha, VF cr, VF cg, VF cb, float* r, float* g, float* b, float* a) {
  const DF df;
  const VF acc_a = hn::Load(df, a);
  const VF w = hn::Mul(hn::Sub(hn::Set(df, 1.0f), acc_a), alpha);
  const VF r0 = hn::Load(df, r), g0 = hn::Load(df, g), b0 = hn::Load(df, b);
  hn::Store(hn::IfThenElse(draw, hn::Add(r0, hn::Mul(w, cr)), r0), df, r);
  hn::Store(hn::IfThenElse(draw, hn::Add(g0, hn::Mul(w, cg)), g0), df, g);
  hn::Store(hn::IfThenElse(draw, hn::Add(b0, hn::Mul(w, cb)), b0), df, b);
  hn::Store(hn::IfThenElse(draw, hn::Add(acc_a, w), acc_a), df, a);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_PACKET_OPS_INL_H_
