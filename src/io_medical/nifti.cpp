// NIfTI-1 and NIfTI-2 through niftilib (nifti2_io reads both): header checks, voxel loading,
// scl_slope/scl_inter, and the sform/qform affine turned from RAS into LPS.
extern "C" {
#include <nifti2_io.h>
#include <zlib.h>
}

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>
#include <unistd.h>
#include <utility>

#include "dasray/io_medical.h"
#include "io_medical/scalar_fit.h"

namespace dasray {

namespace fs = std::filesystem;

namespace {

struct NiftiFree {
  void operator()(nifti_image* nim) const { nifti_image_free(nim); }
};
using NiftiPtr = std::unique_ptr<nifti_image, NiftiFree>;

const char* datatype_name(int datatype) {
  const char* name = nifti_datatype_string(datatype);
  return name ? name : "?";
}

std::optional<ScalarType> native_type(int datatype) {
  switch (datatype) {
    case DT_UINT8:
      return ScalarType::uint8;
    case DT_INT16:
      return ScalarType::int16;
    case DT_UINT16:
      return ScalarType::uint16;
    case DT_FLOAT32:
      return ScalarType::float32;
    default:
      return std::nullopt;
  }
}

template <class Fn>
void visit_datatype(int datatype, const std::string& where, Fn&& fn) {
  switch (datatype) {
    case DT_UINT8:
      return fn(std::uint8_t{});
    case DT_INT8:
      return fn(std::int8_t{});
    case DT_INT16:
      return fn(std::int16_t{});
    case DT_UINT16:
      return fn(std::uint16_t{});
    case DT_INT32:
      return fn(std::int32_t{});
    case DT_UINT32:
      return fn(std::uint32_t{});
    case DT_FLOAT32:
      return fn(float{});
    case DT_FLOAT64:
      return fn(double{});
    default:
      throw Error(ErrorKind::unsupported,
                  where + ": datatype " + std::to_string(datatype) + " (" + datatype_name(datatype) +
                      "); expected uint8, int8, int16, uint16, int32, uint32, float32 or float64");
  }
}

// Header fields that must hold before niftilib allocates or reads voxels.
void check_header(const nifti_image& nim, const std::string& where) {
  for (int axis = 1; axis <= 7; ++axis) {
    if (axis <= nim.dim[0] && nim.dim[axis] < 1)
      throw Error(ErrorKind::format, where + ": dim[" + std::to_string(axis) + "] is " + std::to_string(nim.dim[axis]) +
                                         ", expected a positive size");
  }
  if (nim.dim[0] < 1 || nim.dim[0] > 7)
    throw Error(ErrorKind::format, where + ": dim[0] is " + std::to_string(nim.dim[0]) + ", expected 1..7");
  visit_datatype(nim.datatype, where, [](auto) {});
  // The whole file is loaded, so its size must pass the memory guard (checks overflow too).
  std::int64_t rest = 1;
  for (std::int64_t n : {nim.nt, nim.nu, nim.nv, nim.nw}) {
    if (n > 1 && __builtin_mul_overflow(rest, n, &rest)) throw Error(ErrorKind::memory, where + ": dims overflow");
  }
  std::int64_t slices = 0;  // nz times the extra dims; overflowed under fuzz_nifti
  if (__builtin_mul_overflow(static_cast<std::int64_t>(nim.nz), rest, &slices))
    throw Error(ErrorKind::memory, where + ": dims overflow");
  const ScalarType wide =
      nim.nbyper >= 4 ? ScalarType::float32 : (nim.nbyper == 2 ? ScalarType::int16 : ScalarType::uint8);
  checked_volume_bytes({nim.nx, nim.ny, slices}, wide);
}

// Uncompressed data: the file must hold every voxel the dims promise.
// Bytes a gzip file decompresses to, counting at most `limit` (zlib's gzread handles
// multi-member files and stops at corruption).
std::int64_t gzip_length_up_to(const char* path, std::int64_t limit) {
  gzFile gz = gzopen(path, "rb");
  if (!gz) return -1;
  std::vector<char> buffer(1 << 16);
  std::int64_t total = 0;
  while (total < limit) {
    const int n = gzread(gz, buffer.data(), static_cast<unsigned>(buffer.size()));
    if (n <= 0) break;
    total += n;
  }
  gzclose(gz);
  return total;
}

void check_data_size(const nifti_image& nim, const std::string& where) {
  if (!nim.iname) return;
  if (nifti_is_gzfile(nim.iname)) {
    // niftilib callocs the header's full size before it learns the stream is short (a
    // truncated or forged .nii.gz asked for gigabytes under fuzz_nifti_gz). For big claims,
    // count the stream first: one extra decompression pass, only where the allocation hurts.
    constexpr std::int64_t kCountAbove = std::int64_t(64) << 20;
    const std::int64_t needed = nim.iname_offset + nim.nvox * nim.nbyper;
    if (needed > kCountAbove && gzip_length_up_to(nim.iname, needed) < needed)
      throw Error(ErrorKind::format, where + ": header needs " + std::to_string(needed) +
                                         " bytes, the gzip stream holds fewer (truncated or corrupt)");
    return;
  }
  const std::int64_t size = nifti_get_filesize(nim.iname);
  const std::int64_t needed = nim.nvox * nim.nbyper;
  if (size < 0 || nim.iname_offset < 0 || size - nim.iname_offset < needed)
    throw Error(ErrorKind::format, where + ": dims " + std::to_string(nim.nx) + " x " + std::to_string(nim.ny) + " x " +
                                       std::to_string(nim.nz) + " (" + std::to_string(nim.nvox) + " voxels of " +
                                       datatype_name(nim.datatype) + ") need " + std::to_string(needed) +
                                       " bytes from offset " + std::to_string(nim.iname_offset) + ", '" +
                                       fs::path(nim.iname).filename().string() + "' has " + std::to_string(size));
}

struct Placement {
  Vec3 spacing_mm, origin_mm;
  Mat3 direction;
};

// sform if set, else qform, else pixdim; RAS columns turned into LPS.
Placement placement(const nifti_image& nim, const std::string& where, std::vector<std::string>& warnings) {
  nifti_dmat44 m{};
  std::string source;
  if (nim.sform_code > 0) {
    m = nim.sto_xyz;
    source = "sform";
  } else if (nim.qform_code > 0) {
    m = nim.qto_xyz;
    source = "qform";
  } else {
    const double d[3] = {nim.dx, nim.dy, nim.dz};
    for (int i = 0; i < 3; ++i) m.m[i][i] = std::isfinite(d[i]) && d[i] != 0 ? std::abs(d[i]) : 1.0;
    m.m[3][3] = 1;
    source = "pixdim";
    warnings.push_back(where + ": no sform or qform; assuming RAS axes, origin 0");
  }
  Vec3 columns[3];
  double spacing[3];
  const auto split = [&] {
    for (int i = 0; i < 3; ++i) {
      columns[i] = {m.m[0][i], m.m[1][i], m.m[2][i]};
      spacing[i] = length(columns[i]);
      if (!std::isfinite(spacing[i]) || spacing[i] <= 0)
        throw Error(ErrorKind::format, where + ": " + source + " column " + std::to_string(i) +
                                           " has zero or non-finite length (no spacing for axis " + "ijk"[i] + ")");
      columns[i] = columns[i] / spacing[i];
    }
  };
  split();
  const double shear = std::max({std::abs(dot(columns[0], columns[1])), std::abs(dot(columns[0], columns[2])),
                                 std::abs(dot(columns[1], columns[2]))});
  if (shear > 1e-4) {
    // Our grid needs orthonormal axes: niftilib's polar decomposition gives the nearest rotation.
    double qb, qc, qd, qx, qy, qz, dx, dy, dz, qfac;
    nifti_dmat44_to_quatern(m, &qb, &qc, &qd, &qx, &qy, &qz, &dx, &dy, &dz, &qfac);
    m = nifti_quatern_to_dmat44(qb, qc, qd, qx, qy, qz, dx, dy, dz, qfac);
    warnings.push_back(where + ": " + source + " has shear (axis cosine " + std::to_string(shear) +
                       "); using its nearest rotation");
    split();
  }
  const auto lps = [](Vec3 ras) { return Vec3{-ras.x, -ras.y, ras.z}; };
  return {{spacing[0], spacing[1], spacing[2]},
          lps({m.m[0][3], m.m[1][3], m.m[2][3]}),
          Mat3::from_columns(lps(columns[0]), lps(columns[1]), lps(columns[2]))};
}

NiftiPtr load(const fs::path& path, const std::string& where) {
  static std::once_flag once;
  std::call_once(once, [] { nifti_set_debug_level(0); });
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorKind::io, where + ": no such file");
  NiftiPtr nim(nifti_image_read(path.c_str(), 0));
  if (!nim) throw Error(ErrorKind::format, where + ": not a readable NIfTI-1/2 header (bad magic, size or truncated)");
  check_header(*nim, where);
  check_data_size(*nim, where);
  if (nifti_image_load(nim.get()) < 0 || !nim->data)
    throw Error(ErrorKind::format,
                where + ": voxel data is truncated or unreadable (" + std::to_string(nim->nvox * nim->nbyper) +
                    " bytes expected" +
                    (nifti_is_gzfile(nim->iname) ? "; gzip stream ended early or is corrupt)" : ")"));
  return nim;
}

}  // namespace

