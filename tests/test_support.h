#pragma once
// Helpers shared by the tests: where the real scans are, temporary folders, running the CLI.
#include <filesystem>
#include <string>

namespace dasray::test {

// ../shared/data if it exists, else an empty path (tests then GTEST_SKIP with a message).
std::filesystem::path shared_data_dir();
// A fresh empty folder under the system temp dir, unique per test.
std::filesystem::path temp_dir();
// Runs the dasray CLI with `args` (shell-quoted by the caller); returns the exit code and
// fills `output` with stdout+stderr.
int run_cli(const std::string& args, std::string* output = nullptr);
// Runs a shell command line the same way (stdout+stderr into `output`).
int run_command(const std::string& shell_command, std::string* output = nullptr);

}  // namespace dasray::test

#define DASRAY_REQUIRE_SHARED_DATA(dir)                                                     \
  const std::filesystem::path dir = ::dasray::test::shared_data_dir();                      \
  if (dir.empty()) GTEST_SKIP() << "../shared/data not found: skipping the real-scan test"
