// The fixed-step packet march (packet_batch.h), compiled once per SIMD target by Highway's
// foreach_target and chosen at run time (HWY_DYNAMIC_DISPATCH). Compiled with
// -ffp-contract=off and written in the scalar path's operation order (march.h, sampling.h,
// shading.h, GradientTable::trilinear), so each lane computes what march_fixed computes for
// its ray, bit for bit; tests/packet_core_test.cpp checks it on both widths.
//
// Per step, every busy lane takes one sample: position, trilinear value (four 32-bit gathers,
// each a pair of x-neighbours), classification (a gather from the table), optical depth; the
// lanes whose sample is not transparent then gather colour and the 8 gradient corners, shade
// and composite. The control that differs between rays -- entering, the macrocell walk,
// finishing and taking the next ray -- runs per lane in scalar code, only for the lanes
// that need it, which is once per macrocell crossed.
#include <cmath>
#include <cstring>

#include "packet_batch.h"
#include "../empty_space.h"

// Packets pay off from AVX2 up; SSE4/SSSE3 machines keep the scalar path, and AVX3_DL adds
// nothing this code uses over AVX3, so neither is compiled (a third of the build time).
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3_DL)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/packet/march_fixed_packet.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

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

// One lane's ray and its progress. A lane with ray < 0 is idle; a lane whose k reached
// cell_end needs its scalar control (cell walk, finish, refill) before the next step.
struct LaneState {
  alignas(64) int ray[kMaxLanes], k[kMaxLanes], n[kMaxLanes], cell_end[kMaxLanes], opaque[kMaxLanes];
  alignas(64) float ox[kMaxLanes], oy[kMaxLanes], oz[kMaxLanes], dx[kMaxLanes], dy[kMaxLanes], dz[kMaxLanes];
  alignas(64) float t0[kMaxLanes], t1[kMaxLanes], off[kMaxLanes], vx[kMaxLanes], vy[kMaxLanes], vz[kMaxLanes];
  alignas(64) float tau[kMaxLanes], r[kMaxLanes], g[kMaxLanes], b[kMaxLanes], a[kMaxLanes];
};

// march_fixed's position(k): the sample of segment k at its offset within the (clipped) segment.
inline float position(const LaneState& s, int l, float dt, int k) {
  const float seg = s.t0[l] + static_cast<float>(k) * dt;
  return seg + s.off[l] * min_of(dt, s.t1[l] - seg);
}

class Control {
 public:
  Control(const FixedScene& scene, const RayBatch& batch, BatchOut* out, LaneState* s)
      : ctx_(*scene.ctx), batch_(batch), out_(out), s_(s), mip_(scene.mip) {}

  // Brings lane l to a sample it must take, finishing its ray and taking the tile's next
  // ones as needed; leaves it idle when the tile has no ray left.
  void settle(int l) {
    LaneState& s = *s_;
    const float dt = ctx_.step_mm;
    for (;;) {
      if (s.ray[l] < 0) {
        if (next_ >= batch_.count) return idle(l);
        load(l, next_++);
        continue;
      }
      if (s.opaque[l] || s.k[l] >= s.n[l]) {
        finish(l);
        continue;
      }
      if (s.k[l] < s.cell_end[l]) return;
      // march_fixed's cell walk, unchanged.
      const IndexRay ray{{s.ox[l], s.oy[l], s.oz[l]}, {s.dx[l], s.dy[l], s.dz[l]}};
      const int k = s.k[l];
      const CellVisit cell = visit_cell(ctx_.skipper, ray, RayInverse(ray), position(s, l, dt, k));
      const int exit_k = static_cast<int>(first_sample_at_or_after(cell.t_exit, s.t0[l], dt, s.off[l], s.n[l]));
      if (cell.empty) {
        s.k[l] = exit_k > k ? exit_k : k + 1;
        continue;
      }
      s.cell_end[l] = exit_k > k ? exit_k : k + 1;
      return;
    }
  }

