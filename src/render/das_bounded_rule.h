#pragma once
// The bounded DAS step rule (docs/ALGORITHM.md, "The bounded rule"): the longest step in
// [D1, D2] whose segment provably (a) holds no crossing of T when the step exceeds D1 and
// (b) changes the composited opacity by at most the tolerance, from one bound per block on
// the field's rate of change (DasBoundGrid) and the range of the TF's extinction.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dasray/transfer_function.h"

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
  // max - min of sigma over every entry a value in [a, b] can classify to.
  float spread(float a, float b) const {
    const std::uint32_t i = table_->index(a), j = table_->index(b);
    if (i == j) return 0.0f;
    const int n = int(table_->entries.size());
    const int k = std::bit_width(unsigned(j - i + 1)) - 1;
    const std::size_t p = std::size_t(k) * n + i, q = std::size_t(k) * n + (j + 1 - (1u << k));
    const float lo = lo_[p] < lo_[q] ? lo_[p] : lo_[q];
    const float hi = hi_[p] > hi_[q] ? hi_[p] : hi_[q];
    return hi - lo;
  }

 private:
  const TfTable* table_ = nullptr;
  int levels_ = 0;
  std::vector<float> lo_, hi_;
};

struct BoundedStepInput {
  float value;          // g_n, the value at the current sample
  float isovalue;       // T (NaN: no crossing to guard)
  float bound;          // largest |d value / d s| within reach, value per voxel of path
  float transmittance;  // 1 - the opacity in front of the segment (error weight)
  float d1, d2;         // voxels; d2 already limited to DasBoundGrid::kReach
  float tolerance;      // largest error of the segment's composited opacity
  bool composite = true;  // false (das-iso): only the crossing guard applies
};

// Voxels. Within a step h the value stays in [g - B h, g + B h] (B the bound), so:
//  - no crossing of T if |g - T| > B h: the step is at most max(D1, |g - T| / B);
//  - the segment's true optical depth and its pre-integrated (or start-classified) one both
//    lie in [h sigma_min, h sigma_max] over that value range, so its opacity is off by at
//    most h (sigma_max - sigma_min), weighted by the transmittance in front of it; the step
//    halves from D2 until that is within the tolerance or D1 is reached.
inline float bounded_das_step(const BoundedStepInput& in, const SigmaRange& sigma) {
  if (std::isnan(in.value) || std::isnan(in.bound)) return in.d1;
  float h = in.d2;
  if (!std::isnan(in.isovalue) && in.bound > 0.0f) {
    const float guard = std::fabs(in.value - in.isovalue) / in.bound;
    if (guard < h) h = guard > in.d1 ? guard : in.d1;
  }
  if (!in.composite) return h;
  while (h > in.d1) {
    const float reach = in.bound * h;
    const float error = in.transmittance * h * sigma.spread(in.value - reach, in.value + reach);
    if (error <= in.tolerance) break;
    h = h * 0.5f > in.d1 ? h * 0.5f : in.d1;
  }
  return h;
}

}  // namespace dasray
