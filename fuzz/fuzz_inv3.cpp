// libFuzzer harness: InVesalius project (.inv3, a gzip'd tar of main.plist + matrix.dat) through
// libarchive, tinyxml2 and our plist/matrix handling. Two input forms:
//  - starting with the gzip magic 1f 8b: written as it is (a whole .inv3 file);
//  - anything else: "PLIST\n--matrix--\nMATRIX" (separator optional), packed here into a tar
//    with entries t/main.plist and t/matrix.dat, so mutations reach the plist directly.
#include <archive.h>
#include <archive_entry.h>

#include <cstring>
#include <string_view>
#include <vector>

#include "dasray/error.h"
#include "dasray/io_medical.h"
#include "fuzz_common.h"

namespace {

constexpr std::string_view kSeparator = "\n--matrix--\n";

std::vector<std::uint8_t> pack_tar(std::string_view plist, const std::string_view* matrix) {
  std::vector<std::uint8_t> out(plist.size() + (matrix ? matrix->size() : 0) + 8192);
  std::size_t used = 0;
  archive* a = archive_write_new();
  archive_write_set_format_pax_restricted(a);
  archive_write_set_bytes_in_last_block(a, 1);
  if (archive_write_open_memory(a, out.data(), out.size(), &used) != ARCHIVE_OK) std::abort();
  auto add = [&](const char* name, std::string_view body) {
    archive_entry* e = archive_entry_new();
    archive_entry_set_pathname(e, name);
    archive_entry_set_size(e, static_cast<la_int64_t>(body.size()));
    archive_entry_set_filetype(e, AE_IFREG);
    archive_entry_set_perm(e, 0644);
    if (archive_write_header(a, e) != ARCHIVE_OK) std::abort();
    if (!body.empty() && archive_write_data(a, body.data(), body.size()) != static_cast<la_ssize_t>(body.size()))
      std::abort();
    archive_entry_free(e);
  };
  add("t/main.plist", plist);
  if (matrix) add("t/matrix.dat", *matrix);
  if (archive_write_close(a) != ARCHIVE_OK) std::abort();
  archive_write_free(a);
  out.resize(used);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::fuzz::TempFile file("input.inv3");
  if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
    file.write(data, size);
  } else {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::size_t cut = text.find(kSeparator);
    std::vector<std::uint8_t> tar;
    if (cut == std::string_view::npos) {
      tar = pack_tar(text, nullptr);
    } else {
      const std::string_view matrix = text.substr(cut + kSeparator.size());
      tar = pack_tar(text.substr(0, cut), &matrix);
    }
    file.write(tar.data(), tar.size());
  }
  try {
    dasray::MedicalInfo info;
    const dasray::Volume volume = dasray::read_inv3(file.path(), &info);
    (void)volume.value_max();
  } catch (const dasray::Error&) {
  }
  return 0;
}
