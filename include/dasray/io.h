#pragma once
// Volume readers and writers: raw (+ JSON sidecar), NRRD (.nrrd/.nhdr), MetaImage (.mhd/.mha).
// Every reader validates at the boundary and throws dasray::Error naming the file and field.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "dasray/volume.h"

namespace dasray {

enum class Endian { little, big };

// How a headerless raw file is laid out; from the command line or a JSON sidecar.
struct RawLayout {
  Dims dims{};
  ScalarType type = ScalarType::uint8;
  Vec3 spacing_mm{1, 1, 1};
  Vec3 origin_mm{0, 0, 0};
  Mat3 direction = Mat3::identity();  // columns: the index axes in world (LPS), unit length
  Endian endian = Endian::little;
  std::uint64_t header_bytes = 0;  // bytes to skip before the first voxel
};

// Reads `path` as raw voxels, x fastest. Throws io (unreadable) or format (size mismatch).
Volume read_raw(const std::filesystem::path& path, const RawLayout& layout);

// Parses a sidecar such as {"dims":[256,256,108],"type":"int16","spacing":[1,1,1.5],
// "endian":"little","header_bytes":0,"origin":[0,0,0]}. Throws io or format.
RawLayout read_raw_sidecar(const std::filesystem::path& json_path);

// NRRD: raw or gzip encoding, attached (.nrrd) or detached (.nhdr) data, including the
// multi-file "data file: FORMAT MIN MAX STEP" and "data file: LIST" forms.
Volume read_nrrd(const std::filesystem::path& path);

// MetaImage: .mha (data attached) or .mhd (ElementDataFile), raw or zlib-compressed,
// including the "%03d MIN MAX STEP" slice-list and LIST forms.
Volume read_metaimage(const std::filesystem::path& path);

// Chooses the reader by extension (.nrrd .nhdr .mhd .mha; .raw/.dat/other with a layout or
// with a "<path>.json" sidecar). Throws unsupported for an unknown extension.
Volume read_volume(const std::filesystem::path& path,
                   const std::optional<RawLayout>& raw_layout = std::nullopt);

// Writers; both write to a temporary file and rename, so a failure leaves no partial output.
// write_raw also writes the "<path>.json" sidecar read_raw_sidecar reads back.
void write_raw(const std::filesystem::path& path, const Volume& volume);
void write_nrrd(const std::filesystem::path& path, const Volume& volume, bool gzip = true);

}  // namespace dasray