 private:
  void load(int l, int i) {
    LaneState& s = *s_;
    s.ray[l] = i;
    s.ox[l] = batch_.ox[i], s.oy[l] = batch_.oy[i], s.oz[l] = batch_.oz[i];
    s.dx[l] = batch_.dx[i], s.dy[l] = batch_.dy[i], s.dz[l] = batch_.dz[i];
    s.t0[l] = batch_.t0[i], s.t1[l] = batch_.t1[i], s.off[l] = batch_.offset[i];
    s.vx[l] = batch_.vx[i], s.vy[l] = batch_.vy[i], s.vz[l] = batch_.vz[i];
    const float n = std::ceil((s.t1[l] - s.t0[l]) / ctx_.step_mm);
    s.n[l] = n > 0 ? static_cast<int>(n) : 0;
    s.k[l] = 0;
    s.cell_end[l] = ctx_.skipper ? 0 : s.n[l];
    s.opaque[l] = 0;
    s.tau[l] = s.r[l] = s.g[l] = s.b[l] = s.a[l] = 0.0f;
    if (mip_) s.tau[l] = -INFINITY;  // the running maximum
  }
  void finish(int l) {
    LaneState& s = *s_;
    const int i = s.ray[l];
    if (mip_ && s.n[l] > 0) {  // march_mip's window
      float intensity = (s.tau[l] - ctx_.mip_lo) * ctx_.mip_scale;
      intensity = intensity < 0 ? 0 : (intensity > 1 ? 1 : intensity);
      s.r[l] = s.g[l] = s.b[l] = s.a[l] = intensity;
    }
    out_->r[i] = s.r[l], out_->g[i] = s.g[l], out_->b[i] = s.b[l], out_->a[i] = s.a[l];
    if (s.opaque[l]) ++out_->terminated_early;
    s.ray[l] = -1;
  }
  void idle(int l) {
    LaneState& s = *s_;
    s.ray[l] = -1;
    s.k[l] = 0;
    s.cell_end[l] = -1;  // never busy
    s.n[l] = 0;
    s.opaque[l] = 0;
    s.ox[l] = s.oy[l] = s.oz[l] = s.dx[l] = s.dy[l] = s.dz[l] = 0.0f;  // samples voxel 0: in bounds
    s.t0[l] = s.t1[l] = s.off[l] = 0.0f;
  }

  const RayContext& ctx_;
  const RayBatch& batch_;
  BatchOut* out_;
  LaneState* s_;
  bool mip_;
  int next_ = 0;
};

HWY_INLINE VF lerp(VF a, VF b, VF t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); }

// detail::split for a vector of coordinates.
struct Axis {
  VF hi;       // n - 1
  VI last;     // n - 2 (or 0)
  int step;    // 1, or 0 on a one-voxel axis
};
HWY_INLINE Axis make_axis(DF df, DI di, int n) {
  return {hn::Set(df, static_cast<float>(n - 1)), hn::Set(di, n > 1 ? n - 2 : 0), n > 1 ? 1 : 0};
}
HWY_INLINE void split(DF df, DI di, VF x, const Axis& a, VI* cell, VF* frac) {
  x = hn::Min(hn::Max(x, hn::Zero(df)), a.hi);
  const VI c = hn::Min(hn::ConvertTo(di, x), a.last);
  *cell = c;
  *frac = hn::Sub(x, hn::ConvertTo(df, c));
}

// The two 16-bit halves of 32-bit lanes as floats.
template <bool Signed>
HWY_INLINE void unpack(DF df, DI di, VI pair, VF* lo, VF* hi) {
  if constexpr (Signed) {
    *lo = hn::ConvertTo(df, hn::ShiftRight<16>(hn::ShiftLeft<16>(pair)));
    *hi = hn::ConvertTo(df, hn::ShiftRight<16>(pair));
  } else {
    const DU du;
    *lo = hn::ConvertTo(df, hn::And(pair, hn::Set(di, 0xffff)));
    *hi = hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, pair))));
  }
}

struct Gradient {
  VF x, y, z;
};

