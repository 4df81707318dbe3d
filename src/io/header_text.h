#pragma once
// Shared pieces of the text-header readers (NRRD, MetaImage, raw sidecar): bounded line reading,
// strict number parsing, data-file lists, and errors worded as "<file>: <field> ... expected ...".
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dasray/error.h"
#include "dasray/volume.h"

namespace dasray::io {

// Throws Error(kind, "<file>: <message>").
[[noreturn]] void fail(ErrorKind kind, const std::filesystem::path& file, const std::string& message);

// Runs fn(); a dasray::Error it throws comes back as "<file>: <message>" with the same kind.
template <class Fn>
decltype(auto) with_file_context(const std::filesystem::path& file, Fn&& fn) {
  try {
    return fn();
  } catch (const Error& error) {
    fail(error.kind(), file, error.what());
  }
}

// `text` in single quotes for a message, cut to 60 characters and with control bytes as '?', so
// that a binary file or a huge line still gives a one-line error.
std::string quoted(std::string_view text);

std::string_view trim(std::string_view text);
std::string to_lower(std::string_view text);
std::vector<std::string> split_words(std::string_view text);

// Whole-token number parsing; throws format: "<file>: 'field' value 'x' is not an integer".
std::int64_t parse_int(const std::filesystem::path& file, std::string_view field, std::string_view text);
double parse_double(const std::filesystem::path& file, std::string_view field, std::string_view text);
// Exactly `count` whitespace-separated finite numbers.
std::vector<double> parse_doubles(const std::filesystem::path& file, std::string_view field,
                                  std::string_view text, std::size_t count);
// Three positive integers (x y z); throws format for a wrong count, non-numbers, overflow or <= 0.
Dims parse_dims(const std::filesystem::path& file, std::string_view field, std::string_view text);
// The scalar type a header names (via parse_scalar_type's spellings); throws unsupported
// "<file>: 'field' is 'double', expected uint8, uint16, int16 or float32".
ScalarType parse_type_field(const std::filesystem::path& file, std::string_view field, std::string_view text);
// Throws format unless every spacing is finite and positive.
void check_spacing(const std::filesystem::path& file, std::string_view field, Vec3 spacing_mm);

// Reads a text header one line at a time. Lines longer than 1 MiB, headers over 16 MiB and NUL
// bytes are format errors, so pointing a reader at a binary file fails fast instead of hanging.
class HeaderLineReader {
 public:
  HeaderLineReader(std::istream& in, const std::filesystem::path& file) : in_(in), file_(file) {}
  // The next line without its "\n" or "\r\n"; false at the end of the file.
  bool next(std::string& line);
  std::uint64_t offset() const { return offset_; }  // bytes consumed: where the next line starts
  int line_number() const { return line_number_; }

 private:
  std::istream& in_;
  const std::filesystem::path& file_;
  std::uint64_t offset_ = 0;
  int line_number_ = 0;
};

// Where the voxels of a detached header live: one file, a "FORMAT MIN MAX STEP [subdim]"
// series, or "LIST [subdim]" (the file names follow the header line, one per line).
struct DataFileList {
  bool is_list = false;               // names still to be read from the following lines
  std::vector<std::filesystem::path> files;
  std::optional<int> subdim;          // dimension of the data in each file, if given
};

// Parses the value of NRRD's "data file" or MetaImage's "ElementDataFile". Relative names are
// resolved against `folder` (the header's folder). Throws format naming file and field.
DataFileList parse_data_file_list(const std::filesystem::path& file, std::string_view field,
                                  std::string_view value, const std::filesystem::path& folder);

// Resolves a name read from a header against the header's folder.
std::filesystem::path resolve_data_path(const std::filesystem::path& folder, std::string_view name);

// How many files a dims-sized volume is split into when each file holds `subdim` dimensions
// (default 2: one slice per file). Throws format for subdim outside 1..3.
std::int64_t expected_file_count(const std::filesystem::path& file, std::string_view field, Dims dims,
                                 std::optional<int> subdim);

}  // namespace dasray::io
