// Deferred shading for the fixed-step packet march: a lane that draws a sample queues it (its
// ray, trilinear cell, TF entry, view vector and weight (1 - A) alpha) instead of shading it in
// its own step, and the queue shades W samples at a time in full vectors. In a step that draws,
// only about a third of the lanes draw (native Cranium, fixed 0.5 + skipping: 4.8 of 16), so
// shading in the step ran two thirds of its lanes for nothing; it is the costliest part of a
// sample (8 code reads and decodes, 21 lerps, the Blinn-Phong terms, 3 colour reads).
//
// Exact: the opacity A and the weight are composited in the step as before (the next sample's
// weight needs A), and the colour sum C += w c is added to the ray's output in the queue's
// order, which is each ray's sample order, so every ray gets the scalar path's additions in the
// scalar path's order. Include after packet_ops-inl.h.
#if defined(DASRAY_DEFERRED_SHADING_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_DEFERRED_SHADING_INL_H_
#undef DASRAY_DEFERRED_SHADING_INL_H_
#else
#define DASRAY_DEFERRED_SHADING_INL_H_
#endif

#include <cstdint>

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

// Moves the lanes of a mask to the front of a vector, in order (the rest undefined). AVX-512 has
// it in one instruction (hn::Compress); Highway 1.0.3's AVX2 Compress copies its 1 KiB index
// table onto the stack at every call (+28 % a frame here), so on AVX2 the lanes' numbers are
// gathered once and each vector permuted by them.
class ToFront {
 public:
  explicit ToFront(MF mask) {
#if HWY_TARGET != HWY_AVX2
    mask_ = mask;
#else
    alignas(64) std::int32_t lane[kMaxLanes] = {};  // past the mask's lanes: lane 0, any lane will do
    int n = 0;
    for_each_lane(DF(), mask, [&](int l) { lane[n++] = l; });
    to_front_ = hn::SetTableIndices(DF(), lane);
#endif
  }
  HWY_INLINE VF operator()(VF v) const {
#if HWY_TARGET == HWY_AVX2
    return hn::TableLookupLanes(v, to_front_);
#else
    return hn::Compress(v, mask_);
#endif
  }
  HWY_INLINE VI operator()(VI v) const {
    const DF df;
    return hn::BitCast(DI(), (*this)(hn::BitCast(df, v)));
  }

 private:
#if HWY_TARGET == HWY_AVX2
  decltype(hn::SetTableIndices(DF(), static_cast<const std::int32_t*>(nullptr))) to_front_;
#else
  MF mask_;
#endif
};

class DeferredShading {
 public:
  // Adds the shaded colours to out->r, g, b (which start at 0 for every ray of the batch).
  DeferredShading(const Grid& grid, const Shader& shader, const float* entries, bool shaded, BatchOut* out)
      : grid_(grid), shader_(shader), entries_(entries), shaded_(shaded), out_(out) {}

  // composite_over()'s opacity half on the lanes of `draw` (a[] is the lanes' A), and their
  // colour half queued.
  HWY_INLINE void draw(MF draw, VF alpha, VI ray, const Cell& cell, VI entry4, VF vx, VF vy, VF vz, float* a) {
    const DF df;
    const DI di;
    const VF acc_a = hn::Load(df, a);
    const VF w = hn::Mul(hn::Sub(hn::Set(df, 1.0f), acc_a), alpha);
    hn::Store(hn::IfThenElse(draw, hn::Add(acc_a, w), acc_a), df, a);
    // Each field with the drawing lanes moved to the front, stored whole (the queue has room for
    // a full vector past its end).
    const ToFront to_front(draw);
    const auto put_i = [&](VI v, std::int32_t* q) { hn::StoreU(to_front(v), di, q + count_); };
    const auto put_f = [&](VF v, float* q) { hn::StoreU(to_front(v), df, q + count_); };
    put_i(ray, ray_), put_i(cell.index, index_), put_i(entry4, entry4_);
    put_f(cell.u, u_), put_f(cell.v, v_), put_f(cell.w, w_);
    put_f(vx, vx_), put_f(vy, vy_), put_f(vz, vz_), put_f(w, weight_);
    const int queued = static_cast<int>(hn::CountTrue(df, draw));
    count_ += queued;
    const int W = static_cast<int>(hn::Lanes(df));
    if (count_ >= W) shade_first(W);
  }

  // Shades what is still queued (at the batch's end).
  void flush() {
    const int W = static_cast<int>(hn::Lanes(DF()));
    while (count_ > 0) shade_first(count_ < W ? count_ : W);
  }

 private:
  static constexpr int kCapacity = 2 * kMaxLanes;

  // Shades queue entries [0, n), n <= W, adds w c to their rays in queue order and moves the
  // rest (fewer than W) to the front.
  HWY_INLINE void shade_first(int n) {
    const DF df;
    const DI di;
    const int W = static_cast<int>(hn::Lanes(df));
    for (int l = n; l < W; ++l)  // lanes past the queue's end read voxel 0 and entry 0
      index_[l] = entry4_[l] = 0, u_[l] = v_[l] = w_[l] = vx_[l] = vy_[l] = vz_[l] = weight_[l] = 0.0f;
    const Cell cell{hn::LoadU(di, index_), hn::LoadU(df, u_), hn::LoadU(df, v_), hn::LoadU(df, w_)};
    VF cr, cg, cb;
    entry_color(entries_, hn::LoadU(di, entry4_), &cr, &cg, &cb);
    if (shaded_)
      shader_.shade(grid_.gradient(cell), hn::LoadU(df, vx_), hn::LoadU(df, vy_), hn::LoadU(df, vz_), &cr, &cg, &cb);
    const VF w = hn::LoadU(df, weight_);
    alignas(64) float pr[kMaxLanes], pg[kMaxLanes], pb[kMaxLanes];
    hn::Store(hn::Mul(w, cr), df, pr);
    hn::Store(hn::Mul(w, cg), df, pg);
    hn::Store(hn::Mul(w, cb), df, pb);
    for (int l = 0; l < n; ++l) {
      const int i = ray_[l];
      out_->r[i] += pr[l], out_->g[i] += pg[l], out_->b[i] += pb[l];
    }
    count_ -= n;
    if (count_ > 0) {  // count_ < W: one vector a field
      const auto move_i = [&](std::int32_t* q) { hn::StoreU(hn::LoadU(di, q + n), di, q); };
      const auto move_f = [&](float* q) { hn::StoreU(hn::LoadU(df, q + n), df, q); };
      move_i(ray_), move_i(index_), move_i(entry4_);
      move_f(u_), move_f(v_), move_f(w_), move_f(vx_), move_f(vy_), move_f(vz_), move_f(weight_);
    }
  }

  const Grid& grid_;
  const Shader& shader_;
  const float* entries_;
  bool shaded_;
  BatchOut* out_;
  int count_ = 0;
  // The queue, fields apart (filled below count_, room for a full vector past it).
  alignas(64) std::int32_t ray_[kCapacity], index_[kCapacity], entry4_[kCapacity];
  alignas(64) float u_[kCapacity], v_[kCapacity], w_[kCapacity], vx_[kCapacity], vy_[kCapacity], vz_[kCapacity],
      weight_[kCapacity];
};

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_DEFERRED_SHADING_INL_H_
