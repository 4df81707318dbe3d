// write_raw (+ JSON sidecar) and write_nrrd; both go through write_file_atomically.
#include <array>
#include <charconv>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "dasray/atomic_file.h"
#include "dasray/io.h"
#include "io/byte_order.h"
#include "io/zlib_deflate.h"

namespace dasray {

namespace {

void check_writable(const std::filesystem::path& path, const Volume& volume) {
  if (volume.bytes().empty()) throw Error(ErrorKind::argument, path.string() + ": cannot write an empty volume");
}

// Hands the voxels to `sink` in little-endian order; big-endian hosts swap a chunk at a time.
void for_each_little_endian_chunk(const Volume& volume, const std::function<void(std::span<const std::byte>)>& sink) {
  const std::span<const std::byte> bytes = volume.bytes();
  const std::size_t element = scalar_size(volume.type());
  if (io::host_endian() == Endian::little || element == 1) {
    sink(bytes);
    return;
  }
  constexpr std::size_t kChunk = 1 << 20;  // a multiple of every element size
  std::vector<std::byte> chunk;
  for (std::size_t offset = 0; offset < bytes.size(); offset += kChunk) {
    const auto part = bytes.subspan(offset, std::min(kChunk, bytes.size() - offset));
    chunk.assign(part.begin(), part.end());
    io::swap_bytes_in_place(chunk, element);
    sink(chunk);
  }
}

// Shortest text that reads back as the same double.
std::string exact(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string nrrd_vector(Vec3 v) { return "(" + exact(v.x) + "," + exact(v.y) + "," + exact(v.z) + ")"; }

std::string nrrd_type(ScalarType type) { return type == ScalarType::float32 ? "float" : std::string(scalar_name(type)); }

}  // namespace

void write_raw(const std::filesystem::path& path, const Volume& volume) {
  check_writable(path, volume);
  write_file_atomically(path, [&](std::ostream& out) {
    for_each_little_endian_chunk(volume, [&](std::span<const std::byte> chunk) {
      out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(chunk.size()));
    });
  });
  const Dims d = volume.dims();
  const Vec3 s = volume.spacing_mm(), o = volume.origin_mm();
  const auto axis = [&](int j) {
    const Vec3 c = volume.direction().column(j);
    return std::vector<double>{c.x, c.y, c.z};
  };
  // Direction cosines have no place in RawLayout; raw output is for axis-aligned data.
  const nlohmann::json sidecar = {{"dims", {d.x, d.y, d.z}},     {"type", std::string(scalar_name(volume.type()))},
                                  {"spacing", {s.x, s.y, s.z}},  {"origin", {o.x, o.y, o.z}},
                                  {"direction", {axis(0), axis(1), axis(2)}},
                                  {"endian", "little"},          {"header_bytes", 0}};
  std::filesystem::path sidecar_path = path;
  sidecar_path += ".json";
  // Voxels without their sidecar are unreadable: a sidecar that cannot be written takes them along.
  try {
    write_file_atomically(sidecar_path, [&](std::ostream& out) { out << sidecar.dump(2) << '\n'; });
  } catch (const Error&) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw;
  }
}

void write_nrrd(const std::filesystem::path& path, const Volume& volume, bool gzip) {
  check_writable(path, volume);
  const Dims d = volume.dims();
  const Vec3 s = volume.spacing_mm();
  const Mat3& direction = volume.direction();
  // "space directions" carries spacing and orientation together (columns scaled by spacing);
  // NRRD forbids also writing "spacings".
  std::string header = "NRRD0004\n# Written by dasray\ntype: " + nrrd_type(volume.type()) +
                       "\ndimension: 3\nspace: left-posterior-superior\nsizes: " + std::to_string(d.x) + " " +
                       std::to_string(d.y) + " " + std::to_string(d.z) + "\nspace directions: " +
                       nrrd_vector(direction.column(0) * s.x) + " " + nrrd_vector(direction.column(1) * s.y) + " " +
                       nrrd_vector(direction.column(2) * s.z) + "\nkinds: domain domain domain\nendian: little\n" +
                       "encoding: " + (gzip ? "gzip" : "raw") + "\nspace origin: " + nrrd_vector(volume.origin_mm()) +
                       "\n\n";
  write_file_atomically(path, [&](std::ostream& out) {
    out << header;
    if (!gzip) {
      for_each_little_endian_chunk(volume, [&](std::span<const std::byte> chunk) {
        out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(chunk.size()));
      });
      return;
    }
    io::Deflater deflater(out, /*gzip=*/true);
    for_each_little_endian_chunk(volume, [&](std::span<const std::byte> chunk) { deflater.write(chunk); });
    deflater.finish();
  });
}

}  // namespace dasray
