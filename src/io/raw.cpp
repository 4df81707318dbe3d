#include <limits>
#include <nlohmann/json.hpp>

#include "dasray/io.h"
#include "io/direction.h"
#include "io/header_text.h"
#include "io/payload.h"

namespace dasray {

namespace {

using nlohmann::json;

std::int64_t json_int(const std::filesystem::path& file, std::string_view field, const json& value) {
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    io::fail(ErrorKind::format, file, io::quoted(field) + " value " + value.dump() + " overflows a 64-bit integer");
  if (!value.is_number_integer())
    io::fail(ErrorKind::format, file, io::quoted(field) + " value " + io::quoted(value.dump()) + " is not an integer");
  return value.get<std::int64_t>();
}

Vec3 json_vec3(const std::filesystem::path& file, std::string_view field, const json& value) {
  if (!value.is_array() || value.size() != 3)
    io::fail(ErrorKind::format, file, io::quoted(field) + " is " + io::quoted(value.dump()) + ", expected 3 numbers");
  Vec3 v;
  for (int axis = 0; axis < 3; ++axis) {
    const json& item = value[static_cast<std::size_t>(axis)];
    if (!item.is_number())
      io::fail(ErrorKind::format, file, io::quoted(field) + " value " + io::quoted(item.dump()) + " is not a number");
    v[axis] = item.get<double>();
  }
  return v;
}

json parse_json_file(const std::filesystem::path& json_path) {
  std::ifstream in = io::open_binary(json_path, "the raw sidecar");
  try {
    return json::parse(in);
  } catch (const json::exception& error) {
    // parse_error, and also out_of_range for numbers such as 1e400 (found by fuzz_raw_sidecar).
    io::fail(ErrorKind::format, json_path, std::string("is not valid JSON (") + error.what() + ")");
  }
}

}  // namespace

Volume read_raw(const std::filesystem::path& path, const RawLayout& layout) {
  if (layout.header_bytes > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    io::fail(ErrorKind::argument, path, "header_bytes " + std::to_string(layout.header_bytes) + " is larger than any file");
  io::Payload payload;
  payload.header = path;
  payload.files = {path};
  payload.byte_skip = static_cast<std::int64_t>(layout.header_bytes);
  payload.endian = layout.endian;
  return io::load_payload(payload, {layout.dims, layout.type, layout.spacing_mm, layout.origin_mm, layout.direction});
}

RawLayout read_raw_sidecar(const std::filesystem::path& json_path) {
  const json doc = parse_json_file(json_path);
  if (!doc.is_object()) io::fail(ErrorKind::format, json_path, "is " + io::quoted(doc.dump()) + ", expected a JSON object");
  RawLayout layout;

  if (!doc.contains("dims")) io::fail(ErrorKind::format, json_path, "'dims' is missing, expected [x, y, z]");
  const json& dims = doc["dims"];
  if (!dims.is_array() || dims.size() != 3)
    io::fail(ErrorKind::format, json_path, "'dims' is " + io::quoted(dims.dump()) + ", expected 3 positive integers");
  std::int64_t d[3];
  for (int axis = 0; axis < 3; ++axis) {
    d[axis] = json_int(json_path, "dims", dims[static_cast<std::size_t>(axis)]);
    if (d[axis] <= 0)
      io::fail(ErrorKind::format, json_path,
               "'dims' value " + std::to_string(d[axis]) + " on axis " + "xyz"[axis] + ", expected a positive integer");
  }
  layout.dims = {d[0], d[1], d[2]};

  if (!doc.contains("type") || !doc["type"].is_string())
    io::fail(ErrorKind::format, json_path, "'type' is missing or not a string, expected e.g. \"int16\"");
  const std::string type = doc["type"].get<std::string>();
  layout.type = io::parse_type_field(json_path, "type", type);

  if (doc.contains("spacing")) {
    layout.spacing_mm = json_vec3(json_path, "spacing", doc["spacing"]);
    io::check_spacing(json_path, "spacing", layout.spacing_mm);
  }
  if (doc.contains("origin")) layout.origin_mm = json_vec3(json_path, "origin", doc["origin"]);
  if (doc.contains("direction")) {
    // Three column vectors: where index axes x, y and z point in patient LPS.
    const json& dir = doc["direction"];
    if (!dir.is_array() || dir.size() != 3)
      io::fail(ErrorKind::format, json_path, "'direction' is " + io::quoted(dir.dump()) + ", expected [[x],[y],[z]] axis vectors");
    layout.direction = io::grid_axes_from_columns(json_path, "direction", json_vec3(json_path, "direction", dir[0]),
                                                  json_vec3(json_path, "direction", dir[1]),
                                                  json_vec3(json_path, "direction", dir[2]))
                           .direction;
  }
  if (doc.contains("endian")) {
    const json& endian = doc["endian"];
    const std::string name = endian.is_string() ? io::to_lower(endian.get<std::string>()) : endian.dump();
    if (name != "little" && name != "big")
      io::fail(ErrorKind::format, json_path, "'endian' is " + io::quoted(name) + ", expected \"little\" or \"big\"");
    layout.endian = name == "big" ? Endian::big : Endian::little;
  }
  if (doc.contains("header_bytes")) {
    const std::int64_t skip = json_int(json_path, "header_bytes", doc["header_bytes"]);
    if (skip < 0)
      io::fail(ErrorKind::format, json_path, "'header_bytes' is " + std::to_string(skip) + ", expected 0 or more");
    layout.header_bytes = static_cast<std::uint64_t>(skip);
  }
  return layout;
}

}  // namespace dasray
