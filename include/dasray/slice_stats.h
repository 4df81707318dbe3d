#pragma once
// What a slice viewer measures on a slice: statistics of the values inside a circle (a region of
// interest, ROI: mean/SD/min/max in the scan's units, Hounsfield units for CT) and the display
// window a slice starts with.
#include <cstdint>
#include <optional>

#include "dasray/io_medical.h"
#include "dasray/reslice.h"

namespace dasray {

struct RegionStats {
  std::int64_t count = 0;  // pixels inside the region and inside the volume
  double mean = 0, sd = 0, min = 0, max = 0;  // sd: the population's (divides by count)
  double area_mm2 = 0;     // count times the pixel's area
};

// Statistics of the slice's values at the pixels whose centres lie within `radius_mm` of
// `centre_mm` (world LPS mm, projected onto the slice's plane); NaN pixels (outside the volume)
// are left out. A slice along the voxel axes holds the stored values, so a uniform region reads
// its value exactly. Throws argument for a negative or non-finite radius; count is 0 when no
// pixel is inside.
RegionStats circle_stats(const SliceImage& slice, Vec3 centre_mm, double radius_mm);

// The window a slice of `volume` opens with, as `dasray slice` chooses it: the file's own
// (DICOM, .inv3), else a soft-tissue window (W400/L40) for Hounsfield data, else the full range.
WindowLevel default_slice_window(const Volume& volume, const MedicalInfo* info = nullptr);

}  // namespace dasray
