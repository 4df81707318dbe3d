#include "io/header_text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

namespace dasray::io {

namespace {

constexpr std::size_t kMaxLineBytes = 1 << 20;
constexpr std::uint64_t kMaxHeaderBytes = 16u << 20;
constexpr std::int64_t kMaxSeriesFiles = 1 << 20;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// One "%d"-style conversion inside a file-name pattern, with the literal text around it.
struct NamePattern {
  std::string prefix, suffix;
  int width = 0;
  bool zero_pad = false;
};

// Parses `pattern` ourselves instead of handing a header's text to printf as a format string.
NamePattern parse_name_pattern(const std::filesystem::path& file, std::string_view field, std::string_view pattern) {
  NamePattern result;
  bool seen = false;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    std::string& out = seen ? result.suffix : result.prefix;
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    const bool zero_pad = j < pattern.size() && pattern[j] == '0';
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
      width = width * 10 + (pattern[j++] - '0');
    if (seen || j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i' && pattern[j] != 'u') || width > 20)
      fail(ErrorKind::format, file,
           io::quoted(field) + " pattern " + quoted(pattern) +
               " is not supported, expected one integer conversion such as %d or %03d");
    result.width = width;
    result.zero_pad = zero_pad;
    seen = true;
    i = j;
  }
  if (!seen)
    fail(ErrorKind::format, file, io::quoted(field) + " pattern " + quoted(pattern) + " has no %d conversion");
  return result;
}

std::string format_name(const NamePattern& pattern, std::int64_t index) {
  const bool negative = index < 0;
  // Unsigned negation keeps INT64_MIN well defined.
  const unsigned long long magnitude =
      negative ? 0ull - static_cast<unsigned long long>(index) : static_cast<unsigned long long>(index);
  std::string digits = std::to_string(magnitude);
  const std::size_t width = static_cast<std::size_t>(pattern.width);
  if (pattern.zero_pad) {
    const std::size_t used = digits.size() + (negative ? 1 : 0);
    if (used < width) digits.insert(0, width - used, '0');
    if (negative) digits.insert(0, 1, '-');
  } else {
    if (negative) digits.insert(0, 1, '-');
    if (digits.size() < width) digits.insert(0, width - digits.size(), ' ');
  }
  return pattern.prefix + digits + pattern.suffix;
}

bool is_integer_token(std::string_view text) {
  std::int64_t value = 0;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc{} && end == text.data() + text.size() && !text.empty();
}

// "2", "2D" or "2d" (MetaImage writes "LIST 2D", NRRD writes "LIST 2").
int parse_subdim(const std::filesystem::path& file, std::string_view field, std::string_view text) {
  if (!text.empty() && (text.back() == 'D' || text.back() == 'd')) text.remove_suffix(1);
  const std::int64_t subdim = parse_int(file, field, text);
  if (subdim < 1 || subdim > 3)
    fail(ErrorKind::format, file,
         io::quoted(field) + " sub-dimension " + std::to_string(subdim) + ", expected 1, 2 or 3");
  return static_cast<int>(subdim);
}

std::vector<std::filesystem::path> expand_series(const std::filesystem::path& file, std::string_view field,
                                                 const std::vector<std::string>& words,
                                                 const std::filesystem::path& folder) {
  const NamePattern pattern = parse_name_pattern(file, field, words[0]);
  const std::int64_t min = parse_int(file, field, words[1]);
  const std::int64_t max = parse_int(file, field, words[2]);
  const std::int64_t step = parse_int(file, field, words[3]);
  if (step == 0 || (step > 0 && max < min) || (step < 0 && max > min))
    fail(ErrorKind::format, file,
         io::quoted(field) + " range " + std::to_string(min) + " " + std::to_string(max) + " step " +
             std::to_string(step) + " is empty, expected MIN MAX STEP with STEP moving from MIN towards MAX");
  // Unsigned arithmetic: well defined for any MIN/MAX, and every index lies between them.
  const std::uint64_t span = step > 0 ? static_cast<std::uint64_t>(max) - static_cast<std::uint64_t>(min)
                                      : static_cast<std::uint64_t>(min) - static_cast<std::uint64_t>(max);
  const std::uint64_t stride = step > 0 ? static_cast<std::uint64_t>(step) : 0 - static_cast<std::uint64_t>(step);
  const std::uint64_t steps = span / stride;
  if (steps >= static_cast<std::uint64_t>(kMaxSeriesFiles))
    fail(ErrorKind::format, file,
         io::quoted(field) + " names more than " + std::to_string(kMaxSeriesFiles) + " files, expected fewer");
  std::vector<std::filesystem::path> files;
  files.reserve(static_cast<std::size_t>(steps + 1));
  for (std::uint64_t n = 0; n <= steps; ++n) {
    const auto index = static_cast<std::int64_t>(static_cast<std::uint64_t>(min) + n * static_cast<std::uint64_t>(step));
    files.push_back(resolve_data_path(folder, format_name(pattern, index)));
  }
  return files;
}

}  // namespace

void fail(ErrorKind kind, const std::filesystem::path& file, const std::string& message) {
  throw Error(kind, file.string() + ": " + message);
}

std::string quoted(std::string_view text) {
  constexpr std::size_t kMax = 60;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  if (text.size() > kMax) out += "...";
  return out + "'";
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

std::string to_lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

std::vector<std::string> split_words(std::string_view text) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_space(text[i])) ++i;
    std::size_t j = i;
    while (j < text.size() && !is_space(text[j])) ++j;
    if (j > i) words.emplace_back(text.substr(i, j - i));
    i = j;
  }
  return words;
}

