#pragma once
// dasray.Volume on the C++ side: a library Volume plus what Python needs around it (the numpy
// array whose memory it uses, the axis order the user sees, the gradient table and macrocell
// grid kept between renders).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "dasray/gradient_table.h"
#include "dasray/io_medical.h"
#include "dasray/macrocell_grid.h"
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

  // What a render needs, refreshed under the lock: the volume (its value range re-read and the
  // caches dropped when the wrapped array's bytes changed since the last render) and the
  // gradient table / macrocell grid, built on first use and kept. Call with the GIL released.
  struct Prepared {
    std::shared_ptr<const Volume> volume;
    std::shared_ptr<const GradientTable> gradients;
    std::shared_ptr<const MacrocellGrid> cells;
  };
  // A cached gradient table of the other format is rebuilt in `format`.
  Prepared prepare(bool need_gradients, bool need_cells, GradientFormat format = GradientFormat::compact);
  // Forget the caches (the user says the voxels changed).
  void modified();
  bool has_cached_gradients() const { return gradients_ != nullptr; }
  bool has_cached_cells() const { return cells_ != nullptr; }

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
  std::mutex mutex_;
  std::uint64_t fingerprint_ = 0;
  std::shared_ptr<const GradientTable> gradients_;
  std::shared_ptr<const MacrocellGrid> cells_;
};

}  // namespace dasray::python
