#include "dasray/atomic_file.h"

#include <atomic>
#include <fstream>
#include <unistd.h>

#include "dasray/error.h"

namespace dasray {

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path temp = path;
  temp += ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  auto fail = [&](const std::string& why) {
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw Error(ErrorKind::io, path.string() + ": " + why);
  };
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot open for writing");
    try {
      write(out);
    } catch (const Error& error) {
      out.close();
      fail(error.what());
    }
    out.flush();
    if (!out) fail("write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) fail("cannot rename the temporary file into place: " + ec.message());
}

}  // namespace dasray
