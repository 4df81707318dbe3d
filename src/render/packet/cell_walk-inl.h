// The macrocell walk in lanes: empty_space.h's visit_interval, visit_crossing, visit_cell and first_sample_at_or_after for
// every lane of a packet at once, in their operation order (the lattice arithmetic in double,
// as there), so the fixed-step packet march jumps to exactly the samples the per-ray path
// jumps to. Compiled once per Highway target, like packet_ops-inl.h.
#if defined(DASRAY_CELL_WALK_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef DASRAY_CELL_WALK_INL_H_
#undef DASRAY_CELL_WALK_INL_H_
#else
#define DASRAY_CELL_WALK_INL_H_
#endif

#include <cmath>
#include <cstdint>

#include <hwy/highway.h>

#include "dasray/macrocell_grid.h"
#include "render/empty_space.h"
#include "render/packet/packet_ops-inl.h"

HWY_BEFORE_NAMESPACE();
namespace dasray::packet {
namespace HWY_NAMESPACE {

struct LaneCell {
  MF empty;
  VF t_exit;  // +inf where the ray never leaves the cell inside the box
};

class CellWalk {
 public:
  explicit CellWalk(const CellSkipper& s)
      : occupied_(reinterpret_cast<const std::int32_t*>(s.occupied)),
        octants_(reinterpret_cast<const std::int32_t*>(s.octants)) {
    const DF df;
    const DI di;
    const int cells[3] = {s.cells_x, s.cells_y, s.cells_z};
    const float max[3] = {s.max_x, s.max_y, s.max_z};
    for (int a = 0; a < 3; ++a) {
      max_[a] = hn::Set(df, max[a]);
      last_[a] = hn::Set(di, cells[a] - 1);
      last_octant_[a] = hn::Set(di, detail::voxel_of(max[a], max[a]) >> detail::kOctantShift);
    }
    cells_x_ = hn::Set(di, s.cells_x);
    cells_y_ = hn::Set(di, s.cells_y);
  }

  // visit_interval: the empty cube of cells around each lane's point where its cell is empty,
  // else the cell. The gather comes first (its byte holds the cube's radius), then the exits.
  HWY_INLINE LaneCell visit(const VF o[3], const VF d[3], const VF inv[3], VF t) const {
    const DF df;
    const DI di;
    VI c[3];
    for (int a = 0; a < 3; ++a) {
      const VF p = hn::Add(o[a], hn::Mul(d[a], t));
      c[a] = hn::ShiftRight<MacrocellGrid::kCellShift>(hn::ConvertTo(di, clamp(p, max_[a])));
    }
    const VI byte = gather_level(c);
    const auto empty = hn::Eq(hn::And(byte, hn::Set(di, kCellOccupied)), hn::Zero(di));
    const VI r = hn::IfThenElse(empty, hn::ShiftRight<1>(byte), hn::Set(di, 1));
    VF exit[3];
    for (int a = 0; a < 3; ++a) exit[a] = axis_exit(o[a], d[a], inv[a], c[a], last_[a], r, kCell);
    const VF e = min_of(exit[0], min_of(exit[1], exit[2]));
    return {hn::RebindMask(df, empty), e};
  }

