#pragma once
// The paper's "linear table" of gradients (§3.3): eq. 10 central differences at every voxel,
// computed once per volume in the preprocessing stage and looked up while marching.
//
// Layout: int16 x 3 per voxel with one float scale per volume (6 bytes/voxel, half of
// float x 3). Quantisation error is <= scale/2 = max|grad| / 65534 per component, far below
// what the step prediction of eq. 8 or Blinn–Phong shading can notice.
#include <cstdint>
#include <memory>

#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

class GradientTable {
 public:
  GradientTable() = default;
  // Builds the table (parallel over slices). Gradients are in index units (value per voxel),
  // one-sided at the volume's faces. Throws memory if the table does not fit.
  explicit GradientTable(const Volume& volume);

  bool empty() const { return count_ == 0; }
  std::size_t bytes() const { return count_ * sizeof(std::int16_t); }
  float scale() const { return scale_; }

  // The gradient stored at the voxel nearest to p_index (the paper's choice).
  Vec3f nearest(Vec3f p) const {
    const int i = static_cast<int>(detail::clampf(p.x, 0.0f, float(nx_ - 1)) + 0.5f);
    const int j = static_cast<int>(detail::clampf(p.y, 0.0f, float(ny_ - 1)) + 0.5f);
    const int k = static_cast<int>(detail::clampf(p.z, 0.0f, float(nz_ - 1)) + 0.5f);
    return at(i, j, k);
  }
  // Trilinear interpolation of the stored gradients (our quality option).
  Vec3f trilinear(Vec3f p) const;
  Vec3f at(int i, int j, int k) const {
    const std::int16_t* g = &grad_[3 * (std::size_t(i) + std::size_t(nx_) * (j + std::size_t(ny_) * k))];
    return {g[0] * scale_, g[1] * scale_, g[2] * scale_};
  }

 private:
  // Uninitialised and backed by transparent huge pages where the kernel allows: zero-filling
  // and faulting in 4 KiB pages cost ten times the eq. 10 arithmetic on a 256^3 volume.
  struct FreeDeleter {
    void operator()(std::int16_t* p) const;
  };
  std::unique_ptr<std::int16_t[], FreeDeleter> grad_;
  std::size_t count_ = 0;
  float scale_ = 1.0f;
  int nx_ = 0, ny_ = 0, nz_ = 0;
};

}  // namespace dasray
