// Drawing the pieces lanes classified, shared by the lane marches whose per-lane control
// classifies a piece (march_das_bounded_packet.cpp, march_fixed_preint_packet.cpp): each
// lane's piece shaded at its own position and composited "over", in shade()'s and
// composite_over()'s operation order. Include after packet_ops-inl.h.
#if defined(DASRAY_PIECE_DRAW_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_PIECE_DRAW_INL_H_
#undef DASRAY_PIECE_DRAW_INL_H_
#else
#define DASRAY_PIECE_DRAW_INL_H_
#endif

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// A piece a lane draws: draw (nonzero: draw it), its opacity, unshaded colour and the t (mm)
// it is shaded at.
struct DrawLanes {
  alignas(64) std::int32_t draw[kMaxLanes];
  alignas(64) float alpha[kMaxLanes], cr[kMaxLanes], cg[kMaxLanes], cb[kMaxLanes], at[kMaxLanes];
};

// Draws the lanes' pieces into the lane state `s` (its r, g, b, a, view vx, vy, vz), the
// rays being o + d t.
template <class Lanes>
HWY_INLINE void draw_pieces(const Grid& grid, const Shader& shader, bool shaded, const DrawLanes& d, VF ox, VF oy,
                            VF oz, VF dx, VF dy, VF dz, Lanes* s) {
  const DF df;
  const DI di;
  const MF draw = hn::RebindMask(df, hn::Ne(hn::Load(di, d.draw), hn::Zero(di)));
  VF cr = hn::Load(df, d.cr), cg = hn::Load(df, d.cg), cb = hn::Load(df, d.cb);
  if (shaded) {
    const VF at = hn::Load(df, d.at);
    shader.shade(grid.gradient(grid.locate(hn::Add(ox, hn::Mul(dx, at)), hn::Add(oy, hn::Mul(dy, at)),
                                           hn::Add(oz, hn::Mul(dz, at)))),
                 hn::Load(df, s->vx), hn::Load(df, s->vy), hn::Load(df, s->vz), &cr, &cg, &cb);
  }
  composite(draw, hn::Load(df, d.alpha), cr, cg, cb, s->r, s->g, s->b, s->a);
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_PIECE_DRAW_INL_H_
