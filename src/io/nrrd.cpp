// NRRD reader (teem.sourceforge.net/nrrd/format.html): 3D scalar volumes, raw or gzip,
// attached or detached (single file, "FORMAT MIN MAX STEP [subdim]" and "LIST [subdim]").
#include <map>
#include <optional>

#include "dasray/io.h"
#include "io/direction.h"
#include "io/header_text.h"
#include "io/payload.h"

namespace dasray {

namespace {

using io::fail;

struct NrrdHeader {
  std::map<std::string, std::string> fields;  // field name (lower case) -> description
  std::vector<std::string> list_names;        // the lines after "data file: LIST"
  std::uint64_t data_offset = 0;              // where attached data starts
};

std::string canonical_field(std::string name) {
  // NRRD0001-era spellings without the space.
  if (name == "datafile") return "data file";
  if (name == "lineskip") return "line skip";
  if (name == "byteskip") return "byte skip";
  return name;
}

void check_magic(const std::filesystem::path& path, const std::string& line) {
  const bool ok = line.size() == 8 && line.compare(0, 7, "NRRD000") == 0 && line[7] >= '1' && line[7] <= '5';
  if (!ok) fail(ErrorKind::format, path, "magic is " + io::quoted(line) + ", expected NRRD0001 to NRRD0005");
}

NrrdHeader read_header(const std::filesystem::path& path, std::ifstream& in) {
  io::HeaderLineReader reader(in, path);
  std::string line;
  if (!reader.next(line)) fail(ErrorKind::format, path, "file is empty, expected a NRRD header");
  check_magic(path, line);
  NrrdHeader header;
  // The header ends at the first empty line (attached data follows) or at the end of the file.
  while (reader.next(line) && !line.empty()) {
    if (line[0] == '#') continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos)
      fail(ErrorKind::format, path,
           "header line " + std::to_string(reader.line_number()) + " " + io::quoted(line) +
               " is not 'field: value', '<key>:=<value>' or a '#' comment");
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value pairs carry no geometry
    const std::string name = canonical_field(io::to_lower(io::trim(std::string_view(line).substr(0, colon))));
    const std::string value(io::trim(std::string_view(line).substr(colon + 1)));
    if (!header.fields.emplace(name, value).second)
      fail(ErrorKind::format, path, "field '" + name + "' appears twice, expected it at most once");
    const std::vector<std::string> words = io::split_words(value);
    if (name == "data file" && !words.empty() && words[0] == "LIST") {
      // In the LIST form every remaining line of the header names one data file.
      while (reader.next(line)) {
        const std::string_view name_line = io::trim(line);
        if (!name_line.empty()) header.list_names.emplace_back(name_line);
      }
      break;
    }
  }
  header.data_offset = reader.offset();
  return header;
}

const std::string* find(const NrrdHeader& header, const std::string& name) {
  const auto it = header.fields.find(name);
  return it == header.fields.end() ? nullptr : &it->second;
}

const std::string& require(const std::filesystem::path& path, const NrrdHeader& header, const std::string& name,
                           const std::string& expected) {
  const std::string* value = find(header, name);
  if (!value) fail(ErrorKind::format, path, "field '" + name + "' is missing, expected " + expected);
  return *value;
}

// "(1,0,0) (0,1,0) none": one entry per axis, nullopt for "none".
std::vector<std::optional<Vec3>> parse_vectors(const std::filesystem::path& path, const std::string& field,
                                               std::string_view text) {
  std::vector<std::optional<Vec3>> vectors;
  std::size_t i = 0;
  while (true) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    if (i >= text.size()) break;
    if (text.substr(i, 4) == "none") {
      vectors.emplace_back();
      i += 4;
      continue;
    }
    const std::size_t close = text.find(')', i);
    if (text[i] != '(' || close == std::string_view::npos)
      fail(ErrorKind::format, path, "'" + field + "' is " + io::quoted(text) + ", expected vectors like (1,0,0)");
    std::string inside(text.substr(i + 1, close - i - 1));
    for (char& c : inside)
      if (c == ',') c = ' ';
    const std::vector<double> v = io::parse_doubles(path, field, inside, 3);
    vectors.emplace_back(Vec3{v[0], v[1], v[2]});
    i = close + 1;
  }
  return vectors;
}

