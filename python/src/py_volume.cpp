#include "py_volume.h"

#include <cstring>
#include <utility>

#include "dasray/error.h"

namespace dasray::python {
namespace {

// The scalar type of a numpy dtype the library can read in place; false for anything else
// (other types, or a byte order that is not this machine's).
bool storage_type(const py::dtype& dtype, ScalarType* type) {
  const char order = dtype.byteorder();
  if (order == '>') return false;  // this build runs on little-endian machines only (x86-64, arm64)
  switch (dtype.kind()) {
    case 'u':
      if (dtype.itemsize() == 1) return *type = ScalarType::uint8, true;
      if (dtype.itemsize() == 2) return *type = ScalarType::uint16, true;
      return false;
    case 'i':
      if (dtype.itemsize() == 2) return *type = ScalarType::int16, true;
      return false;
    case 'f':
      if (dtype.itemsize() == 4) return *type = ScalarType::float32, true;
      return false;
    default: return false;
  }
}

// What an unsupported dtype is copied to: the same type in native order, int8 -> int16,
// bool -> uint8, any other real number -> float32 (exact for integers up to 2^24).
py::dtype copy_target(const py::dtype& dtype) {
  const char kind = dtype.kind();
  if (kind == 'b') return py::dtype("uint8");
  if (kind == 'i' && dtype.itemsize() == 1) return py::dtype("int16");
  if ((kind == 'u' && dtype.itemsize() <= 2) || (kind == 'i' && dtype.itemsize() == 2) ||
      (kind == 'f' && dtype.itemsize() == 4))
    return dtype.attr("newbyteorder")("=");
  if (kind == 'u' || kind == 'i' || kind == 'f') return py::dtype("float32");
  throw Error(ErrorKind::argument, "array dtype " + dtype.attr("name").cast<std::string>() +
                                       ": expected a real number type (uint8, int16, uint16 or float32 are used "
                                       "in place)");
}

// 64-bit fingerprint of the voxels: four independent multiply-xor lanes, memory-bound.
std::uint64_t fingerprint(std::span<const std::byte> bytes) {
  constexpr std::uint64_t k = 0x9E3779B97F4A7C15ull;
  std::uint64_t lane[4] = {1, 2, 3, 4};
  const std::size_t words = bytes.size() / 8;
  const std::byte* p = bytes.data();
  std::size_t w = 0;
  for (; w + 4 <= words; w += 4) {
    for (int l = 0; l < 4; ++l) {
      std::uint64_t v;
      std::memcpy(&v, p + 8 * (w + l), 8);
      lane[l] = (lane[l] ^ v) * k;
    }
  }
  std::uint64_t h = bytes.size();
  for (; w < words; ++w) {
    std::uint64_t v;
    std::memcpy(&v, p + 8 * w, 8);
    h = (h ^ v) * k;
  }
  for (std::size_t b = words * 8; b < bytes.size(); ++b) h = (h ^ std::uint64_t(p[b])) * k;
  for (std::uint64_t l : lane) h = (h ^ l) * k;
  return h ^ (h >> 29);
}

void update_range_of_array(Volume& volume) {
  try {
    volume.update_range();
  } catch (const Error& e) {
    throw Error(ErrorKind::argument, std::string("array: ") + e.what());
  }
}

// Releases the array from whatever thread drops the last reference to the voxels.
std::shared_ptr<void> keep_alive(const py::object& array) {
  PyObject* object = array.ptr();
  Py_INCREF(object);
  return std::shared_ptr<void>(nullptr, [object](void*) {
    py::gil_scoped_acquire gil;
    Py_DECREF(object);
  });
}

Vec3 swap_xz(Vec3 v) { return {v.z, v.y, v.x}; }
Mat3 swap_columns_xz(const Mat3& m) { return Mat3::from_columns(m.column(2), m.column(1), m.column(0)); }

}  // namespace

std::shared_ptr<PyVolume> PyVolume::from_array(py::array array, const std::string& axes, Vec3 spacing_mm,
                                               Vec3 origin_mm, const Mat3& direction) {
  if (axes != "zyx" && axes != "xyz")
    throw Error(ErrorKind::argument, "axes '" + axes + "': expected \"zyx\" (numpy [z, y, x], as SimpleITK and "
                                                       "pydicom stacks) or \"xyz\" (as nibabel)");
  if (array.ndim() != 3)
    throw Error(ErrorKind::argument, "array has " + std::to_string(array.ndim()) + " dimensions, expected 3");
  auto self = std::make_shared<PyVolume>();
  ScalarType type{};
  const bool c_order = (array.flags() & py::array::c_style) != 0;
  const bool f_order = (array.flags() & py::array::f_style) != 0;
  if (!storage_type(array.dtype(), &type) || (!c_order && !f_order)) {
    // The one copy: C order, a type the renderer reads.
    const py::dtype target = copy_target(array.dtype());
    array = py::module_::import("numpy").attr("ascontiguousarray")(array, py::arg("dtype") = target);
    storage_type(array.dtype(), &type);
    self->copied_ = true;
  }
  const bool c_now = (array.flags() & py::array::c_style) != 0;
  const bool f_now = (array.flags() & py::array::f_style) != 0;
  // x fastest in memory is the library's layout; the other order is stored as a volume whose
  // first axis is the user's z (same world geometry, axes relabelled).
  self->swapped_ = axes == "zyx" ? !c_now : !f_now;
  const auto n = [&](int axis) { return static_cast<std::int64_t>(array.shape(axis)); };
  const Dims user = axes == "zyx" ? Dims{n(2), n(1), n(0)} : Dims{n(0), n(1), n(2)};
  const Dims stored = self->swapped_ ? Dims{user.z, user.y, user.x} : user;
  auto* data = static_cast<std::byte*>(const_cast<void*>(array.data()));
  const std::size_t bytes = static_cast<std::size_t>(array.nbytes());
  self->owner_ = keep_alive(array);
  Volume volume = Volume::wrap(stored, type, {data, bytes}, self->owner_,
                               self->swapped_ ? swap_xz(spacing_mm) : spacing_mm, origin_mm);
  volume.set_direction(self->swapped_ ? swap_columns_xz(direction) : direction);
  update_range_of_array(volume);
  self->volume_ = std::make_shared<Volume>(std::move(volume));
  self->array_ = array;
  self->axes_ = axes;
  self->may_change_ = array.writeable();
  if (self->may_change_) self->fingerprint_ = fingerprint(self->volume_->bytes());
  return self;
}

std::shared_ptr<PyVolume> PyVolume::from_owned(Volume volume, MedicalInfo info) {
  auto self = std::make_shared<PyVolume>();
  self->volume_ = std::make_shared<Volume>(std::move(volume));
  self->info_ = std::move(info);
  const Volume& v = *self->volume_;
  const Dims d = v.dims();
  const std::size_t item = scalar_size(v.type());
  const char* format = "u1";
  switch (v.type()) {
    case ScalarType::uint8: format = "u1"; break;
    case ScalarType::uint16: format = "u2"; break;
    case ScalarType::int16: format = "i2"; break;
    case ScalarType::float32: format = "f4"; break;
  }
  // A read-only [z, y, x] view whose base keeps the library volume alive.
  auto* holder = new std::shared_ptr<const Volume>(self->volume_);
  py::capsule base(holder, [](void* p) { delete static_cast<std::shared_ptr<const Volume>*>(p); });
  py::array view(py::dtype(format), {d.z, d.y, d.x},
                 {static_cast<py::ssize_t>(item * d.x * d.y), static_cast<py::ssize_t>(item * d.x),
                  static_cast<py::ssize_t>(item)},
                 v.bytes().data(), base);
  view.attr("setflags")(py::arg("write") = false);
  self->array_ = view;
  return self;
}

Vec3 PyVolume::spacing_mm() const { return swapped_ ? swap_xz(volume_->spacing_mm()) : volume_->spacing_mm(); }
Mat3 PyVolume::direction() const { return swapped_ ? swap_columns_xz(volume_->direction()) : volume_->direction(); }
Dims PyVolume::dims() const {
  const Dims d = volume_->dims();
  return swapped_ ? Dims{d.z, d.y, d.x} : d;
}

double PyVolume::value_min() {
  std::lock_guard lock(mutex_);
  refresh_locked();
  return volume_->value_min();
}

double PyVolume::value_max() {
  std::lock_guard lock(mutex_);
  refresh_locked();
  return volume_->value_max();
}

CropBox PyVolume::to_storage(const CropBox& c) const {
  return swapped_ ? CropBox{c.z0, c.z1, c.y0, c.y1, c.x0, c.x1} : c;
}

void PyVolume::refresh_locked() {
  if (!may_change_) return;
  const std::uint64_t now = fingerprint(volume_->bytes());
  if (now == fingerprint_) return;
  // A fresh library volume over the same memory: a render still running keeps the old one.
  auto fresh = std::make_shared<Volume>(Volume::wrap(volume_->dims(), volume_->type(),
                                                     const_cast<Volume&>(*volume_).bytes(), owner_,
                                                     volume_->spacing_mm(), volume_->origin_mm()));
  fresh->set_direction(volume_->direction());
  update_range_of_array(*fresh);
  volume_ = std::move(fresh);
  fingerprint_ = now;
  prepared_.reset();
}

std::shared_ptr<const Volume> PyVolume::current() {
  std::lock_guard lock(mutex_);
  refresh_locked();
  return volume_;
}

PreparedVolume PyVolume::prepared() {
  std::lock_guard lock(mutex_);
  refresh_locked();
  if (!prepared_) prepared_.emplace(volume_);
  return *prepared_;
}

void PyVolume::modified() {
  std::lock_guard lock(mutex_);
  prepared_.reset();
  kept_scene_ = {};
  if (may_change_) {
    fingerprint_ = ~fingerprint(volume_->bytes());  // forces refresh_locked to re-read the range
    refresh_locked();
  }
}

std::shared_ptr<const LabelScene> PyVolume::label_scene(const std::shared_ptr<const Volume>& scan,
                                                         const LabelColors& colors, double smoothing_voxels) {
  std::lock_guard lock(mutex_);
  refresh_locked();
  const std::string styles = label_style_key(colors);
  KeptLabelScene& k = kept_scene_;
  const bool same = k.scene && k.scan.lock() == scan && k.labels.lock() == volume_ && k.styles == styles &&
                    k.smoothing_voxels == smoothing_voxels;
  if (!same) {
    // Built under the lock: a second render of the same labels waits for this one's scene.
    k = {std::make_shared<const LabelScene>(labels_on_grid(*volume_, *scan), colors,
                                            LabelSurfaceParams{smoothing_voxels}),
         scan, volume_, styles, smoothing_voxels};
    ++label_scenes_built_;
  }
  return k.scene;
}

bool PyVolume::has_label_scene() const {
  std::lock_guard lock(mutex_);
  return kept_scene_.scene != nullptr;
}

int PyVolume::label_scenes_built() const {
  std::lock_guard lock(mutex_);
  return label_scenes_built_;
}

bool PyVolume::has_cached(PreparedPart part) const {
  std::lock_guard lock(mutex_);
  return prepared_ && prepared_->times_built(part) > 0;
}

}  // namespace dasray::python
