#pragma once
// The volume model: a dense 3D grid of scalars with anisotropic spacing and an origin.
#include <cstddef>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "dasray/error.h"
#include "dasray/vec.h"

namespace dasray {

enum class ScalarType { uint8, uint16, int16, float32 };

std::size_t scalar_size(ScalarType type);
std::string_view scalar_name(ScalarType type);  // "uint8", "uint16", "int16", "float32"
// Parses the names above plus common aliases ("uchar", "short", "float", ...); throws argument.
ScalarType parse_scalar_type(std::string_view name);

struct Dims {
  std::int64_t x = 0, y = 0, z = 0;
  std::int64_t voxel_count() const { return x * y * z; }
  bool operator==(const Dims&) const = default;
};

// Byte size of a dims x type grid. Throws memory/argument when a dim is not positive, the
// product overflows, or the result exceeds the memory this machine has available.
std::size_t checked_volume_bytes(Dims dims, ScalarType type);

// Bytes of memory currently available to allocate (MemAvailable), or SIZE_MAX if unknown.
std::size_t available_memory_bytes();

// Calls fn(T{}) with T the C++ type of `type`; the switch happens once, the caller templates.
template <class Fn>
decltype(auto) visit_scalar(ScalarType type, Fn&& fn) {
  switch (type) {
    case ScalarType::uint8: return fn(std::uint8_t{});
    case ScalarType::uint16: return fn(std::uint16_t{});
    case ScalarType::int16: return fn(std::int16_t{});
    case ScalarType::float32: return fn(float{});
  }
  throw Error(ErrorKind::unsupported, "unknown scalar type");
}

// `value` as a voxel of type T: rounded to nearest and clamped to T's range for integer types.
template <class T>
T to_voxel(double value) {
  if constexpr (std::is_integral_v<T>) {
    const double lo = std::numeric_limits<T>::min(), hi = std::numeric_limits<T>::max();
    return static_cast<T>(std::lround(value < lo ? lo : (value > hi ? hi : value)));
  } else {
    return static_cast<T>(value);
  }
}

template <class T> constexpr ScalarType scalar_type_of();
template <> constexpr ScalarType scalar_type_of<std::uint8_t>() { return ScalarType::uint8; }
template <> constexpr ScalarType scalar_type_of<std::uint16_t>() { return ScalarType::uint16; }
template <> constexpr ScalarType scalar_type_of<std::int16_t>() { return ScalarType::int16; }
template <> constexpr ScalarType scalar_type_of<float>() { return ScalarType::float32; }

// Zeroed bytes that cost nothing to zero: large buffers are fresh anonymous mappings (the
// kernel's zero pages, faulted in by their first write, under huge-page advice), small ones
// calloc. std::vector<std::byte> wrote every zero before the reader overwrote it (about
// 100 ms of a 256^3 volume's first frame). Move-only; Volume copies explicitly.
class VoxelStorage {
 public:
  VoxelStorage() = default;
  explicit VoxelStorage(std::size_t bytes);  // zeroed; throws memory when allocation fails
  VoxelStorage(VoxelStorage&& other) noexcept : data_(other.data_), size_(other.size_), mapped_(other.mapped_) {
    other.data_ = nullptr;
    other.size_ = 0;
  }
  VoxelStorage& operator=(VoxelStorage&& other) noexcept;
  VoxelStorage(const VoxelStorage&) = delete;
  VoxelStorage& operator=(const VoxelStorage&) = delete;
  ~VoxelStorage() { release(); }
  std::span<std::byte> bytes() const { return {data_, size_}; }

 private:
  void release() noexcept;
  std::byte* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;  // mmap'ed (munmap) rather than calloc'ed (free)
};

// Voxel (i, j, k) sits at world (patient LPS) position
//   origin_mm + direction * ((i, j, k) * spacing_mm),
// with `direction` orthonormal (identity unless a reader found direction cosines); x runs fastest.
// The volume owns its voxels in native type, or views memory owned elsewhere (wrap(), for the
// Python bindings' numpy arrays); value_min/value_max are kept up to date by update_range()
// (readers call it once after loading).
class Volume {
 public:
  Volume() = default;
  // Allocates zeroed voxels (without writing the zeros: VoxelStorage) after the memory guard (checked_volume_bytes) accepts the size.
  // Throws argument on non-positive, NaN or infinite spacing.
  Volume(Dims dims, ScalarType type, Vec3 spacing_mm = {1, 1, 1}, Vec3 origin_mm = {0, 0, 0});
  // A volume over `voxels` (dims x type, x fastest) without copying them; `owner` keeps that
  // memory alive for as long as this volume. Throws argument when the sizes disagree.
  static Volume wrap(Dims dims, ScalarType type, std::span<std::byte> voxels, std::shared_ptr<void> owner,
                     Vec3 spacing_mm = {1, 1, 1}, Vec3 origin_mm = {0, 0, 0});
  // A copy always owns its voxels (render's enhance step edits its copy), even of a wrapped one.
  Volume(const Volume& other);
  Volume& operator=(const Volume& other);
  Volume(Volume&&) noexcept = default;
  Volume& operator=(Volume&&) noexcept = default;
  bool wraps_external_memory() const { return external_ != nullptr; }

  Dims dims() const { return dims_; }
  ScalarType type() const { return type_; }
  Vec3 spacing_mm() const { return spacing_mm_; }
  Vec3 origin_mm() const { return origin_mm_; }
  void set_spacing_mm(Vec3 spacing_mm);
  void set_origin_mm(Vec3 origin_mm) { origin_mm_ = origin_mm; }
  const Mat3& direction() const { return direction_; }
  void set_direction(const Mat3& direction) { direction_ = direction; }

  std::span<std::byte> bytes() { return external_ ? external_bytes() : bytes_.bytes(); }
  std::span<const std::byte> bytes() const { return external_ ? external_bytes() : bytes_.bytes(); }
  template <class T> T* data() { return reinterpret_cast<T*>(bytes().data()); }
  template <class T> const T* data() const { return reinterpret_cast<const T*>(bytes().data()); }

  std::size_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::size_t>(i + dims_.x * (j + dims_.y * k));
  }
  // Value at voxel (i, j, k) as double, whatever the stored type (slow path; not for loops).
  double value_at(std::int64_t i, std::int64_t j, std::int64_t k) const;
  void set_value(std::int64_t i, std::int64_t j, std::int64_t k, double value);

  double value_min() const { return value_min_; }
  double value_max() const { return value_max_; }
  // Recomputes the value range; throws format if a float voxel is NaN or infinite.
  void update_range();

 private:
  Dims dims_{};
  ScalarType type_ = ScalarType::uint8;
  Vec3 spacing_mm_{1, 1, 1};
  Vec3 origin_mm_{0, 0, 0};
  Mat3 direction_{};
  std::span<std::byte> external_bytes() const {
    return {external_, static_cast<std::size_t>(dims_.voxel_count()) * scalar_size(type_)};
  }
  VoxelStorage bytes_;
  std::byte* external_ = nullptr;  // wrap(): voxels owned by owner_, not by bytes_
  std::shared_ptr<void> owner_;
  double value_min_ = 0, value_max_ = 0;
};

// Smallest of the three spacings: the length of "one voxel" along a ray, in mm.
inline double voxel_length_mm(const Volume& volume) {
  const Vec3 s = volume.spacing_mm();
  return s.x < s.y ? (s.x < s.z ? s.x : s.z) : (s.y < s.z ? s.y : s.z);
}

}  // namespace dasray
