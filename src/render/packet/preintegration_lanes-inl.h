// PreintegrationTable::segment in lanes: the float pair table read by gathers, in the scalar
// function's operation order, so (with contraction off) a lane gives its result bit for bit.
// Include after packet_ops-inl.h, inside a Highway foreach_target translation unit.
#if defined(DASRAY_PREINTEGRATION_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_PREINTEGRATION_LANES_INL_H_
#undef DASRAY_PREINTEGRATION_LANES_INL_H_
#else
#define DASRAY_PREINTEGRATION_LANES_INL_H_
#endif

#include <hwy/highway.h>

#include "dasray/preintegration.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// The classified segments from vf (front) to vb (back), one a lane: mean colour r, g, b and
// mean extinction a, as PreintegrationTable::segment gives them.
struct SegmentLanes {
  VF r, g, b, a;
};

HWY_INLINE SegmentLanes segment_lanes(const PreintegrationTable& pre, VF vf, VF vb) {
  const DF df;
  const DI di;
  const TfTable& table = pre.table();
  const VI jf = table_index(table, vf), jb = table_index(table, vb);
  const VF lo = hn::Set(df, table.value_lo), scale = hn::Set(df, table.scale), half = hn::Set(df, 0.5f);
  const VF xf = hn::Mul(hn::Sub(vf, lo), scale), xb = hn::Mul(hn::Sub(vb, lo), scale);
  const VF rf = hn::Sub(xf, hn::Sub(hn::ConvertTo(df, jf), half));
  const VF rb = hn::Sub(xb, hn::Sub(hn::ConvertTo(df, jb), half));
  const float* lanes = pre.lanes();
  const VI stride = hn::Set(di, PreintegrationTable::kStride);
  const VI f0 = hn::Mul(jf, stride), b0 = hn::Mul(jb, stride);
  VF d[4];
  for (int c = 0; c < 4; ++c) {
    const auto at = [&](VI base, int k) { return hn::GatherIndex(df, lanes, hn::Add(base, hn::Set(di, k))); };
    const VF back = hn::Add(at(b0, 4 + c), hn::Mul(at(b0, 8 + c), rb));
    const VF front = hn::Add(at(f0, 4 + c), hn::Mul(at(f0, 8 + c), rf));
    d[c] = hn::Add(hn::Sub(at(b0, c), at(f0, c)), hn::Sub(back, front));
  }
  const VF a = hn::Div(d[3], hn::Sub(xb, xf));
  const MF live = hn::Gt(a, hn::Zero(df));
  SegmentLanes out{hn::IfThenElseZero(live, hn::Div(d[0], d[3])), hn::IfThenElseZero(live, hn::Div(d[1], d[3])),
                   hn::IfThenElseZero(live, hn::Div(d[2], d[3])), hn::IfThenElseZero(live, a)};
  // One entry along the whole chord: that entry, exactly.
  const MF same = hn::RebindMask(df, hn::Eq(jf, jb));
  if (!hn::AllFalse(df, same)) {
    const float* entries = &table.entries[0].r;
    const VI e4 = hn::ShiftLeft<2>(jf);
    VF er, eg, eb;
    entry_color(entries, e4, &er, &eg, &eb);
    const VF ea = hn::GatherIndex(df, entries, hn::Add(e4, hn::Set(di, 3)));
    out.r = hn::IfThenElse(same, er, out.r);
    out.g = hn::IfThenElse(same, eg, out.g);
    out.b = hn::IfThenElse(same, eb, out.b);
    out.a = hn::IfThenElse(same, ea, out.a);
  }
  return out;
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_PREINTEGRATION_LANES_INL_H_
