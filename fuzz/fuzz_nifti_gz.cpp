// libFuzzer harness: gzip'd NIfTI (.nii.gz). An input that starts with the gzip magic is written
// as it is (truncated and corrupt streams); any other input is gzip-compressed first, so the
// mutations reach the NIfTI header behind the compression.
#include <zlib.h>

#include <vector>

#include "dasray/error.h"
#include "dasray/io_medical.h"
#include "fuzz_common.h"

namespace {

std::vector<std::uint8_t> gzip(const std::uint8_t* data, std::size_t size) {
  z_stream zs{};
  // 15 + 16: gzip wrapper.
  if (deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  std::vector<std::uint8_t> out(deflateBound(&zs, static_cast<uLong>(size)) + 32);
  zs.next_in = const_cast<Bytef*>(data);
  zs.avail_in = static_cast<uInt>(size);
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) std::abort();
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.nii.gz");
  if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
    file.write(data, size);
  } else {
    const std::vector<std::uint8_t> packed = gzip(data, size);
    file.write(packed.data(), packed.size());
  }
  try {
    dasray::MedicalInfo info;
    const dasray::Volume volume = dasray::read_nifti(file.path(), &info);
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
