#include "dasray/gradient_table.h"


#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "dasray/error.h"
#include "render/packet/gradient_encode.h"
#include "util/parallel.h"

namespace dasray {
namespace {

// Round half away from zero; |x| <= 32767 by the choice of scale. (std::lround is a libm
// call and dominated the table build.)
inline std::int16_t quantize(float x) { return static_cast<std::int16_t>(x + (x >= 0 ? 0.5f : -0.5f)); }

// The zero bytes after the compact codes (see where the table is built).
constexpr std::size_t kCodePadding = 2;

// 2 MiB-aligned storage the kernel may back with huge pages; nullptr if allocation fails.
std::int16_t* allocate_table(std::size_t count) {
  constexpr std::size_t kHugePage = std::size_t(2) << 20;
  const std::size_t bytes = (count * sizeof(std::int16_t) + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, bytes);
  if (p) ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure is harmless
  return static_cast<std::int16_t*>(p);
}

// A row of gradients (x, then y, then z components) to its 3-byte codes.
void write_codes(const std::vector<float>& g, int n, float inv, std::uint32_t* codes, std::uint8_t* out) {
  packet::encode_gradients(g.data(), g.data() + n, g.data() + 2 * std::size_t(n), n, inv, codes);
  for (int i = 0; i < n; ++i) {
    out[3 * i + 0] = std::uint8_t(codes[i]);
    out[3 * i + 1] = std::uint8_t(codes[i] >> 8);
    out[3 * i + 2] = std::uint8_t(codes[i] >> 16);
  }
}

}  // namespace

void GradientTable::FreeDeleter::operator()(std::int16_t* p) const { std::free(p); }

GradientTable::GradientTable(const Volume& volume, GradientFormat format)
    : format_(format), nx_(int(volume.dims().x)), ny_(int(volume.dims().y)), nz_(int(volume.dims().z)) {
  const std::size_t voxels = static_cast<std::size_t>(volume.dims().voxel_count());
  const std::size_t need = bytes_for(voxels, format);
  if (need > available_memory_bytes())
    throw Error(ErrorKind::memory, "gradient table needs " + std::to_string(need >> 20) + " MiB");
  const bool compact = format == GradientFormat::compact;
  visit_scalar(volume.type(), [&](auto tag) {
    using T = decltype(tag);
    const GridView<T> grid(volume);
    // The largest difference of neighbours bounds every component, so one pass over the data
    // range gives the quantisation scale: |grad| <= (max - min) per voxel.
    const double range = volume.value_max() - volume.value_min();
    scale_ = range > 0 ? static_cast<float>(range / (compact ? double(gradient_code::kLengthUnits) : 32767.0)) : 1.0f;
    const float inv = 1.0f / scale_;
    count_ = voxels * 3;
    // The compact codes are read 4 bytes at a time, and the packet core (nx >= 2) reads a
    // cell's two x-neighbours in 8 bytes, from the second-last voxel's code at most: 2 bytes
    // past the last code, so kCodePadding zero bytes after it.
    grad_.reset(allocate_table(compact ? (count_ + kCodePadding + 1) / 2 : count_));  // in int16s
    if (!grad_) throw Error(ErrorKind::memory, "gradient table: allocation of " + std::to_string(need >> 20) + " MiB failed");
    std::uint8_t* codes = reinterpret_cast<std::uint8_t*>(grad_.get());
    if (compact) std::memset(codes + count_, 0, kCodePadding);
    // One row at a time, with the neighbour rows and their spans fixed per row, so the inner
    // loop is branch-free over the interior and the compiler vectorises it. Same arithmetic
    // as voxel_gradient(): eq. 10's (hi - lo) / 2 with the indices clamped to the grid.
    parallel_for_each(0, nz_, [&](int k) {
      // The compact codes: a row's gradients first, then encoded in SIMD lanes.
      std::vector<float> row_g(compact ? std::size_t(3) * nx_ : 0);
      std::vector<std::uint32_t> row_codes(compact ? nx_ : 0);
      const int k0 = std::max(k - 1, 0), k1 = std::min(k + 1, nz_ - 1);
      const float inv_dz = 0.5f;
      for (int j = 0; j < ny_; ++j) {
        const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, ny_ - 1);
        const float inv_dy = 0.5f;
        const T* row = &grid.voxels[grid.stride_y * j + grid.stride_z * k];
        const T* ym = &grid.voxels[grid.stride_y * j0 + grid.stride_z * k];
        const T* yp = &grid.voxels[grid.stride_y * j1 + grid.stride_z * k];
        const T* zm = &grid.voxels[grid.stride_y * j + grid.stride_z * k0];
        const T* zp = &grid.voxels[grid.stride_y * j + grid.stride_z * k1];
        const std::size_t row_start = 3 * (std::size_t(nx_) * (j + std::size_t(ny_) * k));
        std::int16_t* out = &grad_[row_start];
        std::uint8_t* out_codes = codes + row_start;
        const auto store = [&](int i, float gx) {
          const float gy = (float(yp[i]) - float(ym[i])) * inv_dy, gz = (float(zp[i]) - float(zm[i])) * inv_dz;
          if (compact) {
            row_g[i] = gx, row_g[nx_ + i] = gy, row_g[2 * std::size_t(nx_) + i] = gz;
            return;
          }
          out[3 * i + 0] = quantize(gx * inv);
          out[3 * i + 1] = quantize(gy * inv);
          out[3 * i + 2] = quantize(gz * inv);
        };
        if (nx_ == 1) {
          store(0, 0.0f);
          if (compact) write_codes(row_g, nx_, inv, row_codes.data(), out_codes);
          continue;
        }
        store(0, (float(row[1]) - float(row[0])) * 0.5f);
        for (int i = 1; i < nx_ - 1; ++i) store(i, (float(row[i + 1]) - float(row[i - 1])) * 0.5f);
        store(nx_ - 1, (float(row[nx_ - 1]) - float(row[nx_ - 2])) * 0.5f);
        if (compact) write_codes(row_g, nx_, inv, row_codes.data(), out_codes);
      }
    });
  });
}

}  // namespace dasray