// Sign flips that take a vector in the header's space to our world, patient LPS.
Vec3 world_from_space_signs(const std::filesystem::path& path, const NrrdHeader& header) {
  if (const std::string* dimension = find(header, "space dimension")) {
    if (io::parse_int(path, "space dimension", *dimension) != 3)
      fail(ErrorKind::unsupported, path, "'space dimension' is " + io::quoted(*dimension) + ", expected 3");
  }
  const std::string* space = find(header, "space");
  if (!space) return {1, 1, 1};
  const std::string name = io::to_lower(*space);
  if (name == "left-posterior-superior" || name == "lps") return {1, 1, 1};
  if (name == "right-anterior-superior" || name == "ras") return {-1, -1, 1};
  if (name == "left-anterior-superior" || name == "las") return {1, -1, 1};
  // Non-anatomical spaces have no patient axes to map; take their coordinates as they are.
  if (name == "scanner-xyz" || name == "3d-right-handed" || name == "3d-left-handed") return {1, 1, 1};
  if (name.ends_with("-time") || name == "rast" || name == "last" || name == "lpst")
    fail(ErrorKind::unsupported, path, "'space' is " + io::quoted(*space) + ", expected a 3D space without time");
  fail(ErrorKind::format, path, "'space' is " + io::quoted(*space) + ", expected e.g. left-posterior-superior");
}

// Spacing, direction cosines and origin from "spacings" or "space directions"/"space origin".
void read_geometry(const std::filesystem::path& path, const NrrdHeader& header, io::GridInfo& grid) {
  const std::string* spacings = find(header, "spacings");
  const std::string* directions = find(header, "space directions");
  if (spacings && directions)
    fail(ErrorKind::format, path, "'spacings' and 'space directions' are both given, expected one of them");
  const Vec3 signs = world_from_space_signs(path, header);
  if (spacings) {
    const std::vector<double> s = io::parse_doubles(path, "spacings", *spacings, 3);
    grid.spacing_mm = {s[0], s[1], s[2]};
    io::check_spacing(path, "spacings", grid.spacing_mm);
  }
  if (directions) {
    const auto vectors = parse_vectors(path, "space directions", *directions);
    if (vectors.size() != 3)
      fail(ErrorKind::format, path,
           "'space directions' has " + std::to_string(vectors.size()) + " vectors, expected 3");
    for (int axis = 0; axis < 3; ++axis) {
      if (!vectors[static_cast<std::size_t>(axis)])
        fail(ErrorKind::format, path,
             std::string("'space directions' is 'none' for axis ") + "xyz"[axis] + ", expected a vector");
    }
    const io::GridAxes axes = io::grid_axes_from_columns(path, "space directions", mul(*vectors[0], signs),
                                                         mul(*vectors[1], signs), mul(*vectors[2], signs));
    grid.spacing_mm = axes.spacing_mm;
    grid.direction = axes.direction;
  }
  if (const std::string* origin = find(header, "space origin")) {
    const auto vectors = parse_vectors(path, "space origin", *origin);
    if (vectors.size() != 1 || !vectors[0])
      fail(ErrorKind::format, path, "'space origin' is " + io::quoted(*origin) + ", expected one vector like (0,0,0)");
    grid.origin_mm = mul(*vectors[0], signs);
  }
}

