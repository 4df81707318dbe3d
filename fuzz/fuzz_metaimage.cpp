// libFuzzer harness: MetaImage with attached data (.mha, ElementDataFile = LOCAL), raw or zlib.
#include "dasray/error.h"
#include "dasray/io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.mha");
  file.write(data, size);
  try {
    const dasray::Volume volume = dasray::read_metaimage(file.path());
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
