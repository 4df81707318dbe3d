#pragma once
// A volume prepared for rendering, Open VKL's commit model: the voxels plus everything
// render() derives from them that depends on neither the transfer function nor the view --
// the gradient table (compact or exact), the macrocell grid and its octants' ranges (iso), the bounded DAS rule's block
// bounds (das_bounds.h) and the cubic B-spline's coefficients and their macrocells
// (bspline.h). It is checked once, when made; each costly part is built the first time a
// render needs it (once, even under concurrent renders: std::call_once) and kept, so an
// interactive caller pays for it on one render only, as that render's preprocessing.
//
// Copies are cheap and share the volume and the parts built so far (the object is a handle).
#include <memory>

#include "dasray/gradient_table.h"
#include "dasray/volume.h"

namespace dasray {

class MacrocellGrid;
class OctantRanges;
class DasBoundGrid;

// The parts built on demand, for PreparedVolume::times_built.
enum class PreparedPart {
  compact_gradients,
  exact_gradients,
  macrocells,
  das_bounds,
  bspline_coefficients,
  bspline_macrocells,
  octant_ranges,
};
inline constexpr int kPreparedParts = 7;

class PreparedVolume {
 public:
  // Takes the volume (moved in, or shared). Throws argument for an empty volume and
  // unsupported for direction cosines that are not orthonormal (sheared grids).
  explicit PreparedVolume(Volume volume);
  explicit PreparedVolume(std::shared_ptr<const Volume> volume);
  // Prepares `volume` without copying it: the caller keeps it alive, unchanged, for as long
  // as this object or a copy of it lives (Open VKL's shared data). Throws as above.
  static PreparedVolume borrow(const Volume& volume);

  // The same volume and built parts, shading and stepping DAS from `gradients` instead of the
  // volume's own table (e.g. a table of a smoothed copy, --smooth-gradients) in whichever
  // format it has. Throws argument when the table was built for other dims.
  PreparedVolume with_gradients(std::shared_ptr<const GradientTable> gradients) const;

  const Volume& volume() const { return *volume_; }
  // The parts, each built on the first call (thread-safe) and kept. Throw memory as their
  // builders do. gradients() returns the table given to with_gradients when there is one.
  const GradientTable& gradients(GradientFormat format = GradientFormat::compact) const;
  const MacrocellGrid& macrocells() const;
  const DasBoundGrid& das_bounds() const;
  const Volume& bspline_coefficients() const;
  const MacrocellGrid& bspline_macrocells() const;  // the coefficients' ranges bound the spline
  const OctantRanges& octant_ranges() const;         // the macrocells' 4^3 octants (iso skipping)

  // How many times `part` has been built for this volume (0 or 1; for tests).
  int times_built(PreparedPart part) const;

 private:
  struct Parts;
  PreparedVolume(std::shared_ptr<const Volume> volume, std::shared_ptr<Parts> parts);

  std::shared_ptr<const Volume> volume_;
  std::shared_ptr<Parts> parts_;
  std::shared_ptr<const GradientTable> gradients_override_;
};

}  // namespace dasray