  // visit_crossing: visit's interval where the lane's cell is empty, else the 4^3 octant holding
  // its point, empty where the octant's bit (CellSkipper::octants) is clear.
  HWY_INLINE LaneCell visit_crossing(const VF o[3], const VF d[3], const VF inv[3], VF t) const {
    if (!octants_) return visit(o, d, inv, t);
    const DF df;
    const DI di;
    VI v[3], c[3], f[3];
    for (int a = 0; a < 3; ++a) {
      const VF p = hn::Add(o[a], hn::Mul(d[a], t));
      v[a] = hn::ConvertTo(di, clamp(p, max_[a]));
      c[a] = hn::ShiftRight<MacrocellGrid::kCellShift>(v[a]);
      f[a] = hn::ShiftRight<detail::kOctantShift>(v[a]);
    }
    const VI cell = cell_index(c);
    const VI byte = gather_byte(occupied_, cell);
    const auto coarse = hn::Eq(hn::And(byte, hn::Set(di, kCellOccupied)), hn::Zero(di));
    const VI r = hn::IfThenElse(coarse, hn::ShiftRight<1>(byte), hn::Set(di, 1));
    const VI one = hn::Set(di, 1);
    const VI octant = hn::Or(hn::And(f[0], one), hn::Or(hn::ShiftLeft<1>(hn::And(f[1], one)), hn::ShiftLeft<2>(hn::And(f[2], one))));
    const VI bit = hn::And(hn::Shr(gather_byte(octants_, cell), octant), one);
    const auto empty = hn::Or(coarse, hn::Eq(bit, hn::Zero(di)));
    // One exit a lane: its empty cube of cells where the cell is empty, else its octant.
    const VF size = hn::IfThenElse(hn::RebindMask(df, coarse), hn::Set(df, kCell), hn::Set(df, kOctant));
    const VI radius = hn::IfThenElse(coarse, r, one);
    VF exit[3];
    for (int a = 0; a < 3; ++a)
      exit[a] = axis_exit(o[a], d[a], inv[a], hn::IfThenElse(coarse, c[a], f[a]),
                          hn::IfThenElse(coarse, last_[a], last_octant_[a]), radius, size);
    const VF e = min_of(exit[0], min_of(exit[1], exit[2]));
    return {hn::RebindMask(df, empty), e};
  }

  // visit_cell at o + d t (inv = RayInverse::inv); cell_levels pads its bytes so the 32-bit
  // gather of the last cell's byte stays inside them.
  HWY_INLINE LaneCell visit_cell(const VF o[3], const VF d[3], const VF inv[3], VF t) const {
    const DF df;
    const DI di;
    VI c[3];
    VF exit[3];
    for (int a = 0; a < 3; ++a) {
      const VF p = hn::Add(o[a], hn::Mul(d[a], t));
      c[a] = hn::ShiftRight<MacrocellGrid::kCellShift>(hn::ConvertTo(di, clamp(p, max_[a])));
      exit[a] = axis_exit(o[a], d[a], inv[a], c[a], last_[a], hn::Set(di, 1), kCell);
    }
    const VI byte = hn::And(gather_level(c), hn::Set(di, kCellOccupied));
    const VF e = min_of(exit[0], min_of(exit[1], exit[2]));
    return {hn::RebindMask(df, hn::Eq(byte, hn::Zero(di))), e};
  }

