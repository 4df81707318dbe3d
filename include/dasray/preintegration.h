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

class PreintegrationTable {
 public:
  PreintegrationTable() = default;
  // Keeps a pointer to `table`, which must outlive this object.
  explicit PreintegrationTable(const TfTable& table);

  bool empty() const { return table_ == nullptr; }
  // The segment from value vf (front) to vb (back).
  SegmentClass segment(float vf, float vb) const;

 private:
  // The integrals of sigma and sigma * rgb from coordinate -1/2 to x (unclamped).
  void integrals(double x, double out[4]) const;

  const TfTable* table_ = nullptr;
  // prefix_[4 j + c]: integral up to the edge j - 1/2 of sigma (c = 3) and sigma * colour c.
  std::vector<double> prefix_;
};

// W(tau) above: the bound on the self-attenuation error per unit of colour range is
// (colour range) / 2 * segment_colour_error_bound(tau).
double segment_colour_error_weight(double tau);

}  // namespace dasray
