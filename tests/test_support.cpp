#include "test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <atomic>
#include <cstdio>
#include <sys/wait.h>
#include <unistd.h>

namespace dasray::test {

std::filesystem::path shared_data_dir() {
  // The environment wins, so a clone anywhere can point at the scans; else ../shared/data
  // beside the source tree (fixed at configure time).
  const char* from_env = std::getenv("DASRAY_SHARED_DATA");
  const std::filesystem::path dir = from_env && *from_env ? from_env : DASRAY_SHARED_DATA;
  std::error_code ec;
  return std::filesystem::is_directory(dir / "ct_head_invesalius_0051", ec) ? dir : std::filesystem::path{};
}

std::filesystem::path temp_dir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "_" + info->name() : "dasray";
  for (char& c : name)
    if (c == '/') c = '_';
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dasray_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

int run_cli(const std::string& args, std::string* output) {
  return run_command(std::string("'") + DASRAY_CLI + "' " + args, output);
}

int run_command(const std::string& shell_command, std::string* output) {
  const std::string command = shell_command + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) text.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace dasray::test