std::int64_t parse_int(const std::filesystem::path& file, std::string_view field, std::string_view text) {
  std::string_view digits = trim(text);
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range)
    fail(ErrorKind::format, file, io::quoted(field) + " value " + quoted(trim(text)) + " overflows a 64-bit integer");
  if (ec != std::errc{} || end != digits.data() + digits.size() || digits.empty())
    fail(ErrorKind::format, file, io::quoted(field) + " value " + quoted(trim(text)) + " is not an integer");
  return value;
}

double parse_double(const std::filesystem::path& file, std::string_view field, std::string_view text) {
  std::string_view digits = trim(text);
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  // Out of range only happens for denormal-sized values such as 1e-320; zero is what they mean.
  if (ec == std::errc::result_out_of_range && end == digits.data() + digits.size() && std::abs(value) < 1) return 0.0;
  if (ec != std::errc{} || end != digits.data() + digits.size() || digits.empty() || !std::isfinite(value))
    fail(ErrorKind::format, file, io::quoted(field) + " value " + quoted(trim(text)) + " is not a finite number");
  return value;
}

std::vector<double> parse_doubles(const std::filesystem::path& file, std::string_view field, std::string_view text,
                                  std::size_t count) {
  const std::vector<std::string> words = split_words(text);
  if (words.size() != count)
    fail(ErrorKind::format, file,
         io::quoted(field) + " has " + std::to_string(words.size()) + " values, expected " + std::to_string(count));
  std::vector<double> values;
  for (const std::string& word : words) values.push_back(parse_double(file, field, word));
  return values;
}

Dims parse_dims(const std::filesystem::path& file, std::string_view field, std::string_view text) {
  const std::vector<std::string> words = split_words(text);
  if (words.size() != 3)
    fail(ErrorKind::format, file, io::quoted(field) + " has " + std::to_string(words.size()) + " values, expected 3");
  std::int64_t d[3];
  for (int axis = 0; axis < 3; ++axis) {
    d[axis] = parse_int(file, field, words[static_cast<std::size_t>(axis)]);
    if (d[axis] <= 0)
      fail(ErrorKind::format, file,
           io::quoted(field) + " value " + std::to_string(d[axis]) + " on axis " + "xyz"[axis] +
               ", expected a positive integer");
  }
  return {d[0], d[1], d[2]};
}

