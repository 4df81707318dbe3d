// PreparedVolume: the checks made once per volume, and the parts built on first use.
#include "dasray/prepared_volume.h"

#include <array>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>

#include "dasray/bspline.h"
#include "dasray/das_bounds.h"
#include "dasray/error.h"
#include "dasray/macrocell_grid.h"
#include "dasray/octant_ranges.h"

namespace dasray {

// One slot per part: its once-flag, the part once built, and a build count for the tests.
struct PreparedVolume::Parts {
  std::array<std::once_flag, kPreparedParts> once;
  std::array<std::atomic<int>, kPreparedParts> builds{};
  GradientTable compact, exact;
  MacrocellGrid cells, bspline_cells;
  OctantRanges octants;
  DasBoundGrid das_bounds;
  Volume bspline;
};

namespace {

// The ray set-up maps world rays into index space with the transpose of the direction matrix and
// shading takes index-space gradients as world normals: both hold only for orthonormal direction
// cosines. The readers refuse sheared headers (io/direction.h, the DICOM reader) and Python checks
// its argument; this catches a library caller's Volume::set_direction with anything else.
void check_direction_is_orthonormal(const Mat3& d) {
  constexpr double kTolerance = 1e-3;  // the readers' tolerance
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) {
      double dot = 0;
      for (int i = 0; i < 3; ++i) dot += d.m[i][a] * d.m[i][b];
      if (!(std::abs(dot - (a == b ? 1.0 : 0.0)) <= kTolerance))
        throw Error(ErrorKind::unsupported, std::string("volume direction: columns ") + "xyz"[a] + " and " + "xyz"[b] +
                                                " have dot product " + std::to_string(dot) + ", expected " +
                                                (a == b ? "1" : "0") + " (orthonormal direction cosines; sheared grids are unsupported)");
    }
}

std::string dims_text(Dims d) { return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z); }

// Builds `part` into `slot` once, whoever asks first; the others wait for it.
template <class T, class Build>
const T& built_once(std::once_flag& once, std::atomic<int>& builds, T& slot, Build build) {
  std::call_once(once, [&] {
    slot = build();
    builds.fetch_add(1, std::memory_order_relaxed);
  });
  return slot;
}

}  // namespace

PreparedVolume::PreparedVolume(std::shared_ptr<const Volume> volume, std::shared_ptr<Parts> parts)
    : volume_(std::move(volume)), parts_(std::move(parts)) {
  if (!volume_ || volume_->bytes().empty()) throw Error(ErrorKind::argument, "cannot render an empty volume");
  check_direction_is_orthonormal(volume_->direction());
}

PreparedVolume::PreparedVolume(std::shared_ptr<const Volume> volume)
    : PreparedVolume(std::move(volume), std::make_shared<Parts>()) {}

PreparedVolume::PreparedVolume(Volume volume) : PreparedVolume(std::make_shared<const Volume>(std::move(volume))) {}

PreparedVolume PreparedVolume::borrow(const Volume& volume) {
  // The aliasing constructor with no owner: a shared_ptr that points at `volume` and frees nothing.
  return PreparedVolume(std::shared_ptr<const Volume>(std::shared_ptr<void>(), &volume));
}

PreparedVolume PreparedVolume::with_gradients(std::shared_ptr<const GradientTable> gradients) const {
  if (gradients && !gradients->empty() && !(gradients->dims() == volume_->dims()))
    throw Error(ErrorKind::argument, "gradient table: built for a " + dims_text(gradients->dims()) + " volume, not this " +
                                         dims_text(volume_->dims()) + " one");
  PreparedVolume out(volume_, parts_);
  out.gradients_override_ = gradients && !gradients->empty() ? std::move(gradients) : nullptr;
  return out;
}

const GradientTable& PreparedVolume::gradients(GradientFormat format) const {
  if (gradients_override_) return *gradients_override_;
  const bool exact = format == GradientFormat::exact;
  const auto part = std::size_t(exact ? PreparedPart::exact_gradients : PreparedPart::compact_gradients);
  return built_once(parts_->once[part], parts_->builds[part], exact ? parts_->exact : parts_->compact,
                    [&] { return GradientTable(*volume_, format); });
}

const MacrocellGrid& PreparedVolume::macrocells() const {
  const auto part = std::size_t(PreparedPart::macrocells);
  return built_once(parts_->once[part], parts_->builds[part], parts_->cells, [&] { return MacrocellGrid(*volume_); });
}

const DasBoundGrid& PreparedVolume::das_bounds() const {
  const auto part = std::size_t(PreparedPart::das_bounds);
  return built_once(parts_->once[part], parts_->builds[part], parts_->das_bounds, [&] { return DasBoundGrid(*volume_); });
}

const Volume& PreparedVolume::bspline_coefficients() const {
  const auto part = std::size_t(PreparedPart::bspline_coefficients);
  return built_once(parts_->once[part], parts_->builds[part], parts_->bspline,
                    [&] { return dasray::bspline_coefficients(*volume_); });
}

const MacrocellGrid& PreparedVolume::bspline_macrocells() const {
  const Volume& coefficients = bspline_coefficients();
  const auto part = std::size_t(PreparedPart::bspline_macrocells);
  return built_once(parts_->once[part], parts_->builds[part], parts_->bspline_cells,
                    [&] { return MacrocellGrid(coefficients); });
}

const OctantRanges& PreparedVolume::octant_ranges() const {
  const auto part = std::size_t(PreparedPart::octant_ranges);
  return built_once(parts_->once[part], parts_->builds[part], parts_->octants, [&] { return OctantRanges(*volume_); });
}

int PreparedVolume::times_built(PreparedPart part) const {
  return parts_->builds[std::size_t(part)].load(std::memory_order_relaxed);
}

}  // namespace dasray
