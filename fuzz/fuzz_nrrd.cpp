// libFuzzer harness: NRRD with attached data (header + voxels in one .nrrd file), raw or gzip.
#include "dasray/error.h"
#include "dasray/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.nrrd");
  file.write(data, size);
  try {
    const dasray::Volume volume = dasray::read_nrrd(file.path());
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
