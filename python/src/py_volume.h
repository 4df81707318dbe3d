#pragma once
// dasray.Volume on the C++ side: a library Volume plus what Python needs around it (the numpy
// array whose memory it uses, the axis order the user sees, the prepared volume whose parts
// the renders build and keep).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "dasray/io_medical.h"
#include "dasray/label_map.h"
#include "dasray/prepared_volume.h"
#include "dasray/render.h"
#include "dasray/volume.h"

namespace dasray::python {

namespace py = pybind11;

class PyVolume {
 public:
  // Wraps `array` (3-D, axes "zyx" or "xyz") without copying when its memory can serve as the
  // voxels (C- or F-contiguous, uint8/int16/uint16/float32, native byte order); else copies it
  // once. Geometry is in x, y, z order, LPS mm. Throws dasray::Error (argument).
  static std::shared_ptr<PyVolume> from_array(py::array array, const std::string& axes, Vec3 spacing_mm,
                                              Vec3 origin_mm, const Mat3& direction);
  // A volume that owns its voxels (read from a file, a phantom); `.array` is a read-only view
  // of them in "zyx" order, so the cached gradients can never go stale.
  static std::shared_ptr<PyVolume> from_owned(Volume volume, MedicalInfo info = {});

  // The geometry in the user's x, y, z (the library volume may store z fastest, see swapped_).
  Vec3 spacing_mm() const;
  Vec3 origin_mm() const { return volume_->origin_mm(); }
  Mat3 direction() const;
  Dims dims() const;  // x, y, z voxel counts
  ScalarType type() const { return volume_->type(); }
  const std::string& axes() const { return axes_; }
  bool copied() const { return copied_; }
  bool swapped() const { return swapped_; }
  py::object array() const { return array_; }
  const MedicalInfo& medical() const { return info_; }
  double value_min();
  double value_max();

  // A crop box in the user's x, y, z voxel indices, turned into the library volume's.
  CropBox to_storage(const CropBox& crop) const;

  // The volume as it is now, refreshed under the lock (its value range re-read and the
  // prepared volume dropped when the wrapped array's bytes changed since the last call).
  // Call with the GIL released.
  std::shared_ptr<const Volume> current();
  // The same volume prepared for rendering (prepared_volume.h), one per Volume object: the
  // renders build its gradient tables, macrocells, DAS block bounds and cubic coefficients on
  // first use, and later renders reuse them until the voxels change. Call without the GIL.
  PreparedVolume prepared();
  // Forget the prepared parts (the user says the voxels changed).
  void modified();
  // Whether the prepared volume holds `part` (built by an earlier render, not yet dropped).
  bool has_cached(PreparedPart part) const;

  // This volume as a label map drawn in renders of `scan` (label_map.h: resampled to the scan's
  // grid, one smoothed surface per label): built on the first render, then kept for the next
  // one with the same scan voxels, styles and smoothing -- building it costs far more than a
  // render. A change of this volume's voxels, of the scan's, or modified() rebuilds it. Call
  // without the GIL.
  std::shared_ptr<const LabelScene> label_scene(const std::shared_ptr<const Volume>& scan, const LabelColors& colors,
                                                double smoothing_voxels);
  // Whether a label scene is kept, and how many this volume built (for tests).
  bool has_label_scene() const;
  int label_scenes_built() const;

 private:
  void refresh_locked();

  std::shared_ptr<const Volume> volume_;
  std::shared_ptr<void> owner_;  // keeps a wrapped array alive for every library volume over it
  py::object array_;         // the array whose memory the volume uses (or a view of owned voxels)
  std::string axes_ = "zyx";
  bool swapped_ = false;     // memory runs z fastest: the library volume's x axis is the user's z
  bool copied_ = false;      // from_array had to copy
  bool may_change_ = false;  // wraps a writeable array: compare a fingerprint before each render
  MedicalInfo info_;
  mutable std::mutex mutex_;
  std::uint64_t fingerprint_ = 0;
  std::optional<PreparedVolume> prepared_;  // made on the first render
  // The kept label scene and what it was built for (label_scene()).
  struct KeptLabelScene {
    std::shared_ptr<const LabelScene> scene;
    std::weak_ptr<const Volume> scan, labels;
    std::string styles;
    double smoothing_voxels = 0;
  };
  KeptLabelScene kept_scene_;
  int label_scenes_built_ = 0;
};

}  // namespace dasray::python
