#pragma once
// Medical-format readers through real libraries: DICOM series (GDCM), NIfTI-1/2 (niftilib) and
// InVesalius projects .inv3 (libarchive + tinyxml2). All return volumes in patient LPS space:
// voxel (i, j, k) sits at origin_mm + direction * ((i, j, k) * spacing_mm), millimetres.
// Every reader throws dasray::Error with a one-line message naming the file and the field.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dasray/volume.h"

namespace dasray {

// A display window in the volume's stored units (Hounsfield units for CT).
struct WindowLevel {
  double center = 0;
  double width = 1;
};

// What a reader learned besides the voxels. Warnings are things it tolerated and corrected
// (a NIfTI sform with shear, NaN voxels set to 0, spacing averaged on request ...).
struct MedicalInfo {
  std::string modality;                       // "CT", "MR", ... ; empty where the format does not say
  std::string description;                    // DICOM SeriesDescription, NIfTI descrip, inv3 project name
  std::string series_uid;                     // DICOM only
  std::optional<WindowLevel> default_window;  // DICOM WindowCenter/Width, inv3 window_level/width
  std::vector<std::string> warnings;
};

// One DICOM series found in a folder; dims are columns x rows x slices (frames).
struct DicomSeriesInfo {
  std::string uid;
  std::string description;
  std::string modality;
  std::int64_t slice_count = 0;  // files, or frames of multi-frame files, in the series
  Dims dims{};
};

struct DicomReadOptions {
  // SeriesInstanceUID to read; empty picks the series with the most slices (ties: lowest UID).
  std::string series_uid;
  // By default non-uniform slice steps, missing slices and gantry tilt (slice positions not
  // along the slice normal) throw format, since a regular grid would misplace anatomy. When
  // true the reader accepts them, uses the mean step, and reports it in MedicalInfo::warnings.
  // Duplicate positions always throw (no way to choose between two slices).
  bool allow_irregular_spacing = false;
};

// Lists the DICOM image series under `path` (a folder, searched recursively, or one file),
// most slices first. Files that are not DICOM images are ignored. Throws io if `path` cannot
// be read and format if no DICOM image is found.
std::vector<DicomSeriesInfo> list_dicom_series(const std::filesystem::path& path);

// Reads one series from a folder (recursive) or a single file (read alone: a multi-frame file or
// one slice). Slices are ordered by ImagePositionPatient projected on the slice normal
// (ImageOrientationPatient row x column), never by name or InstanceNumber; the k axis points
// along that normal and origin_mm is the position of the first slice. RescaleSlope/Intercept
// are applied (CT gives Hounsfield units): the result is stored in the source type where it
// fits, else int16 where integral and in range, else float32. MONOCHROME1 is inverted within
// the rescaled range so that larger always means brighter. A file of the series that GDCM
// cannot decode makes the whole read fail (a skipped slice would silently shift anatomy).
// Throws io, format (mixed geometry, duplicates, spacing per options) or unsupported
// (colour, 32-bit float pixels, an undecodable transfer syntax).
Volume read_dicom(const std::filesystem::path& path, const DicomReadOptions& options = {}, MedicalInfo* info = nullptr);
// The same for an explicit list of files (files that are not DICOM images are ignored).
Volume read_dicom(const std::vector<std::filesystem::path>& files, const DicomReadOptions& options = {},
                  MedicalInfo* info = nullptr);

// Reads NIfTI-1 or NIfTI-2 (.nii, .nii.gz, .hdr/.img, .hdr.gz/.img.gz). Orientation: the sform
// when sform_code > 0 (it carries the registration to a standard space, e.g. MNI for templates),
// else the qform when qform_code > 0, else pixdim scaling with RAS axes assumed (warning).
// NIfTI world is RAS: x and y of the direction and origin are negated to give LPS. A sform with
// shear is replaced by its nearest rotation (warning). scl_slope/scl_inter are applied when
// slope is non-zero and finite. u8, u16 and i16 are kept; i8, i32, u32 and f64 (and scaled data)
// become int16 or uint16 when every value fits exactly, else float32 (i32 beyond 2^24 loses
// precision). NaN/inf voxels become 0 (niftilib does this on load). 4D+ files: the first 3D
// volume (warning).
// Throws io, format (dims disagreeing with the data, truncated gzip) or unsupported (datatype).
Volume read_nifti(const std::filesystem::path& path, MedicalInfo* info = nullptr);

// Writes `volume` as NIfTI (version 1 or 2) through niftilib, chosen by extension: .nii,
// .nii.gz, or .hdr (+ .img). The LPS placement becomes an RAS sform and qform (code 1,
// scanner anatomy). .nii and .nii.gz go through a temporary file and a rename; .hdr/.img are
// written in place. Throws argument (version, extension) or io.
void write_nifti(const std::filesystem::path& path, const Volume& volume, int nifti_version = 1);

// Reads the image of an InVesalius project (.inv3: a gzip'd tar holding main.plist and the raw
// matrix, little-endian, shape [z, y, x]), streaming it with libarchive. dtype int16, uint16,
// uint8 are kept; int8 -> int16; other integers -> int16/uint16 when they fit, else float32.
// The project stores no patient position: origin is 0, i runs to patient left, j to anterior
// (InVesalius stores rows bottom-up, as VTK does), k to superior. Throws io, format, unsupported.
Volume read_inv3(const std::filesystem::path& path, MedicalInfo* info = nullptr);

// True if `path` is a file that starts like DICOM Part 10 ("DICM" at byte 128) or a folder
// holding at least one such file at its top level; for dispatch, not validation.
bool looks_like_dicom(const std::filesystem::path& path);

}  // namespace dasray
