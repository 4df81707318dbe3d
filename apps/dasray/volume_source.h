#pragma once
// The options every command that takes a volume shares: a file (with an optional raw layout)
// or a built-in phantom.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "dasray/io.h"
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

  void add_options(CLI::App& command);
  // Loads the file or builds the phantom; throws dasray::Error (argument when neither or
  // both were given, or the raw layout is incomplete).
  Volume load() const;
  std::string describe() const { return input.empty() ? "phantom " + phantom : input; }
};

}  // namespace dasray::cli
