// DICOM: the guarded child's reply (series and decoded-file metadata) as bytes, and back. Both
// ends are this build of the library, so fields go in their native layout; the reader still
// checks every size, since a dying child may cut its reply short.
#include <cstring>
#include <type_traits>

#include "io_medical/dicom_internal.h"

namespace dasray::dicom_detail {

namespace {

class WireOut {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes_ += s;
  }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class WireIn {
 public:
  explicit WireIn(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof value), sizeof value);
    return value;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    return std::string(take(n), n);
  }
  // A count of items of at least `min_bytes` each: bounded by the bytes left.
  std::size_t get_count(std::size_t min_bytes) {
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / min_bytes) fail();
    return n;
  }

 private:
  const char* take(std::uint64_t n) {
    if (n > bytes_.size() - at_) fail();
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  [[noreturn]] static void fail() {
    throw Error(ErrorKind::format, "DICOM reader process: malformed reply (internal error)");
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

void put_series(WireOut& out, const Series& s) {
  out.put(s.uid);
  out.put(s.frame_count);
  out.put(static_cast<std::uint64_t>(s.files.size()));
  for (const ScannedFile& f : s.files) {
    for (const std::string* text : {&f.path, &f.series_uid, &f.description, &f.modality}) out.put(*text);
    out.put(f.rows), out.put(f.columns), out.put(f.frames);
  }
}

Series get_series(WireIn& in) {
  Series s;
  s.uid = in.get_string();
  s.frame_count = in.get<std::int64_t>();
  s.files.resize(in.get_count(4 * 8 + 3 * 8));
  for (ScannedFile& f : s.files) {
    for (std::string* text : {&f.path, &f.series_uid, &f.description, &f.modality}) *text = in.get_string();
    f.rows = in.get<std::int64_t>(), f.columns = in.get<std::int64_t>(), f.frames = in.get<std::int64_t>();
  }
  return s;
}

}  // namespace

std::string encode_series(const std::vector<Series>& series) {
  WireOut out;
  out.put(static_cast<std::uint64_t>(series.size()));
  for (const Series& s : series) put_series(out, s);
  return out.take();
}

std::vector<Series> decode_series(const std::string& bytes) {
  WireIn in(bytes);
  std::vector<Series> series(in.get_count(3 * 8));
  for (Series& s : series) s = get_series(in);
  return series;
}

std::string encode_files(const Series& series, const std::vector<FileImage>& files) {
  WireOut out;
  put_series(out, series);
  out.put(static_cast<std::uint64_t>(files.size()));
  for (const FileImage& f : files) {
    out.put(f.path);
    out.put(f.columns), out.put(f.rows), out.put(f.frames);
    out.put(f.scalar), out.put(f.bits_stored), out.put(f.is_signed), out.put(f.samples), out.put(f.monochrome1);
    out.put(f.row_dir), out.put(f.col_dir), out.put(f.origin), out.put(f.has_position);
    out.put(static_cast<std::uint64_t>(f.frame_positions.size()));
    for (const Vec3& p : f.frame_positions) out.put(p);
    out.put(f.spacing_x), out.put(f.spacing_y), out.put(f.spacing_z), out.put(f.slope), out.put(f.intercept);
    out.put(f.window.has_value());
    out.put(f.window.value_or(WindowLevel{}));
    out.put(f.pixel_offset), out.put(f.pixel_bytes);
  }
  return out.take();
}

std::vector<FileImage> decode_files(const std::string& bytes, Series& series, const char* pixels,
                                    std::size_t pixel_bytes) {
  WireIn in(bytes);
  series = get_series(in);
  std::vector<FileImage> files(in.get_count(100));
  for (FileImage& f : files) {
    f.path = in.get_string();
    f.columns = in.get<std::int64_t>(), f.rows = in.get<std::int64_t>(), f.frames = in.get<std::int64_t>();
    f.scalar = in.get<gdcm::PixelFormat::ScalarType>();
    f.bits_stored = in.get<unsigned>(), f.is_signed = in.get<bool>(), f.samples = in.get<unsigned>();
    f.monochrome1 = in.get<bool>();
    f.row_dir = in.get<Vec3>(), f.col_dir = in.get<Vec3>(), f.origin = in.get<Vec3>();
    f.has_position = in.get<bool>();
    f.frame_positions.resize(in.get_count(sizeof(Vec3)));
    for (Vec3& p : f.frame_positions) p = in.get<Vec3>();
    f.spacing_x = in.get<double>(), f.spacing_y = in.get<double>(), f.spacing_z = in.get<double>();
    f.slope = in.get<double>(), f.intercept = in.get<double>();
    const bool has_window = in.get<bool>();
    const auto window = in.get<WindowLevel>();
    if (has_window) f.window = window;
    f.pixel_offset = in.get<std::size_t>(), f.pixel_bytes = in.get<std::size_t>();
    std::size_t expected = bytes_per_sample(f.scalar);
    for (std::int64_t n : {f.columns, f.rows, f.frames})
      if (n < 0 || __builtin_mul_overflow(expected, static_cast<std::size_t>(n), &expected)) expected = 0;
    if (f.pixel_offset > pixel_bytes || f.pixel_bytes > pixel_bytes - f.pixel_offset || f.pixel_bytes != expected ||
        expected == 0)
      throw Error(ErrorKind::format, f.path + ": DICOM reader process: pixels outside the shared buffer (internal error)");
    f.pixels = pixels + f.pixel_offset;
  }
  return files;
}

}  // namespace dasray::dicom_detail
