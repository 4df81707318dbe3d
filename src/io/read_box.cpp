// Positioned reads of one brick of an uncompressed volume file (dasray-mpi's per-rank load).
#include "dasray/io_box.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "io/byte_order.h"
#include "io/header_text.h"
#include "io/payload.h"

namespace dasray {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return e;
}

// The payload and grid when the voxels are one uncompressed run of bytes in one file.
std::optional<io::Described> describe_partial(const std::filesystem::path& path, const std::optional<RawLayout>& raw) {
  const std::string e = lower_extension(path);
  io::Described d;
  if (e == ".nrrd" || e == ".nhdr") {
    d = io::describe_nrrd(path);
  } else if (e == ".mhd" || e == ".mha") {
    d = io::describe_metaimage(path);
  } else if (e == ".gz" || e == ".nii" || e == ".hdr" || e == ".dcm" || e == ".dicom" || e == ".inv3" || e == ".json") {
    return std::nullopt;
  } else {
    std::error_code ec;
    const std::filesystem::path sidecar = path.string() + ".json";
    if (!raw && !std::filesystem::exists(sidecar, ec)) return std::nullopt;
    const RawLayout l = raw ? *raw : read_raw_sidecar(sidecar);
    d.payload.header = path;
    d.payload.files = {path};
    d.payload.byte_skip = static_cast<std::int64_t>(l.header_bytes);
    d.payload.endian = l.endian;
    d.grid = {l.dims, l.type, l.spacing_mm, l.origin_mm, l.direction};
  }
  const io::Payload& p = d.payload;
  if (p.encoding != io::Encoding::raw || p.files.size() != 1 || p.line_skip != 0) return std::nullopt;
  return d;
}

}  // namespace

std::optional<VolumeHeader> read_partial_header(const std::filesystem::path& path, const std::optional<RawLayout>& raw) {
  const std::optional<io::Described> d = describe_partial(path, raw);
  if (!d) return std::nullopt;
  const io::GridInfo& g = d->grid;
  return VolumeHeader{{g.dims, g.origin_mm, g.spacing_mm, g.direction}, g.type};
}

Volume read_volume_box(const std::filesystem::path& path, const std::optional<RawLayout>& raw, const VoxelBox& box,
                       std::uint64_t* bytes_read) {
  const std::optional<io::Described> d = describe_partial(path, raw);
  if (!d) io::fail(ErrorKind::unsupported, path, "cannot be read in part (compressed, multi-file or not raw voxels)");
  const io::GridInfo& g = d->grid;
  const std::int64_t n[3] = {g.dims.x, g.dims.y, g.dims.z};
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > n[a] || box.lo[a] >= box.hi[a])
      io::fail(ErrorKind::argument, path, "brick box leaves the " + std::to_string(g.dims.x) + "x" +
                                              std::to_string(g.dims.y) + "x" + std::to_string(g.dims.z) + " grid");
  const std::size_t element = scalar_size(g.type);
  const std::uint64_t total = std::uint64_t(g.dims.voxel_count()) * element;  // no memory guard: only the box is held
  const std::filesystem::path& file = d->payload.files[0];
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) io::fail(ErrorKind::io, file, std::string("cannot open the voxel data (") + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const off_t size = ::lseek(fd, 0, SEEK_END);
  const std::uint64_t offset = d->payload.byte_skip < 0 ? std::uint64_t(size) - total
                                                        : d->payload.first_file_offset + std::uint64_t(d->payload.byte_skip);
  if (size < 0 || std::uint64_t(size) < total || std::uint64_t(size) < offset + total)
    io::fail(ErrorKind::format, file, "holds " + std::to_string(size) + " bytes, expected " + std::to_string(offset + total) +
                                          " for the grid");
  const Vec3 lo{double(box.lo[0]), double(box.lo[1]), double(box.lo[2])};
  Volume out({box.extent(0), box.extent(1), box.extent(2)}, g.type, g.spacing_mm,
             g.origin_mm + g.direction * mul(lo, g.spacing_mm));
  out.set_direction(g.direction);
  const std::size_t row = std::size_t(box.extent(0)) * element;
  std::uint64_t count = 0;
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
      std::byte* dst = out.bytes().data() + out.index(0, j - box.lo[1], k - box.lo[2]) * element;
      const std::uint64_t at = offset + (std::uint64_t(box.lo[0]) + std::uint64_t(n[0]) * (std::uint64_t(j) + std::uint64_t(n[1]) * std::uint64_t(k))) * element;
      std::size_t done = 0;
      while (done < row) {
        const ssize_t got = ::pread(fd, dst + done, row - done, off_t(at + done));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) io::fail(ErrorKind::io, file, std::string("read failed (") + (got < 0 ? std::strerror(errno) : "end of file") + ")");
        done += std::size_t(got);
      }
      count += row;
    }
  io::to_host_order(out.bytes(), element, d->payload.endian);
  out.update_range();
  if (bytes_read) *bytes_read = count;
  return out;
}

}  // namespace dasray