 private:
  // clampf(x, 0, max): x < 0 ? 0 : (x > max ? max : x).
  HWY_INLINE static VF clamp(VF x, VF max) {
    const DF df;
    return hn::IfThenElse(hn::Lt(x, hn::Zero(df)), hn::Zero(df), hn::IfThenElse(hn::Gt(x, max), max, x));
  }
  HWY_INLINE static VF min_of(VF a, VF b) { return hn::IfThenElse(hn::Lt(a, b), a, b); }
  static constexpr float kCell = MacrocellGrid::kCellSize, kOctant = 1 << detail::kOctantShift;  // voxels
  HWY_INLINE VI cell_index(const VI c[3]) const {
    return hn::Add(c[0], hn::Mul(cells_x_, hn::Add(c[1], hn::Mul(cells_y_, c[2]))));
  }
  // The byte of `cell` in a per-cell byte array (padded for the 32-bit gather).
  HWY_INLINE static VI gather_byte(const std::int32_t* bytes, VI cell) {
    const DI di;
    return hn::And(hn::GatherOffset(di, bytes, cell), hn::Set(di, 0xff));
  }
  // The byte of cell c (empty_space.h: kCellOccupied or twice the empty radius).
  HWY_INLINE VI gather_level(const VI c[3]) const { return gather_byte(occupied_, cell_index(c)); }
  // detail::axis_exit: the cube of cells c - r + 1 .. c + r - 1, cells of `cell_voxels` a side.
  HWY_INLINE static VF axis_exit(VF o, VF d, VF inv, VI c, VI last, VI r, float cell_voxels) {
    return axis_exit(o, d, inv, c, last, r, hn::Set(DF(), cell_voxels));
  }
  HWY_INLINE static VF axis_exit(VF o, VF d, VF inv, VI c, VI last, VI r, VF size) {
    const DF df;
    const DI di;
    const VF inf = hn::Set(df, INFINITY);
    const VI hi = hn::Add(c, r), lo = hn::Sub(hn::Add(c, hn::Set(di, 1)), r);  // the planes c + r, c - r + 1
    const VF up = hn::Mul(hn::Sub(hn::Mul(hn::ConvertTo(df, hi), size), o), inv);
    const VF down = hn::Mul(hn::Sub(hn::Mul(hn::ConvertTo(df, lo), size), o), inv);
    const VF pos = hn::IfThenElse(hn::RebindMask(df, hn::Gt(hi, last)), inf, up);
    const VF neg = hn::IfThenElse(hn::RebindMask(df, hn::Gt(hn::Set(di, 1), lo)), inf, down);
    return hn::IfThenElse(hn::Gt(d, hn::Zero(df)), pos, hn::IfThenElse(hn::Lt(d, hn::Zero(df)), neg, inf));
  }

  const std::int32_t* occupied_;
  const std::int32_t* octants_;  // nullptr: visit_crossing is visit
  VF max_[3];
  VI last_[3], last_octant_[3];
  VI cells_x_, cells_y_;
};

// first_sample_at_or_after(t, t0, dt, offset, n) per lane, in double as the scalar one.
HWY_INLINE VI lane_first_sample(VF t, VF t0, float dt, VF offset, VI n) {
  const DF df;
  const DI di;
#if HWY_TARGET == HWY_SCALAR  // one lane: the scalar function itself
  (void)df;
  return hn::Set(di, static_cast<std::int32_t>(dasray::first_sample_at_or_after(
                         hn::GetLane(t), hn::GetLane(t0), dt, hn::GetLane(offset), hn::GetLane(n))));
#else
  const hn::Half<DF> dh;
  const hn::Half<DI> dhi;
  const hn::Rebind<double, hn::Half<DF>> dd;
  using VH = hn::Vec<hn::Half<DF>>;
  const auto half = [&](VH tv, VH t0v, VH ov, hn::Vec<hn::Half<DI>> nv) {
    const auto td = hn::PromoteTo(dd, tv), t0d = hn::PromoteTo(dd, t0v), od = hn::PromoteTo(dd, ov);
    const auto nd = hn::PromoteTo(dd, nv);
    auto k = hn::Ceil(hn::Sub(hn::Div(hn::Sub(td, t0d), hn::Set(dd, double(dt))), od));
    k = hn::IfThenElse(hn::Lt(k, hn::Zero(dd)), hn::Zero(dd), hn::IfThenElse(hn::Gt(k, nd), nd, k));
    return hn::DemoteTo(dhi, k);
  };
  const auto lo = half(hn::LowerHalf(dh, t), hn::LowerHalf(dh, t0), hn::LowerHalf(dh, offset), hn::LowerHalf(dhi, n));
  const auto hi = half(hn::UpperHalf(dh, t), hn::UpperHalf(dh, t0), hn::UpperHalf(dh, offset), hn::UpperHalf(dhi, n));
  const VI k = hn::Combine(di, hi, lo);
  return hn::IfThenElse(hn::RebindMask(di, hn::Lt(t, hn::Set(df, INFINITY))), k, n);
#endif
}

}  // namespace HWY_NAMESPACE
}  // namespace dasray::packet
HWY_AFTER_NAMESPACE();

#endif  // DASRAY_CELL_WALK_INL_H_
