#pragma once
// Pre-integrated classification (Engel, Kraus and Ertl 2001) over the renderer's
// classification table. A segment whose reconstructed value runs linearly from s_f to s_b
// over a length L gets the extinction of the whole segment instead of the extinction at one
// sample:
//
//   tau = L * (S(s_b) - S(s_f)) / (s_b - s_f),   S(s) = integral of sigma up to s,
//
// exact for any L because the value is linear in the path parameter, so the path integral of
// sigma(s(t)) is the value integral of sigma divided by the slope. sigma is the table's own
// piecewise-constant extinction (entry j covers table coordinates [j - 1/2, j + 1/2), as
// TfTable::index rounds), so S is exact, piecewise linear, and a segment whose two ends fall
// in one entry is that entry, bit for bit the non-pre-integrated classification.
//
// Colour, and the approximation taken for self-attenuation: the segment's colour is the
// extinction-weighted mean colour K / S over the segment (K the integral of sigma * colour),
// composited with the segment's exact opacity 1 - exp(-tau). That is exact when the colour is
// constant along the segment, whatever sigma does; when it varies, the true emission weights
// the front of the segment more (it is less attenuated). With u the optical depth into the
// segment, the error is  integral_0^tau c(u) (exp(-u) - (1 - exp(-tau)) / tau) du, whose
// weight integrates to zero, so |error| <= (max c - min c) / 2 * W(tau) with
// W(tau) = integral |exp(-u) - (1 - exp(-tau)) / tau| du ~ tau^2 / 4 for small tau
// (segment_colour_error_weight below; preintegration_test checks it against 10 000 sub-steps).
#include <cstdint>
#include <vector>

#include "dasray/transfer_function.h"

namespace dasray {

// A classified segment: .r .g .b the mean (unshaded, not premultiplied) colour, .a the mean
// extinction per voxel, so alpha = 1 - exp(-a * length / voxel) as for a table entry.
using SegmentClass = Rgba;

// The arithmetic is float, in an order the packet core's lanes repeat exactly (its gathers
// read the same table, so lanes and the scalar march agree bit for bit): each prefix integral
// is held as a float pair hi + lo (its double value to about 48 bits), so S(s_b) - S(s_f) is
// taken as (hi_b - hi_f) + (lo_b - lo_f + the two partial entries) without the cancellation
// a single float prefix of up to 4096 entries would suffer; the in-entry offset
// x - (j - 1/2) is exact in float. It agrees with the double computation to a few float ulps
// of the segment's mean (preintegration_test).
class PreintegrationTable {
 public:
  // Floats a table entry j holds in `lanes()`: the prefix hi (4), lo (4) at the edge j - 1/2,
  // and the entry's sigma * colour, sigma (4), in the channel order r, g, b, sigma.
  static constexpr int kStride = 12;

  PreintegrationTable() = default;
  // Keeps a pointer to `table`, which must outlive this object.
  explicit PreintegrationTable(const TfTable& table);

  bool empty() const { return table_ == nullptr; }
  // The segment from value vf (front) to vb (back).
  SegmentClass segment(float vf, float vb) const {
    const std::uint32_t jf = table_->index(vf), jb = table_->index(vb);
    // One entry along the whole chord: that entry, exactly (the constant-segment case).
    if (jf == jb) return table_->entries[jf];
    const float xf = (vf - table_->value_lo) * table_->scale, xb = (vb - table_->value_lo) * table_->scale;
    // The offset into the entry, from its lower edge (negative or past 1 beyond the table's
    // ends, whose entries extend to infinity).
    const float rf = xf - (float(jf) - 0.5f), rb = xb - (float(jb) - 0.5f);
    const float* f = &lanes_[std::size_t(jf) * kStride];
    const float* b = &lanes_[std::size_t(jb) * kStride];
    float d[4];
    for (int c = 0; c < 4; ++c) d[c] = (b[c] - f[c]) + ((b[4 + c] + b[8 + c] * rb) - (f[4 + c] + f[8 + c] * rf));
    SegmentClass out;
    out.a = d[3] / (xb - xf);
    if (!(out.a > 0.0f)) return {0, 0, 0, 0};
    out.r = d[0] / d[3];
    out.g = d[1] / d[3];
    out.b = d[2] / d[3];
    return out;
  }
  // The table the lanes gather from (kStride floats an entry).
  const float* lanes() const { return lanes_.data(); }
  const TfTable& table() const { return *table_; }

 private:
  const TfTable* table_ = nullptr;
  std::vector<float> lanes_;
};

// W(tau) above: the bound on the self-attenuation error per unit of colour range is
// (colour range) / 2 * segment_colour_error_bound(tau).
double segment_colour_error_weight(double tau);

}  // namespace dasray