// GradientTable::trilinear at the cell the value sample used (same split, same dims).
HWY_INLINE Gradient gradient_at(DF df, DI di, const FixedScene& sc, VI index, VF u, VF v, VF w, VI oy, VI oz, VI ox) {
  const std::int32_t* base = reinterpret_cast<const std::int32_t*>(sc.gradients);
  const VI b = hn::Mul(index, hn::Set(di, 6));  // bytes: 3 int16 a voxel
  const VI off[8] = {b, hn::Add(b, ox), hn::Add(b, oy), hn::Add(b, hn::Add(ox, oy)),
                     hn::Add(b, oz), hn::Add(b, hn::Add(ox, oz)), hn::Add(b, hn::Add(oy, oz)),
                     hn::Add(b, hn::Add(ox, hn::Add(oy, oz)))};
  VF gx[8], gy[8], gz[8];
  const VI two = hn::Set(di, 2);
  for (int c = 0; c < 8; ++c) {
    VF unused;
    unpack<true>(df, di, hn::GatherOffset(di, base, off[c]), &gx[c], &gy[c]);             // g0, g1
    unpack<true>(df, di, hn::GatherOffset(di, base, hn::Add(off[c], two)), &unused, &gz[c]);  // g1, g2
  }
  const VF scale = hn::Set(df, sc.gradient_scale);
  auto tri = [&](const VF* g) {
    // corners: 0 = (0,0,0), 1 = x, 2 = y, 3 = xy, 4 = z, 5 = xz, 6 = yz, 7 = xyz
    const VF c00 = lerp(g[0], g[1], u), c10 = lerp(g[2], g[3], u);
    const VF c01 = lerp(g[4], g[5], u), c11 = lerp(g[6], g[7], u);
    const VF c0 = lerp(c00, c10, v), c1 = lerp(c01, c11, v);
    return hn::Mul(lerp(c0, c1, w), scale);
  };
  return {tri(gx), tri(gy), tri(gz)};
}