io::Encoding read_encoding(const std::filesystem::path& path, const NrrdHeader& header) {
  const std::string name = io::to_lower(require(path, header, "encoding", "raw or gzip"));
  if (name == "raw") return io::Encoding::raw;
  if (name == "gzip" || name == "gz") return io::Encoding::compressed;
  const bool known = name == "ascii" || name == "text" || name == "txt" || name == "hex" || name == "bzip2" || name == "bz2";
  fail(known ? ErrorKind::unsupported : ErrorKind::format, path,
       "'encoding' is " + io::quoted(name) + ", expected raw or gzip");
}

Endian read_endian(const std::filesystem::path& path, const NrrdHeader& header, ScalarType type) {
  const std::string* endian = find(header, "endian");
  if (!endian) {
    if (scalar_size(type) > 1)
      fail(ErrorKind::format, path,
           "field 'endian' is missing, expected little or big for " + std::string(scalar_name(type)) + " voxels");
    return Endian::little;
  }
  const std::string name = io::to_lower(*endian);
  if (name != "little" && name != "big")
    fail(ErrorKind::format, path, "'endian' is " + io::quoted(*endian) + ", expected little or big");
  return name == "big" ? Endian::big : Endian::little;
}

// The data files of a detached header, checked against the number the sizes call for.
std::vector<std::filesystem::path> data_files(const std::filesystem::path& path, const NrrdHeader& header, Dims dims) {
  const std::string* value = find(header, "data file");
  if (!value) return {path};
  io::DataFileList list = io::parse_data_file_list(path, "data file", *value, path.parent_path());
  if (list.is_list) {
    for (const std::string& name : header.list_names) list.files.push_back(io::resolve_data_path(path.parent_path(), name));
  }
  const std::int64_t expected = io::expected_file_count(path, "data file", dims, list.subdim);
  if (static_cast<std::int64_t>(list.files.size()) != expected)
    fail(ErrorKind::format, path,
         "'data file' names " + std::to_string(list.files.size()) + " files, expected " + std::to_string(expected) +
             " for sizes " + std::to_string(dims.x) + " " + std::to_string(dims.y) + " " + std::to_string(dims.z));
  return list.files;
}

std::int64_t read_skip(const std::filesystem::path& path, const NrrdHeader& header, const std::string& field,
                       std::int64_t lowest) {
  const std::string* value = find(header, field);
  if (!value) return 0;
  const std::int64_t skip = io::parse_int(path, field, *value);
  if (skip < lowest)
    fail(ErrorKind::format, path,
         "'" + field + "' is " + std::to_string(skip) + ", expected " + std::to_string(lowest) + " or more");
  return skip;
}

}  // namespace

io::Described io::describe_nrrd(const std::filesystem::path& path) {
  std::ifstream in = io::open_binary(path, "the NRRD file");
  const NrrdHeader header = read_header(path, in);
  in.close();

  const std::string& dimension = require(path, header, "dimension", "3");
  if (io::parse_int(path, "dimension", dimension) != 3)
    fail(ErrorKind::unsupported, path, "'dimension' is " + io::quoted(dimension) + ", expected 3");
  io::GridInfo grid;
  grid.type = io::parse_type_field(path, "type", require(path, header, "type", "a scalar type such as short"));
  grid.dims = io::parse_dims(path, "sizes", require(path, header, "sizes", "three sizes"));
  read_geometry(path, header, grid);

  io::Payload payload;
  payload.header = path;
  payload.encoding = read_encoding(path, header);
  payload.endian = read_endian(path, header, grid.type);
  payload.files = data_files(path, header, grid.dims);
  if (!find(header, "data file")) payload.first_file_offset = header.data_offset;
  payload.line_skip = read_skip(path, header, "line skip", 0);
  payload.byte_skip = read_skip(path, header, "byte skip", -1);
  payload.byte_skip_decompressed = true;  // teem skips decompressed bytes in gzip data
  return {payload, grid};
}

Volume read_nrrd(const std::filesystem::path& path) {
  const io::Described d = io::describe_nrrd(path);
  return io::load_payload(d.payload, d.grid);
}

}  // namespace dasray
