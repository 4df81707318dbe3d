#pragma once
// The bounded DAS step rule (docs/ALGORITHM.md, "The bounded rule"): the longest step in
// [D1, D2] whose segment provably (a) holds no crossing of T when the step exceeds D1 and
// (b) changes the composited opacity by at most the tolerance, from one bound per block on
// the field's rate of change (DasBoundGrid) and the range of the TF's extinction.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dasray/das_bounds.h"
#include "dasray/transfer_function.h"
#include "ray_context.h"

namespace dasray {

// Range minimum and maximum of the table's extinction over any run of entries, O(1) a query
// (a sparse table: level k holds the extremes over 2^k entries).
class SigmaRange {
 public:
  SigmaRange() = default;
  explicit SigmaRange(const TfTable& table) : table_(&table) {
    const int n = int(table.entries.size());
    levels_ = std::bit_width(unsigned(n));
    lo_.resize(std::size_t(levels_) * n);
    hi_.resize(std::size_t(levels_) * n);
    for (int i = 0; i < n; ++i) lo_[i] = hi_[i] = table.entries[i].a;
    for (int k = 1; k < levels_; ++k)
      for (int i = 0; i + (1 << k) <= n; ++i) {
        const std::size_t a = std::size_t(k - 1) * n + i, b = a + (std::size_t(1) << (k - 1));
        lo_[std::size_t(k) * n + i] = lo_[a] < lo_[b] ? lo_[a] : lo_[b];
        hi_[std::size_t(k) * n + i] = hi_[a] > hi_[b] ? hi_[a] : hi_[b];
      }
  }
  bool empty() const { return table_ == nullptr; }
  // sigma of the entry value v classifies to.
  float at(float v) const { return table_->entries[table_->index(v)].a; }
  // max - min of sigma over every entry a value in [a, b] can classify to.
  float spread(float a, float b) const {
    float lo, hi;
    extremes(a, b, &lo, &hi);
    return hi - lo;
  }
  // min and max of sigma over every entry a value in [a, b] can classify to.
  void extremes(float a, float b, float* lo, float* hi) const {
    const std::uint32_t i = table_->index(a), j = table_->index(b);
    if (i == j) {
      *lo = *hi = table_->entries[i].a;
      return;
    }
    const int n = int(table_->entries.size());
    const int k = std::bit_width(unsigned(j - i + 1)) - 1;
    const std::size_t p = std::size_t(k) * n + i, q = std::size_t(k) * n + (j + 1 - (1u << k));
    *lo = lo_[p] < lo_[q] ? lo_[p] : lo_[q];
    *hi = hi_[p] > hi_[q] ? hi_[p] : hi_[q];
  }

 private:
  const TfTable* table_ = nullptr;
  int levels_ = 0;
  std::vector<float> lo_, hi_;
};

// What ChangeBound needs of a ray's direction, computed once per ray. u: the index-space
// displacement per voxel of path (|u_a| <= 1), so p(s) = p + u s.
struct BoundRay {
  Vec3f u, abs_u;
  float inv[3], stride[3];  // 1 / u_a and the path length between block faces (inf: u_a == 0)
  BoundRay() : BoundRay(Vec3f{0, 0, 0}) {}
  explicit BoundRay(Vec3f direction) : u(direction), abs_u{std::fabs(u.x), std::fabs(u.y), std::fabs(u.z)} {
    const float d[3] = {u.x, u.y, u.z};
    for (int a = 0; a < 3; ++a) {
      const bool moves = d[a] != 0.0f && !std::isnan(d[a]);
      inv[a] = moves ? 1.0f / d[a] : 0.0f;
      stride[a] = moves ? float(DasBoundGrid::kBlock) / std::fabs(d[a]) : INFINITY;
    }
  }
};

// I(s), the most the value can change along a ray within s voxels of path from its current
// point: the sum over the blocks the ray crosses (DasBoundGrid) of each block's rate along the
// ray times the length inside it, so |g(s) - g(0)| <= I(s). Walked lazily, one block piece at
// a time, up to kMaxPieces pieces ahead (enough for DasBoundGrid::kReach).
//
// One object serves a whole ray (advance() moves it to the next step's start): the pieces a
// step walked and did not pass stay for the next step, whose reach overlaps it, so each block
// face along the ray is found and each block's bound read once a ray, not once a step (the
// walk was the largest part of a bounded step's cost). Positions are voxels of path, sigma =
// t / voxel; the faces are kept as exact block coordinates and converted from the point the
// walk started at, so their rounding does not grow along the ray.
class ChangeBound {
 public:
  static constexpr int kMaxPieces = 20;