template <bool Signed, bool Mip>
void MarchT(const FixedScene& sc, const RayBatch& batch, BatchOut* out) {
  const DF df;
  const DI di;
  const int W = static_cast<int>(hn::Lanes(df));
  const RayContext& ctx = *sc.ctx;
  const TfTable& table = *ctx.table;
  LaneState s;
  Control control(sc, batch, out, &s);
  for (int l = 0; l < W; ++l) {
    s.ray[l] = -1;
    s.k[l] = 0;
    s.cell_end[l] = 0;
    s.opaque[l] = 0;
  }
  for (int i = 0; i < batch.count; ++i) out->r[i] = out->g[i] = out->b[i] = out->a[i] = 0.0f;

  const Axis ax = make_axis(df, di, sc.nx), ay = make_axis(df, di, sc.ny), az = make_axis(df, di, sc.nz);
  const std::int32_t* voxels = reinterpret_cast<const std::int32_t*>(sc.voxels);
  const VI stride_y = hn::Set(di, sc.nx), stride_z = hn::Set(di, sc.nx * sc.ny);
  const VI vox_oy = hn::Set(di, 2 * ay.step * sc.nx), vox_oz = hn::Set(di, 2 * az.step * sc.nx * sc.ny);
  const VI grad_ox = hn::Set(di, 6 * ax.step), grad_oy = hn::Set(di, 6 * ay.step * sc.nx),
           grad_oz = hn::Set(di, 6 * az.step * sc.nx * sc.ny);
  const VF dt = hn::Set(df, ctx.step_mm), zero = hn::Zero(df), one = hn::Set(df, 1.0f), half = hn::Set(df, 0.5f);
  const VF tf_lo = hn::Set(df, table.value_lo), tf_scale = hn::Set(df, table.scale);
  const VF tf_last = hn::Set(df, static_cast<float>(table.entries.size() - 1));
  const float* entries = reinterpret_cast<const float*>(table.entries.data());
  const VF term = hn::Set(df, ctx.termination_depth_mm);
  const bool shaded = ctx.shading.enabled && sc.gradients != nullptr;
  const VF isx = hn::Set(df, ctx.inv_spacing2.x), isy = hn::Set(df, ctx.inv_spacing2.y),
           isz = hn::Set(df, ctx.inv_spacing2.z);
  const VF ambient = hn::Set(df, ctx.shading.ambient), diffuse_k = hn::Set(df, ctx.shading.diffuse),
           specular_k = hn::Set(df, ctx.shading.specular), tiny = hn::Set(df, 1e-12f);
  const VF spec_steps = hn::Set(df, float(RayContext::kSpecularSteps));
  const VI spec_last = hn::Set(di, RayContext::kSpecularSteps);
  const VF spec_top = hn::Set(df, ctx.specular_table[RayContext::kSpecularSteps]);

  for (;;) {
    // Scalar control for the lanes that need it.
    const VI k = hn::Load(di, s.k);
    if (!hn::AllTrue(di, hn::Lt(k, hn::Load(di, s.cell_end)))) {
      for (int l = 0; l < W; ++l)
        if (s.ray[l] < 0 || s.k[l] >= s.cell_end[l]) control.settle(l);
    }
    const VI kk = hn::Load(di, s.k);
    const auto busy_i = hn::Lt(kk, hn::Load(di, s.cell_end));
    if (hn::AllFalse(di, busy_i)) break;  // every lane idle: the tile is done
    const MF busy = hn::RebindMask(df, busy_i);
    const std::size_t busy_count = hn::CountTrue(df, busy);
    out->samples += static_cast<std::int64_t>(busy_count);
    out->lane_steps += W;
    out->busy_lane_steps += static_cast<std::int64_t>(busy_count);

    // Position of each lane's sample k (march_fixed's position and segment_length).
    const VF seg = hn::Add(hn::Load(df, s.t0), hn::Mul(hn::ConvertTo(df, kk), dt));
    const VF len = hn::Min(dt, hn::Sub(hn::Load(df, s.t1), seg));
    const VF t = hn::Add(seg, hn::Mul(hn::Load(df, s.off), len));
    const VF px = hn::Add(hn::Load(df, s.ox), hn::Mul(hn::Load(df, s.dx), t));
    const VF py = hn::Add(hn::Load(df, s.oy), hn::Mul(hn::Load(df, s.dy), t));
    const VF pz = hn::Add(hn::Load(df, s.oz), hn::Mul(hn::Load(df, s.dz), t));

    // Trilinear value (sample_trilinear's seven lerps).
    VI ix, iy, iz;
    VF u, v, w;
    split(df, di, px, ax, &ix, &u);
    split(df, di, py, ay, &iy, &v);
    split(df, di, pz, az, &iz, &w);
    const VI index = hn::Add(ix, hn::Add(hn::Mul(iy, stride_y), hn::Mul(iz, stride_z)));
    const VI bytes = hn::ShiftLeft<1>(index);
    VF a0, a1, b0, b1, c0, c1, d0, d1;
    unpack<Signed>(df, di, hn::GatherOffset(di, voxels, bytes), &a0, &a1);
    unpack<Signed>(df, di, hn::GatherOffset(di, voxels, hn::Add(bytes, vox_oy)), &b0, &b1);
    unpack<Signed>(df, di, hn::GatherOffset(di, voxels, hn::Add(bytes, vox_oz)), &c0, &c1);
    unpack<Signed>(df, di, hn::GatherOffset(di, voxels, hn::Add(bytes, hn::Add(vox_oy, vox_oz))), &d0, &d1);
    const VF value = lerp(lerp(lerp(a0, a1, u), lerp(b0, b1, u), v), lerp(lerp(c0, c1, u), lerp(d0, d1, u), v), w);
    if constexpr (Mip) {  // march_mip: the running maximum, nothing else
      const VF v_max = hn::Load(df, s.tau);
      hn::Store(hn::IfThenElse(hn::And(busy, hn::Gt(value, v_max)), value, v_max), df, s.tau);
      hn::Store(hn::IfThenElse(hn::RebindMask(di, busy), hn::Add(kk, hn::Set(di, 1)), kk), di, s.k);
      continue;
    }

    // Classification (TfTable::index) and optical depth.
    VF x = hn::Mul(hn::Sub(value, tf_lo), tf_scale);
    x = hn::Min(hn::Max(x, zero), tf_last);
    const VI entry = hn::ConvertTo(di, hn::Add(x, half));
    const VI entry4 = hn::ShiftLeft<2>(entry);
    const VF sigma = hn::GatherIndex(df, entries, hn::Add(entry4, hn::Set(di, 3)));
    const VF tau_old = hn::Load(df, s.tau);
    const VF tau = hn::Add(tau_old, hn::Mul(sigma, len));
    hn::Store(hn::IfThenElse(busy, tau, tau_old), df, s.tau);
    const MF opaque = hn::And(busy, hn::Ge(tau, term));

    const MF draw = hn::And(busy, hn::Gt(sigma, zero));
    if (!hn::AllFalse(df, draw)) {
      VF alpha = hn::GatherIndex(df, ctx.nominal_alpha.data(), entry);
      const MF short_segment = hn::AndNot(hn::Eq(len, dt), draw);
      if (!hn::AllFalse(df, short_segment)) {  // the clipped last segment: exp, per lane
        alignas(64) float al[kMaxLanes], sg[kMaxLanes], ln[kMaxLanes];
        alignas(64) std::int32_t is_short[kMaxLanes];
        hn::Store(alpha, df, al);
        hn::Store(sigma, df, sg);
        hn::Store(len, df, ln);
        hn::Store(hn::VecFromMask(di, hn::RebindMask(di, short_segment)), di, is_short);
        for (int l = 0; l < W; ++l)
          if (is_short[l]) al[l] = 1.0f - std::exp(-sg[l] * ln[l] / ctx.voxel_mm);
        alpha = hn::Load(df, al);
      }
      VF cr = hn::GatherIndex(df, entries, entry4);
      VF cg = hn::GatherIndex(df, entries, hn::Add(entry4, hn::Set(di, 1)));
      VF cb = hn::GatherIndex(df, entries, hn::Add(entry4, hn::Set(di, 2)));
      if (shaded) {
        const Gradient gr = gradient_at(df, di, sc, index, u, v, w, grad_oy, grad_oz, grad_ox);
        // shade(): two-sided Blinn-Phong with the headlight; flat where |g| vanishes.
        const VF len2 = hn::Add(hn::Add(hn::Mul(hn::Mul(gr.x, gr.x), isx), hn::Mul(hn::Mul(gr.y, gr.y), isy)),
                                hn::Mul(hn::Mul(gr.z, gr.z), isz));
        const MF lit = hn::Not(hn::Lt(len2, tiny));
        const VF dot = hn::Add(hn::Add(hn::Mul(gr.x, hn::Load(df, s.vx)), hn::Mul(gr.y, hn::Load(df, s.vy))),
                               hn::Mul(gr.z, hn::Load(df, s.vz)));
        const VF n_dot_l = hn::Min(hn::Div(hn::Abs(dot), hn::Sqrt(len2)), one);
        const VF diffuse = hn::Add(ambient, hn::Mul(diffuse_k, n_dot_l));
        // specular_power(): the pow table, linear between entries.
        const VF f = hn::Mul(n_dot_l, spec_steps);
        const VI i = hn::ConvertTo(di, f);
        const VI ic = hn::Min(i, hn::Sub(spec_last, hn::Set(di, 1)));
        const VF lo = hn::GatherIndex(df, ctx.specular_table, ic);
        const VF hi = hn::GatherIndex(df, ctx.specular_table, hn::Add(ic, hn::Set(di, 1)));
        const VF power = hn::IfThenElse(hn::RebindMask(df, hn::Gt(i, hn::Sub(spec_last, hn::Set(di, 1)))), spec_top,
                                        hn::Add(lo, hn::Mul(hn::Sub(hi, lo), hn::Sub(f, hn::ConvertTo(df, i)))));
        const VF specular = hn::Mul(specular_k, power);
        auto channel = [&](VF c) { return hn::IfThenElse(lit, hn::Min(hn::Add(hn::Mul(c, diffuse), specular), one), c); };
        cr = channel(cr);
        cg = channel(cg);
        cb = channel(cb);
      }
      // Front-to-back over.
      const VF acc_a = hn::Load(df, s.a);
      const VF wgt = hn::Mul(hn::Sub(one, acc_a), alpha);
      const VF r0 = hn::Load(df, s.r), g0 = hn::Load(df, s.g), b0v = hn::Load(df, s.b);
      hn::Store(hn::IfThenElse(draw, hn::Add(r0, hn::Mul(wgt, cr)), r0), df, s.r);
      hn::Store(hn::IfThenElse(draw, hn::Add(g0, hn::Mul(wgt, cg)), g0), df, s.g);
      hn::Store(hn::IfThenElse(draw, hn::Add(b0v, hn::Mul(wgt, cb)), b0v), df, s.b);
      hn::Store(hn::IfThenElse(draw, hn::Add(acc_a, wgt), acc_a), df, s.a);
    }
    // Advance; a lane that turned opaque or ran out of samples goes to its control next step.
    const VI opaque_i = hn::VecFromMask(di, hn::RebindMask(di, opaque));
    hn::Store(hn::IfThenElse(hn::RebindMask(di, busy), hn::Add(kk, hn::Set(di, 1)), kk), di, s.k);
    hn::Store(hn::Or(hn::Load(di, s.opaque), opaque_i), di, s.opaque);
    hn::Store(hn::IfThenElse(hn::RebindMask(di, opaque), hn::Set(di, -1), hn::Load(di, s.cell_end)), di, s.cell_end);
  }
}

