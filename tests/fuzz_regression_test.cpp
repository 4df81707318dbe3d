// Inputs the fuzzers once crashed on (fuzz/regressions/): each must now be refused with a
// dasray::Error naming the file, never a crash.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/io_medical.h"

namespace fs = std::filesystem;

namespace {
// Not __FILE__: a compiler launcher (ccache with base_dir) may make it relative.
const fs::path kRegressions = fs::path(DASRAY_SOURCE_DIR) / "fuzz" / "regressions";

template <class Read>
void expect_refused(const std::string& reader, const std::string& extension, Read read) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kRegressions / reader)) {
    if (entry.path().extension() == ".txt") continue;  // notes, not inputs
#if defined(__SANITIZE_ADDRESS__)
    // The guarded DICOM child stops GDCM's runaway allocations with an address-space limit,
    // which ASan's shadow memory makes meaningless; those inputs are checked in Release.
    if (reader == "dicom" && entry.path().filename().string().rfind("oom-", 0) == 0) {
      std::printf("%s: skipped under ASan (address-space limit)\n", entry.path().filename().c_str());
      continue;
    }
#endif
    // The readers choose by extension, so give each input the one its harness used.
    const fs::path input = fs::temp_directory_path() / ("dasray_regression_" + entry.path().stem().stem().string() + extension);
    fs::copy_file(entry.path(), input, fs::copy_options::overwrite_existing);
    try {
      read(input);
      ADD_FAILURE() << entry.path() << " was accepted";
    } catch (const dasray::Error& e) {
      EXPECT_NE(std::string(e.what()).find(input.filename().string()), std::string::npos) << e.what();
    }
    fs::remove(input);
    ++checked;
  }
  EXPECT_GT(checked, 0) << "no regression inputs for " << reader;
}
}  // namespace

TEST(FuzzRegressions, RawSidecarNumberOverflow) {
  expect_refused("raw_sidecar", ".json", [](const fs::path& p) { dasray::read_raw_sidecar(p); });
}

TEST(FuzzRegressions, Inv3NullArchiveMessage) {
  expect_refused("inv3", ".inv3", [](const fs::path& p) { dasray::read_inv3(p); });
}

// GDCM asserts and huge allocations: refused by the length screen, or by GDCM failing in the
// guarded child process, never by our process dying.
TEST(FuzzRegressions, DicomInputsThatAbortGdcm) {
  expect_refused("dicom", ".dcm", [](const fs::path& p) { dasray::read_dicom(p); });
}

// A forged .nii.gz header that asked niftilib for 3 GB: refused before the allocation.
TEST(FuzzRegressions, NiftiGzHugeHeaderClaim) {
  expect_refused("nifti_gz", ".nii.gz", [](const fs::path& p) { dasray::read_nifti(p); });
}

// dim[3] times dim[4..7] overflowed int64 before the memory guard (UBSan under fuzz_nifti).
TEST(FuzzRegressions, NiftiDimsOverflow) {
  expect_refused("nifti", ".nii", [](const fs::path& p) { dasray::read_nifti(p); });
}
