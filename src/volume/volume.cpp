#include "dasray/volume.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace dasray {

std::size_t scalar_size(ScalarType type) {
  return visit_scalar(type, [](auto tag) { return sizeof(tag); });
}

std::string_view scalar_name(ScalarType type) {
  switch (type) {
    case ScalarType::uint8: return "uint8";
    case ScalarType::uint16: return "uint16";
    case ScalarType::int16: return "int16";
    case ScalarType::float32: return "float32";
  }
  return "unknown";
}

ScalarType parse_scalar_type(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  // Spellings used by NRRD ("unsigned short"), MetaImage (MET_USHORT) and numpy ("u2").
  if (lower == "uint8" || lower == "uchar" || lower == "unsigned char" || lower == "uint8_t" ||
      lower == "met_uchar" || lower == "u1")
    return ScalarType::uint8;
  if (lower == "uint16" || lower == "ushort" || lower == "unsigned short" || lower == "uint16_t" ||
      lower == "unsigned short int" || lower == "met_ushort" || lower == "u2")
    return ScalarType::uint16;
  if (lower == "int16" || lower == "short" || lower == "signed short" || lower == "int16_t" ||
      lower == "short int" || lower == "signed short int" || lower == "met_short" || lower == "i2")
    return ScalarType::int16;
  if (lower == "float32" || lower == "float" || lower == "met_float" || lower == "f4") return ScalarType::float32;
  throw Error(ErrorKind::unsupported, "unknown scalar type '" + std::string(name) +
                                          "', expected uint8, uint16, int16 or float32");
}

std::size_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return std::numeric_limits<std::size_t>::max();
}

std::size_t checked_volume_bytes(Dims dims, ScalarType type) {
  auto describe = [&] {
    std::ostringstream out;
    out << dims.x << " x " << dims.y << " x " << dims.z << " " << scalar_name(type);
    return out.str();
  };
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0)
    throw Error(ErrorKind::argument, "volume dims " + describe() + ": every dimension must be positive");
  std::size_t bytes = scalar_size(type);
  for (std::int64_t d : {dims.x, dims.y, dims.z}) {
    if (__builtin_mul_overflow(bytes, static_cast<std::size_t>(d), &bytes))
      throw Error(ErrorKind::memory, "volume " + describe() + ": byte size overflows");
  }
  const std::size_t available = available_memory_bytes();
  if (bytes > available) {
    throw Error(ErrorKind::memory, "volume " + describe() + " needs " + std::to_string(bytes >> 20) +
                                       " MiB, only " + std::to_string(available >> 20) + " MiB available");
  }
  return bytes;
}

static void check_spacing(Vec3 spacing_mm) {
  for (int axis = 0; axis < 3; ++axis) {
    const double s = spacing_mm[axis];
    if (!std::isfinite(s) || s <= 0)
      throw Error(ErrorKind::argument, "spacing " + std::to_string(s) + " on axis " + "xyz"[axis] +
                                           ": expected a finite positive number");
  }
}

VoxelStorage::VoxelStorage(std::size_t bytes) : size_(bytes) {
  // Fresh mappings from 4 MiB up, with huge-page advice before the first touch, so the
  // reader's writes fault in 2 MiB at a time instead of 4 KiB (512 times fewer faults; they
  // were most of the time of "allocating" a 512^3 volume). The advice may fail harmlessly.
  constexpr std::size_t kMapAtLeast = std::size_t(4) << 20;
  if (bytes >= kMapAtLeast) {
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
      throw Error(ErrorKind::memory, "cannot map " + std::to_string(bytes >> 20) + " MiB for voxels");
    ::madvise(p, bytes, MADV_HUGEPAGE);
    data_ = static_cast<std::byte*>(p);
    mapped_ = true;
    return;
  }
  data_ = static_cast<std::byte*>(std::calloc(bytes > 0 ? bytes : 1, 1));
  if (!data_) throw Error(ErrorKind::memory, "cannot allocate " + std::to_string(bytes) + " bytes for voxels");
}