Volume read_nifti(const fs::path& path, MedicalInfo* info) {
  const std::string where = path.string();
  NiftiPtr nim = load(path, where);
  std::vector<std::string> warnings;
  if (nim->nifti_type == NIFTI_FTYPE_ANALYZE)
    warnings.push_back(where + ": Analyze 7.5 header; orientation may be wrong");

  const Dims dims{nim->nx, nim->ny, nim->nz};
  const std::size_t count = static_cast<std::size_t>(dims.voxel_count());
  if (static_cast<std::int64_t>(count) < nim->nvox)
    warnings.push_back(where + ": " + std::to_string(nim->nvox / dims.voxel_count()) +
                       " volumes (dims beyond 3); reading the first");

  medical::Rescale rescale;
  if (std::isfinite(nim->scl_slope) && nim->scl_slope != 0) {
    rescale.slope = nim->scl_slope;
    rescale.intercept = std::isfinite(nim->scl_inter) ? nim->scl_inter : 0;
  }
  const Placement place = placement(*nim, where, warnings);
  Volume volume;
  visit_datatype(nim->datatype, where, [&](auto tag) {
    using T = decltype(tag);
    const T* src = static_cast<const T*>(nim->data);
    medical::ValueStats stats;
    medical::accumulate(stats, src, count, rescale);
    if (stats.nonfinite > 0)
      warnings.push_back(where + ": " + std::to_string(stats.nonfinite) + " NaN/inf voxels set to 0");
    if (stats.nonfinite > 0) stats.add(0);
    volume = Volume(dims, medical::fitting_type(stats, native_type(nim->datatype)));
    medical::store(volume, 0, src, count, rescale);
  });
  volume.set_spacing_mm(place.spacing_mm);
  volume.set_origin_mm(place.origin_mm);
  volume.set_direction(place.direction);
  volume.update_range();

  if (info) {
    *info = {};
    info->description = std::string(nim->descrip, strnlen(nim->descrip, sizeof nim->descrip));
    if (std::isfinite(nim->cal_min) && std::isfinite(nim->cal_max) && nim->cal_max > nim->cal_min)
      info->default_window = WindowLevel{(nim->cal_min + nim->cal_max) / 2, nim->cal_max - nim->cal_min};
    info->warnings = std::move(warnings);
  }
  return volume;
}

