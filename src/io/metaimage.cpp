// MetaImage reader (ITK/VTK MetaIO "Key = Value" headers): .mha with LOCAL data, .mhd with a
// data file, a "%03d MIN MAX STEP" series or a LIST; raw or zlib-compressed.
#include <cctype>
#include <map>
#include <optional>

#include "dasray/io.h"
#include "io/direction.h"
#include "io/header_text.h"
#include "io/payload.h"

namespace dasray {

namespace {

using io::fail;

struct MetaHeader {
  std::map<std::string, std::string> fields;  // key (lower case) -> value
  std::vector<std::string> list_names;        // the lines after "ElementDataFile = LIST"
  std::uint64_t data_offset = 0;              // where LOCAL data starts: just after ElementDataFile
};

MetaHeader read_header(const std::filesystem::path& path, std::ifstream& in) {
  io::HeaderLineReader reader(in, path);
  MetaHeader header;
  std::string line;
  // ElementDataFile is always the last field; LOCAL voxels start on the next byte.
  while (true) {
    if (!reader.next(line))
      fail(ErrorKind::format, path, "field 'ElementDataFile' is missing, expected it as the last header line");
    if (io::trim(line).empty()) continue;
    const std::size_t equals = line.find('=');
    if (equals == std::string::npos)
      fail(ErrorKind::format, path,
           "header line " + std::to_string(reader.line_number()) + " " + io::quoted(line) + " is not 'Key = Value'");
    const std::string key = io::to_lower(io::trim(std::string_view(line).substr(0, equals)));
    const std::string value(io::trim(std::string_view(line).substr(equals + 1)));
    if (!header.fields.emplace(key, value).second)
      fail(ErrorKind::format, path,
           "field " + io::quoted(io::trim(std::string_view(line).substr(0, equals))) + " appears twice, expected it once");
    if (key != "elementdatafile") continue;
    const std::vector<std::string> words = io::split_words(value);
    if (!words.empty() && words[0] == "LIST") {
      while (reader.next(line)) {
        const std::string_view name = io::trim(line);
        if (!name.empty()) header.list_names.emplace_back(name);
      }
    }
    break;
  }
  header.data_offset = reader.offset();
  return header;
}

// The first of `keys` present (MetaIO accepts several synonyms), or nullptr.
const std::string* find(const MetaHeader& header, std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    const auto it = header.fields.find(io::to_lower(key));
    if (it != header.fields.end()) return &it->second;
  }
  return nullptr;
}

const std::string& require(const std::filesystem::path& path, const MetaHeader& header, const char* key,
                           const std::string& expected) {
  const std::string* value = find(header, {key});
  if (!value) fail(ErrorKind::format, path, "field '" + std::string(key) + "' is missing, expected " + expected);
  return *value;
}

bool parse_bool(const std::filesystem::path& path, const char* key, const std::string& value) {
  const std::string lower = io::to_lower(value);
  if (lower == "true" || lower == "1") return true;
  if (lower == "false" || lower == "0") return false;
  fail(ErrorKind::format, path, io::quoted(key) + " is " + io::quoted(value) + ", expected True or False");
}

ScalarType parse_element_type(const std::filesystem::path& path, const std::string& value) {
  const std::string upper = [&] {
    std::string s = value;
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
  }();
  if (upper == "MET_UCHAR") return ScalarType::uint8;
  if (upper == "MET_USHORT") return ScalarType::uint16;
  if (upper == "MET_SHORT") return ScalarType::int16;
  if (upper == "MET_FLOAT") return ScalarType::float32;
  fail(ErrorKind::unsupported, path,
       "'ElementType' is " + io::quoted(value) + ", expected MET_UCHAR, MET_SHORT, MET_USHORT or MET_FLOAT");
}

void check_object(const std::filesystem::path& path, const MetaHeader& header) {
  if (const std::string* type = find(header, {"ObjectType"}); type && io::to_lower(*type) != "image")
    fail(ErrorKind::unsupported, path, "'ObjectType' is " + io::quoted(*type) + ", expected Image");
  const std::string& ndims = require(path, header, "NDims", "3");
  if (io::parse_int(path, "NDims", ndims) != 3)
    fail(ErrorKind::unsupported, path, "'NDims' is " + io::quoted(ndims) + ", expected 3");
  if (const std::string* channels = find(header, {"ElementNumberOfChannels"});
      channels && io::parse_int(path, "ElementNumberOfChannels", *channels) != 1)
    fail(ErrorKind::unsupported, path, "'ElementNumberOfChannels' is " + io::quoted(*channels) + ", expected 1");
  if (const std::string* binary = find(header, {"BinaryData"}); binary && !parse_bool(path, "BinaryData", *binary))
    fail(ErrorKind::unsupported, path, "'BinaryData' is False (ASCII voxels), expected True");
}

void read_geometry(const std::filesystem::path& path, const MetaHeader& header, io::GridInfo& grid) {
  // ElementSpacing is the distance between voxel centres; ElementSize (their extent) stands in.
  if (const std::string* spacing = find(header, {"ElementSpacing", "ElementSize"})) {
    const char* key = find(header, {"ElementSpacing"}) ? "ElementSpacing" : "ElementSize";
    const std::vector<double> s = io::parse_doubles(path, key, *spacing, 3);
    grid.spacing_mm = {s[0], s[1], s[2]};
    io::check_spacing(path, key, grid.spacing_mm);
  }
  if (const std::string* origin = find(header, {"Offset", "Position", "Origin"})) {
    const std::vector<double> o = io::parse_doubles(path, "Offset", *origin, 3);
    grid.origin_mm = {o[0], o[1], o[2]};
  }
  // MetaIO stores the matrix as consecutive index-axis vectors (as ITK reads it back); world is LPS.
  if (const std::string* matrix = find(header, {"TransformMatrix", "Orientation", "Rotation"})) {
    const std::vector<double> m = io::parse_doubles(path, "TransformMatrix", *matrix, 9);
    grid.direction = io::grid_axes_from_columns(path, "TransformMatrix", {m[0], m[1], m[2]}, {m[3], m[4], m[5]},
                                                {m[6], m[7], m[8]})
                         .direction;
  }
}

std::vector<std::filesystem::path> data_files(const std::filesystem::path& path, const MetaHeader& header, Dims dims) {
  const std::string& value = require(path, header, "ElementDataFile", "LOCAL or a file name");
  if (io::to_lower(value) == "local") return {path};
  io::DataFileList list = io::parse_data_file_list(path, "ElementDataFile", value, path.parent_path());
  if (list.is_list) {
    for (const std::string& name : header.list_names) list.files.push_back(io::resolve_data_path(path.parent_path(), name));
  }
  const std::int64_t expected = io::expected_file_count(path, "ElementDataFile", dims, list.subdim);
  if (static_cast<std::int64_t>(list.files.size()) != expected)
    fail(ErrorKind::format, path,
         "'ElementDataFile' names " + std::to_string(list.files.size()) + " files, expected " +
             std::to_string(expected) + " for DimSize " + std::to_string(dims.x) + " " + std::to_string(dims.y) +
             " " + std::to_string(dims.z));
  return list.files;
}

void read_compression(const std::filesystem::path& path, const MetaHeader& header, io::Payload& payload) {
  const std::string* compressed = find(header, {"CompressedData"});
  if (!compressed || !parse_bool(path, "CompressedData", *compressed)) return;
  payload.encoding = io::Encoding::compressed;
  const std::string* size = find(header, {"CompressedDataSize"});
  if (!size || payload.files.size() != 1) return;  // the size only describes a single stream
  const std::int64_t bytes = io::parse_int(path, "CompressedDataSize", *size);
  if (bytes <= 0)
    fail(ErrorKind::format, path, "'CompressedDataSize' is " + std::to_string(bytes) + ", expected a positive size");
  payload.compressed_bytes = static_cast<std::uint64_t>(bytes);
}

}  // namespace

