#pragma once
// Reading one brick of a volume file without the rest (dasray-mpi: each rank reads its own).
// Works for files whose voxels lie uncompressed in one file: raw (with a layout or a .json
// sidecar), raw-encoded NRRD (.nrrd, .nhdr) and raw MetaImage (.mha, .mhd). Compressed data,
// multi-file payloads, DICOM, NIfTI and .inv3 cannot be read in part.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "dasray/brick.h"
#include "dasray/io.h"

namespace dasray {

struct VolumeHeader {
  GridPlacement grid;
  ScalarType type = ScalarType::uint8;
};

// The file's grid, when it can be read in part; nullopt when it cannot (read it whole).
// Throws as the readers do for a bad header.
std::optional<VolumeHeader> read_partial_header(const std::filesystem::path& path,
                                                const std::optional<RawLayout>& raw_layout);

// The voxels `box` of the file, read with one positioned read per row of the box and
// converted to host byte order; the volume's origin is moved to the box's first voxel.
// `bytes_read` (optional) gets the voxel bytes read. Throws unsupported when the file cannot
// be read in part, io/format for a missing, short or unreadable file.
Volume read_volume_box(const std::filesystem::path& path, const std::optional<RawLayout>& raw_layout,
                       const VoxelBox& box, std::uint64_t* bytes_read = nullptr);

}  // namespace dasray