void March(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  if (scene.mip) {
    if (scene.is_signed) MarchT<true, true>(scene, batch, out);
    else MarchT<false, true>(scene, batch, out);
  } else {
    if (scene.is_signed) MarchT<true, false>(scene, batch, out);
    else MarchT<false, false>(scene, batch, out);
  }
}

int LaneCount() { return static_cast<int>(hn::Lanes(DF())); }

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace dasray::packet {

HWY_EXPORT(March);
HWY_EXPORT(LaneCount);

namespace {
// The targets worth a packet: narrower ones leave rendering to the scalar per-ray path.
constexpr std::int64_t kPacketTargets = HWY_AVX2 | HWY_AVX3;

std::int64_t best_packet_target() {
  const std::int64_t t = hwy::SupportedTargets() & kPacketTargets;
  return t & -t;  // lowest bit = best target
}
}  // namespace

bool fixed_available() { return best_packet_target() != 0; }

int lanes() { return fixed_available() ? HWY_DYNAMIC_DISPATCH(LaneCount)() : 0; }

const char* target_name() {
  const std::int64_t t = best_packet_target();
  return t == HWY_AVX3 ? "AVX3" : (t == HWY_AVX2 ? "AVX2" : "none");
}

bool force_target(const char* name) {
  if (std::strcmp(name, "auto") == 0) {
    hwy::SetSupportedTargetsForTest(0);
    return true;
  }
  const std::int64_t want = std::strcmp(name, "avx2") == 0 ? HWY_AVX2 : (std::strcmp(name, "avx512") == 0 ? HWY_AVX3 : 0);
  hwy::SetSupportedTargetsForTest(0);
  if (want == 0 || (hwy::SupportedTargets() & want) == 0) return false;
  hwy::SetSupportedTargetsForTest(want | HWY_SCALAR);
  return true;
}

void march(const FixedScene& scene, const RayBatch& batch, BatchOut* out) {
  HWY_DYNAMIC_DISPATCH(March)(scene, batch, out);
}

}  // namespace dasray::packet
#endif  // HWY_ONCE
