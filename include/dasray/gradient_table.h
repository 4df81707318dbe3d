#pragma once
// The paper's "linear table" of gradients (§3.3): eq. 10 central differences at every voxel,
// computed once per volume in the preprocessing stage and looked up while marching.
//
// Two layouts (GradientFormat):
//  - exact: int16 x 3 per voxel with one float scale per volume (6 bytes/voxel, half of
//    float x 3). Quantisation error is <= scale/2 = max|grad| / 65534 per component.
//  - compact (the default): 3 bytes/voxel, an octahedral direction and a length
//    (gradient_code.h): worst direction error about 1 degree, length within 1/32; half the
//    memory, and one 32-bit gather per corner in the packet core instead of two.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>

#include "dasray/gradient_code.h"
#include "dasray/sampling.h"
#include "dasray/volume.h"

namespace dasray {

enum class GradientFormat { exact, compact };

class GradientTable {
 public:
  GradientTable() = default;
  // Builds the table (parallel over slices). Gradients are in index units (value per voxel),
  // clamped at the volume's faces as voxel_gradient() is. Throws memory if the table does not fit.
  explicit GradientTable(const Volume& volume, GradientFormat format = GradientFormat::compact);

  bool empty() const { return count_ == 0; }
  GradientFormat format() const { return format_; }
  Dims dims() const { return {nx_, ny_, nz_}; }  // the volume's it was built from
  // Bytes of storage: 6 a voxel (exact) or 3 (compact).
  std::size_t bytes() const { return format_ == GradientFormat::exact ? count_ * sizeof(std::int16_t) : count_; }
  // The factor from stored units to index units (value per voxel), applied after interpolation.
  float scale() const { return scale_; }
  // Bytes a table of `voxels` voxels takes in `format` (the memory guard's figure).
  static std::size_t bytes_for(std::size_t voxels, GradientFormat format) {
    return voxels * (format == GradientFormat::exact ? 6 : 3);
  }

  // The gradient stored at the voxel nearest to p_index (the paper's choice).
  Vec3f nearest(Vec3f p) const {
    const int i = static_cast<int>(detail::clampf(p.x, 0.0f, float(nx_ - 1)) + 0.5f);
    const int j = static_cast<int>(detail::clampf(p.y, 0.0f, float(ny_ - 1)) + 0.5f);
    const int k = static_cast<int>(detail::clampf(p.z, 0.0f, float(nz_ - 1)) + 0.5f);
    return at(i, j, k);
  }
  // Trilinear interpolation of the stored gradients. Central differences and trilinear
  // interpolation are both linear and shift-invariant, so this equals the central difference
  // of the trilinear field (what gradient_central() computes from six samples), faces
  // included, at a third of the memory reads. The scale is applied once, after the lerps.
  [[gnu::always_inline]] Vec3f trilinear(Vec3f p) const {
    int i0, si, j0, sj, k0, sk;
    float u, v, w;
    detail::split(p.x, nx_, &i0, &si, &u);
    detail::split(p.y, ny_, &j0, &sj, &v);
    detail::split(p.z, nz_, &k0, &sk, &w);
    if (format_ == GradientFormat::compact) return compact_trilinear(i0, si, j0, sj, k0, sk, u, v, w);
    const std::int16_t* c = &grad_[3 * (std::size_t(i0) + std::size_t(nx_) * (j0 + std::size_t(ny_) * k0))];
    const std::ptrdiff_t ox = 3 * si, oy = std::ptrdiff_t(3) * nx_ * sj, oz = std::ptrdiff_t(3) * nx_ * ny_ * sk;
    float out[3];
    for (int a = 0; a < 3; ++a) {
      const auto at = [c, a](std::ptrdiff_t offset) { return static_cast<float>(c[offset + a]); };
      const float c00 = at(0) + (at(ox) - at(0)) * u;
      const float c10 = at(oy) + (at(ox + oy) - at(oy)) * u;
      const float c01 = at(oz) + (at(ox + oz) - at(oz)) * u;
      const float c11 = at(oy + oz) + (at(ox + oy + oz) - at(oy + oz)) * u;
      const float c0 = c00 + (c10 - c00) * v, c1 = c01 + (c11 - c01) * v;
      out[a] = (c0 + (c1 - c0) * w) * scale_;
    }
    return {out[0], out[1], out[2]};
  }
  // The exact format's int16 triples, x fastest (the packet core gathers from them).
  const std::int16_t* raw() const { return grad_.get(); }
  // The compact format's 3-byte codes, x fastest, then 2 zero bytes: a 32-bit read of the last
  // code and the packet core's 8-byte read of the last two stay inside the allocation.
  const std::uint8_t* codes() const { return reinterpret_cast<const std::uint8_t*>(grad_.get()); }
  Vec3f at(int i, int j, int k) const {
    const std::size_t index = std::size_t(i) + std::size_t(nx_) * (j + std::size_t(ny_) * k);
    if (format_ == GradientFormat::compact) {
      const Vec3f g = gradient_code::decode(code(index));
      return {g.x * scale_, g.y * scale_, g.z * scale_};
    }
    const std::int16_t* g = &grad_[3 * index];
    return {g[0] * scale_, g[1] * scale_, g[2] * scale_};
  }