io::Described io::describe_metaimage(const std::filesystem::path& path) {
  std::ifstream in = io::open_binary(path, "the MetaImage file");
  const MetaHeader header = read_header(path, in);
  in.close();

  check_object(path, header);
  io::GridInfo grid;
  grid.dims = io::parse_dims(path, "DimSize", require(path, header, "DimSize", "three sizes"));
  grid.type = parse_element_type(path, require(path, header, "ElementType", "MET_UCHAR, MET_SHORT, MET_USHORT or MET_FLOAT"));
  read_geometry(path, header, grid);

  io::Payload payload;
  payload.header = path;
  payload.files = data_files(path, header, grid.dims);
  if (payload.files.size() == 1 && payload.files[0] == path) payload.first_file_offset = header.data_offset;
  const std::string* msb = find(header, {"BinaryDataByteOrderMSB", "ElementByteOrderMSB"});
  const char* msb_key = find(header, {"BinaryDataByteOrderMSB"}) ? "BinaryDataByteOrderMSB" : "ElementByteOrderMSB";
  payload.endian = msb && parse_bool(path, msb_key, *msb) ? Endian::big : Endian::little;
  read_compression(path, header, payload);
  if (const std::string* skip = find(header, {"HeaderSize"})) {
    payload.byte_skip = io::parse_int(path, "HeaderSize", *skip);
    if (payload.byte_skip < -1)
      fail(ErrorKind::format, path,
           "'HeaderSize' is " + std::to_string(payload.byte_skip) + ", expected -1 (data at the end) or 0 or more");
  }
  return {payload, grid};
}

Volume read_metaimage(const std::filesystem::path& path) {
  const io::Described d = io::describe_metaimage(path);
  return io::load_payload(d.payload, d.grid);
}

}  // namespace dasray
