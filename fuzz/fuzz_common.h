#pragma once
// Shared by the libFuzzer harnesses: the readers take paths, so each input is written to a
// per-process temporary file (under $DASRAY_FUZZ_TMP, else /dev/shm when it exists) that is
// reused for every run.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace dasray::fuzz {

class TempFile {
 public:
  // `name` is a file name such as "input.nrrd"; the file lives in a folder of its own.
  explicit TempFile(const std::string& name) {
    // run.sh points DASRAY_FUZZ_TMP at a folder it removes at the end, so the files of
    // crashed runs do not pile up.
    std::error_code ec;
    const char* from_env = std::getenv("DASRAY_FUZZ_TMP");
    std::filesystem::path base = from_env && *from_env ? std::filesystem::path(from_env)
                                 : std::filesystem::is_directory("/dev/shm", ec) ? std::filesystem::path("/dev/shm")
                                                                                 : std::filesystem::temp_directory_path();
    folder_ = base / ("dasray-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder_);
    path_ = folder_ / name;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove_all(folder_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& folder() const { return folder_; }

  // Replaces the file's contents with `size` bytes; aborts if the file cannot be written
  // (a harness problem, not a finding).
  void write(const std::uint8_t* data, std::size_t size) const { write(path_, data, size); }
  static void write(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
      std::perror(path.c_str());
      std::abort();
    }
  }

 private:
  std::filesystem::path folder_, path_;
};

}  // namespace dasray::fuzz