 private:
  // The code of a voxel: the low 3 bytes of a 32-bit read (little-endian), as the SIMD gather.
  std::uint32_t code(std::size_t index) const {
    std::uint32_t word;
    std::memcpy(&word, codes() + 3 * index, sizeof(word));
    return word & 0xffffffu;
  }
  // trilinear() on the compact codes: decode the 8 corners, the same lerps, then the scale.
  [[gnu::always_inline]] Vec3f compact_trilinear(int i0, int si, int j0, int sj, int k0, int sk, float u, float v,
                                                 float w) const {
    const std::size_t base = std::size_t(i0) + std::size_t(nx_) * (j0 + std::size_t(ny_) * k0);
    const std::size_t oy = std::size_t(nx_) * sj, oz = std::size_t(nx_) * ny_ * sk;
    const Vec3f g[8] = {gradient_code::decode(code(base)),           gradient_code::decode(code(base + si)),
                        gradient_code::decode(code(base + oy)),      gradient_code::decode(code(base + si + oy)),
                        gradient_code::decode(code(base + oz)),      gradient_code::decode(code(base + si + oz)),
                        gradient_code::decode(code(base + oy + oz)), gradient_code::decode(code(base + si + oy + oz))};
    const auto tri = [&](float Vec3f::*a) {
      const float c00 = g[0].*a + (g[1].*a - g[0].*a) * u;
      const float c10 = g[2].*a + (g[3].*a - g[2].*a) * u;
      const float c01 = g[4].*a + (g[5].*a - g[4].*a) * u;
      const float c11 = g[6].*a + (g[7].*a - g[6].*a) * u;
      const float c0 = c00 + (c10 - c00) * v, c1 = c01 + (c11 - c01) * v;
      return (c0 + (c1 - c0) * w) * scale_;
    };
    return {tri(&Vec3f::x), tri(&Vec3f::y), tri(&Vec3f::z)};
  }

  // Uninitialised and backed by transparent huge pages where the kernel allows: zero-filling
  // and faulting in 4 KiB pages cost ten times the eq. 10 arithmetic on a 256^3 volume.
  struct FreeDeleter {
    void operator()(std::int16_t* p) const;
  };
  std::unique_ptr<std::int16_t[], FreeDeleter> grad_;
  std::size_t count_ = 0;  // int16 components (exact) or code bytes (compact)
  GradientFormat format_ = GradientFormat::compact;
  float scale_ = 1.0f;
  int nx_ = 0, ny_ = 0, nz_ = 0;
};

}  // namespace dasray