  ChangeBound() = default;
  ChangeBound(const DasBoundGrid& grid, const BoundRay& ray) : grid_(&grid), ray_(ray) {}
  // A bound from p alone (path position 0): the one-step form the tests use.
  ChangeBound(const DasBoundGrid& grid, Vec3f p, const BoundRay& ray) : ChangeBound(grid, ray) { advance(p, 0.0f); }

  // The next step starts at path position sigma (never behind the last one), index-space point p.
  void advance(Vec3f p, float sigma) {
    int drop = 0;
    while (drop < n_ && end_[drop] <= sigma) ++drop;
    if (drop == n_) {
      // Nothing walked ahead (a new ray, or a jump past the walk): start afresh from p.
      n_ = 0;
      started_ = false;
      base_p_ = p, base_ = walked_ = sigma;
    } else if (drop > 0) {
      n_ -= drop;
      for (int k = 0; k < n_; ++k) end_[k] = end_[k + drop], rate_[k] = rate_[k + drop];
    }
    at_ = sigma;
  }

  // The first s <= reach at which I(s) may reach `change` (reach when it never does). Sums
  // the pieces from the current point only as far as the answer needs, walking new ones
  // when the carried ones run out.
  float reach_of(float change, float reach) {
    if (!started_) start();
    const float limit = at_ + reach;
    float start = 0, before = 0;
    for (int k = 0;; ++k) {
      if (k == n_) {
        if (!(walked_ < limit && before < change && n_ < kMaxPieces)) break;
        walk();
      }
      const float end = end_[k] - at_;
      float total = before + rate_[k] * (end - start);
      if (std::isnan(total)) total = INFINITY;
      cum_[k] = total;
      if (total >= change) {
        const float s = change > before && rate_[k] > 0.0f ? start + (change - before) / rate_[k] : start;
        return s < reach ? (s > start ? s : start) : reach;
      }
      if (end >= reach) return reach;
      start = end, before = total;
    }
    const float walked = walked_ - at_;
    return walked < reach ? walked : reach;
  }
  // I(s) for s at most reach_of's result (after that call, from the same point).
  float change_within(float s) const {
    float start = 0, before = 0;
    for (int k = 0; k < n_; ++k) {
      const float end = end_[k] - at_;
      if (s <= end) return before + rate_[k] * (s - start);
      start = end, before = cum_[k];
    }
    return INFINITY;
  }

 private:
  // The first block face along each axis from the walk's start (many steps never walk).
  void start() {
    started_ = true;
    const BoundRay& ray = ray_;
    const float c[3] = {base_p_.x, base_p_.y, base_p_.z}, d[3] = {ray.u.x, ray.u.y, ray.u.z};
    constexpr float size = float(DasBoundGrid::kBlock);
    for (int a = 0; a < 3; ++a) {
      if (!(ray.stride[a] < INFINITY)) {
        next_[a] = INFINITY;
        continue;
      }
      // The block face the ray meets first: above c moving up; below it (the one under c
      // when c lies on a face) moving down.
      const float b = std::floor(c[a] / size);
      edge_[a] = d[a] > 0.0f ? (b + 1.0f) * size : (c[a] == b * size ? b - 1.0f : b) * size;
      next_[a] = face(a);
    }
  }
  float face(int a) const {
    const float c = a == 0 ? base_p_.x : (a == 1 ? base_p_.y : base_p_.z);
    return base_ + (edge_[a] - c) * ray_.inv[a];
  }