void write_nifti(const fs::path& path, const Volume& volume, int nifti_version) {
  const std::string where = path.string();
  if (nifti_version != 1 && nifti_version != 2)
    throw Error(ErrorKind::argument, where + ": NIfTI version " + std::to_string(nifti_version) + ", expected 1 or 2");
  const std::string name = path.filename().string();
  const auto ends_with = [&](const std::string& suffix) {
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  const bool pair = ends_with(".hdr") || ends_with(".hdr.gz");
  std::string extension = ends_with(".nii.gz") ? ".nii.gz" : ends_with(".nii") ? ".nii" : "";
  if (!pair && extension.empty())
    throw Error(ErrorKind::argument, where + ": expected a .nii, .nii.gz or .hdr file name");

  static const std::pair<ScalarType, int> kTypes[] = {{ScalarType::uint8, DT_UINT8},
                                                      {ScalarType::uint16, DT_UINT16},
                                                      {ScalarType::int16, DT_INT16},
                                                      {ScalarType::float32, DT_FLOAT32}};
  int datatype = DT_FLOAT32;
  for (const auto& [type, dt] : kTypes)
    if (type == volume.type()) datatype = dt;
  const Dims d = volume.dims();
  const std::int64_t dims[8] = {3, d.x, d.y, d.z, 1, 1, 1, 1};
  NiftiPtr nim(nifti_make_new_nim(dims, datatype, 0));
  if (!nim) throw Error(ErrorKind::io, where + ": niftilib could not make a header");

  // RAS affine from the LPS placement: negate the x and y rows.
  const Vec3 s = volume.spacing_mm(), o = volume.origin_mm();
  const Mat3& dir = volume.direction();
  nifti_dmat44 m{};
  for (int r = 0; r < 3; ++r) {
    const double flip = r < 2 ? -1 : 1;
    for (int c = 0; c < 3; ++c) m.m[r][c] = flip * dir.m[r][c] * s[c];
    m.m[r][3] = flip * o[r];
  }
  m.m[3][3] = 1;
  nim->sto_xyz = m;
  nim->sto_ijk = nifti_dmat44_inverse(m);
  double qdx = 0, qdy = 0, qdz = 0;
  nifti_dmat44_to_quatern(m, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d, &nim->qoffset_x, &nim->qoffset_y,
                          &nim->qoffset_z, &qdx, &qdy, &qdz, &nim->qfac);
  nim->qto_xyz = nifti_quatern_to_dmat44(nim->quatern_b, nim->quatern_c, nim->quatern_d, nim->qoffset_x, nim->qoffset_y,
                                         nim->qoffset_z, s.x, s.y, s.z, nim->qfac);
  nim->qto_ijk = nifti_dmat44_inverse(nim->qto_xyz);
  nim->sform_code = nim->qform_code = NIFTI_XFORM_SCANNER_ANAT;
  nim->dx = nim->pixdim[1] = s.x;
  nim->dy = nim->pixdim[2] = s.y;
  nim->dz = nim->pixdim[3] = s.z;
  nim->xyz_units = NIFTI_UNITS_MM;
  nim->nifti_type = nifti_version == 2 ? (pair ? NIFTI_FTYPE_NIFTI2_2 : NIFTI_FTYPE_NIFTI2_1)
                                       : (pair ? NIFTI_FTYPE_NIFTI1_2 : NIFTI_FTYPE_NIFTI1_1);

  // Single files go to a temporary name with the same extension, then rename.
  const fs::path target =
      pair ? path : path.parent_path() / ("." + name + ".tmp" + std::to_string(::getpid()) + extension);
  // niftilib prints its own line when it cannot open the file; find that out first, quietly.
  if (!std::ofstream(target, std::ios::binary))
    throw Error(ErrorKind::io, where + ": cannot create the file: " + std::strerror(errno));
  if (nifti_set_filenames(nim.get(), target.c_str(), 0, 1) != 0)
    throw Error(ErrorKind::io, where + ": niftilib rejected the file name");
  nim->data = const_cast<std::byte*>(volume.bytes().data());
  nifti_image_write(nim.get());
  nim->data = nullptr;  // owned by the volume
  std::error_code ec;
  const auto size = fs::file_size(nim->iname ? fs::path(nim->iname) : target, ec);
  if (ec || size == 0) {
    fs::remove(target, ec);
    throw Error(ErrorKind::io, where + ": writing failed");
  }
  if (!pair) {
    fs::rename(target, path, ec);
    if (ec) {
      fs::remove(target, ec);
      throw Error(ErrorKind::io, where + ": cannot rename the temporary file: " + ec.message());
    }
  }
}

}  // namespace dasray