VoxelStorage& VoxelStorage::operator=(VoxelStorage&& other) noexcept {
  if (this != &other) {
    release();
    data_ = other.data_, size_ = other.size_, mapped_ = other.mapped_;
    other.data_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

void VoxelStorage::release() noexcept {
  if (!data_) return;
  if (mapped_) ::munmap(data_, size_);
  else std::free(data_);
  data_ = nullptr;
  size_ = 0;
}

Volume::Volume(Dims dims, ScalarType type, Vec3 spacing_mm, Vec3 origin_mm)
    : dims_(dims), type_(type), spacing_mm_(spacing_mm), origin_mm_(origin_mm) {
  check_spacing(spacing_mm);
  bytes_ = VoxelStorage(checked_volume_bytes(dims, type));
}

Volume Volume::wrap(Dims dims, ScalarType type, std::span<std::byte> voxels, std::shared_ptr<void> owner,
                    Vec3 spacing_mm, Vec3 origin_mm) {
  check_spacing(spacing_mm);
  if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0)
    throw Error(ErrorKind::argument, "wrapped volume: every dimension must be positive");
  std::size_t bytes = scalar_size(type);
  for (std::int64_t d : {dims.x, dims.y, dims.z})
    if (__builtin_mul_overflow(bytes, static_cast<std::size_t>(d), &bytes))
      throw Error(ErrorKind::argument, "wrapped volume: byte size overflows");
  if (bytes != voxels.size())
    throw Error(ErrorKind::argument, "wrapped volume: " + std::to_string(voxels.size()) + " bytes, expected " +
                                         std::to_string(bytes) + " for its dims and type");
  Volume volume;
  volume.dims_ = dims;
  volume.type_ = type;
  volume.spacing_mm_ = spacing_mm;
  volume.origin_mm_ = origin_mm;
  volume.external_ = voxels.data();
  volume.owner_ = std::move(owner);
  return volume;
}

Volume::Volume(const Volume& other)
    : dims_(other.dims_),
      type_(other.type_),
      spacing_mm_(other.spacing_mm_),
      origin_mm_(other.origin_mm_),
      direction_(other.direction_),
      value_min_(other.value_min_),
      value_max_(other.value_max_) {
  const std::span<const std::byte> source = other.bytes();
  bytes_ = VoxelStorage(source.size());
  if (!source.empty()) std::memcpy(bytes_.bytes().data(), source.data(), source.size());
}

Volume& Volume::operator=(const Volume& other) {
  if (this != &other) *this = Volume(other);
  return *this;
}

void Volume::set_spacing_mm(Vec3 spacing_mm) {
  check_spacing(spacing_mm);
  spacing_mm_ = spacing_mm;
}

double Volume::value_at(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const std::size_t n = index(i, j, k);
  return visit_scalar(type_, [&](auto tag) { return static_cast<double>(data<decltype(tag)>()[n]); });
}

void Volume::set_value(std::int64_t i, std::int64_t j, std::int64_t k, double value) {
  const std::size_t n = index(i, j, k);
  visit_scalar(type_, [&](auto tag) {
    using T = decltype(tag);
    data<T>()[n] = to_voxel<T>(value);
  });
}

void Volume::update_range() {
  visit_scalar(type_, [&](auto tag) {
    using T = decltype(tag);
    const T* voxels = data<T>();
    const std::size_t n = static_cast<std::size_t>(dims_.voxel_count());
    if (n == 0) return;
    if constexpr (std::is_floating_point_v<T>) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(voxels[i]))
          throw Error(ErrorKind::format, "voxel " + std::to_string(i) + " is NaN or infinite");
      }
    }
    const auto [lo, hi] = std::minmax_element(voxels, voxels + n);
    value_min_ = static_cast<double>(*lo);
    value_max_ = static_cast<double>(*hi);
  });
}

}  // namespace dasray