ScalarType parse_type_field(const std::filesystem::path& file, std::string_view field, std::string_view text) {
  try {
    return parse_scalar_type(trim(text));
  } catch (const Error&) {
    fail(ErrorKind::unsupported, file,
         io::quoted(field) + " is " + quoted(trim(text)) + ", expected uint8, uint16, int16 or float32");
  }
}

void check_spacing(const std::filesystem::path& file, std::string_view field, Vec3 spacing_mm) {
  for (int axis = 0; axis < 3; ++axis) {
    const double s = spacing_mm[axis];
    if (!std::isfinite(s) || s <= 0)
      fail(ErrorKind::format, file,
           io::quoted(field) + " value " + std::to_string(s) + " on axis " + "xyz"[axis] +
               ", expected a finite positive number");
  }
}

bool HeaderLineReader::next(std::string& line) {
  line.clear();
  std::streambuf* buffer = in_.rdbuf();
  int c = buffer->sbumpc();
  if (c == std::char_traits<char>::eof()) return false;
  ++line_number_;
  while (c != std::char_traits<char>::eof() && c != '\n') {
    ++offset_;
    if (c == '\0')
      fail(ErrorKind::format, file_,
           "header line " + std::to_string(line_number_) + " holds binary data, expected text (is the header missing its end?)");
    if (line.size() >= kMaxLineBytes)
      fail(ErrorKind::format, file_, "header line " + std::to_string(line_number_) + " is longer than 1 MiB, expected text");
    line += static_cast<char>(c);
    c = buffer->sbumpc();
  }
  if (c == '\n') ++offset_;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (offset_ > kMaxHeaderBytes) fail(ErrorKind::format, file_, "header is longer than 16 MiB, expected a text header");
  return true;
}

std::filesystem::path resolve_data_path(const std::filesystem::path& folder, std::string_view name) {
  const std::filesystem::path path{std::string(name)};
  return path.is_absolute() ? path : folder / path;
}

DataFileList parse_data_file_list(const std::filesystem::path& file, std::string_view field, std::string_view value,
                                  const std::filesystem::path& folder) {
  DataFileList list;
  const std::vector<std::string> words = split_words(value);
  if (words.empty()) fail(ErrorKind::format, file, io::quoted(field) + " is empty, expected a file name");
  if (words[0] == "LIST") {
    if (words.size() > 2)
      fail(ErrorKind::format, file, io::quoted(field) + " is " + quoted(value) + ", expected 'LIST [subdim]'");
    list.is_list = true;
    if (words.size() == 2) list.subdim = parse_subdim(file, field, words[1]);
    return list;
  }
  // A series needs a '%' and three integers; anything else is one (possibly spaced) file name.
  const bool series = words[0].find('%') != std::string::npos && (words.size() == 4 || words.size() == 5) &&
                      is_integer_token(words[1]) && is_integer_token(words[2]) && is_integer_token(words[3]);
  if (series) {
    list.files = expand_series(file, field, words, folder);
    if (words.size() == 5) list.subdim = parse_subdim(file, field, words[4]);
    return list;
  }
  if (words[0].find('%') != std::string::npos && words.size() > 1)
    fail(ErrorKind::format, file,
         io::quoted(field) + " is " + quoted(value) + ", expected 'FORMAT MIN MAX STEP [subdim]'");
  list.files.push_back(resolve_data_path(folder, trim(value)));
  list.subdim = 3;  // one file holds the whole volume
  return list;
}

std::int64_t expected_file_count(const std::filesystem::path& file, std::string_view field, Dims dims,
                                 std::optional<int> subdim) {
  const int s = subdim.value_or(2);
  if (s < 1 || s > 3)
    fail(ErrorKind::format, file,
         io::quoted(field) + " sub-dimension " + std::to_string(s) + ", expected 1, 2 or 3");
  if (s == 3) return 1;
  if (s == 2) return dims.z;
  std::int64_t rows = 0;
  if (__builtin_mul_overflow(dims.y, dims.z, &rows))
    fail(ErrorKind::format, file, io::quoted(field) + " file count overflows");
  return rows;
}

}  // namespace dasray::io