  // The next piece: up to the nearest block face, with the rate of the block at its middle.
  void walk() {
    const float s_end = min_of(next_[0], min_of(next_[1], next_[2]));
    const float mid = 0.5f * (walked_ + (s_end < INFINITY ? s_end : walked_ + 1.0f)) - base_;
    const Vec3f& u = ray_.u;
    const Vec3f d = grid_->at({base_p_.x + u.x * mid, base_p_.y + u.y * mid, base_p_.z + u.z * mid});
    const float rate = d.x * ray_.abs_u.x + d.y * ray_.abs_u.y + d.z * ray_.abs_u.z;
    rate_[n_] = std::isnan(rate) ? INFINITY : rate;
    end_[n_] = s_end;
    ++n_;
    walked_ = s_end;
    constexpr float size = float(DasBoundGrid::kBlock);
    const float dir[3] = {u.x, u.y, u.z};
    for (int a = 0; a < 3; ++a)
      if (next_[a] <= s_end && ray_.stride[a] < INFINITY) {
        edge_[a] += dir[a] > 0.0f ? size : -size;
        next_[a] = face(a);
      }
  }

  const DasBoundGrid* grid_ = nullptr;
  BoundRay ray_;
  bool started_ = false;
  Vec3f base_p_{0, 0, 0};  // where the walk started, at path position base_
  float base_ = 0, at_ = 0, walked_ = 0;
  float edge_[3] = {0, 0, 0}, next_[3] = {INFINITY, INFINITY, INFINITY};
  int n_ = 0;
  float end_[kMaxPieces], cum_[kMaxPieces], rate_[kMaxPieces];
};

struct BoundedStepInput {
  float value;          // g_n, the value at the current sample
  float isovalue;       // T (NaN: no crossing to guard)
  ChangeBound* change;  // I(s) along the ray from the current sample
  float transmittance;  // 1 - the opacity in front of the segment (error weight)
  float d1, d2;         // voxels; d2 already limited to DasBoundGrid::kReach
  float tolerance;      // largest error of the piece's composited opacity and colour
  bool composite = true;  // false (das-iso): only the crossing guard applies
};

// Voxels. Within a step h the value stays in [g - I(h), g + I(h)] (ChangeBound), so:
//  - no crossing of T if I(h) < |g - T|: the step is at most max(D1, the s where I(s) = |g - T|);
//  - the segment's true optical depth and its pre-integrated (or start-classified) one both
//    lie in [h sigma_min, h sigma_max] over that value range, so its opacity is off by at
//    most h (sigma_max - sigma_min); its colour, shaded at one point, by at most its opacity,
//    h sigma_max. Weighted by the transmittance in front of the piece, the step halves from
//    there until the sum is within the tolerance or D1 is reached.
// bounded_das_step gives the same steps with less work.
inline float walked_das_step(const BoundedStepInput& in, const SigmaRange& sigma) {
  if (std::isnan(in.value)) return in.d1;
  ChangeBound& change = *in.change;
  float h = in.d2;
  if (!std::isnan(in.isovalue)) {
    const float guard = change.reach_of(std::fabs(in.value - in.isovalue), in.d2);
    if (guard < h) h = guard > in.d1 ? guard : in.d1;
  }
  if (!in.composite) return h;
  change.reach_of(INFINITY, h);
  while (h > in.d1) {
    const float reach = change.change_within(h);
    float lo, hi;
    sigma.extremes(in.value - reach, in.value + reach, &lo, &hi);
    // Opacity: at most h (hi - lo) off. Colour: the shaded colour (in [0, 1]) may change
    // anywhere along the piece, so at most its opacity, <= h hi, off.
    const float error = in.transmittance * h * ((hi - lo) + hi);
    if (error <= in.tolerance) break;
    h = h * 0.5f > in.d1 ? h * 0.5f : in.d1;
  }
  return h;
}

// walked_das_step's step, without the walk where its answer is known beforehand: D1 when
// even the colour term of the value's own extinction, transmittance * h * sigma(g), exceeds
// the tolerance at every h > D1 (every range [lo, hi] the loop reads holds sigma(g), so every
// estimate is at least that). That settles most steps inside visible material.
inline float bounded_das_step(const BoundedStepInput& in, const SigmaRange& sigma) {
  if (std::isnan(in.value)) return in.d1;
  if (in.composite && in.transmittance * in.d1 * sigma.at(in.value) >= in.tolerance) return in.d1;
  return walked_das_step(in, sigma);
}

}  // namespace dasray
