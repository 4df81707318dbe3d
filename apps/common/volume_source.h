#pragma once
// The options every command that takes a volume shares: a file (with an optional raw layout)
// or a built-in phantom.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "dasray/io.h"
#include "dasray/io_medical.h"
#include "dasray/volume.h"

namespace dasray::cli {

struct VolumeSource {
  std::string input;
  std::string phantom;
  int phantom_size = 256;
  std::vector<std::int64_t> raw_dims;
  std::string raw_type;
  std::vector<double> raw_spacing;
  std::string raw_endian = "little";
  std::uint64_t raw_header_bytes = 0;
  std::string series_uid;                // DICOM: --series UID (empty: the series with most slices)
  bool allow_irregular_spacing = false;  // DICOM: --allow-irregular-spacing
  std::vector<std::int64_t> resample_dims;  // --resample X,Y,Z (empty: as stored)
  std::string orientation;                  // --orientation CODE (empty: the header's)
  std::vector<std::string> flips;           // --flip x|y|z, in order

  void add_options(CLI::App& command);
  // Whether `input` goes to the DICOM reader: a folder, a .dcm/.dicom file, or a file that
  // starts like DICOM Part 10 (the dispatch read_volume uses).
  bool is_dicom() const;
  // Loads the file or builds the phantom; throws dasray::Error (argument when neither or
  // both were given, the raw layout is incomplete, or a DICOM option is given for other input).
  // DICOM input goes through read_dicom with the series options; its warnings are printed to
  // stderr and, with `info`, returned there (modality, description, series, window).
  // With --resample, the loaded volume is then resampled trilinearly over the same box.
  Volume load(MedicalInfo* info = nullptr) const;
  Volume load_as_stored(MedicalInfo* info) const;
  // The raw layout --dims/--type/--spacing/--endian/--header-bytes give, if any; throws
  // argument when it is incomplete.
  std::optional<RawLayout> raw_layout() const;
  std::string describe() const { return input.empty() ? "phantom " + phantom : input; }
  // Empty when the header (or --orientation) gives the voxel-to-patient mapping; else the line
  // to print: "no orientation in header: assuming LPS, +z superior".
  std::string orientation_guess() const;
  // load() reads NIfTI and .inv3 through their medical readers too, so `info` gets their
  // description and window.
};

}  // namespace dasray::cli
