// Reading a bench spec: every field is checked here, once, so a typo fails in the first
// second with one line naming the field instead of after ten minutes of rendering.
#include "bench_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <set>

#include "dasray/error.h"
#include "bench_assets.h"
#include "view_option.h"

namespace dasray::cli {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw Error(ErrorKind::format, where + ": " + what);
}

std::string type_name(const json& v) { return v.type_name(); }

double number(const json& v, const std::string& where, double lo, double hi) {
  if (!v.is_number()) fail(where, "expected a number, found " + type_name(v));
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) fail(where, "value " + v.dump() + " is outside " + json(lo).dump() + ".." + json(hi).dump());
  return x;
}

int integer(const json& v, const std::string& where, int lo, int hi) {
  if (!v.is_number_integer()) fail(where, "expected an integer, found " + v.dump());
  return static_cast<int>(number(v, where, lo, hi));
}

bool boolean(const json& v, const std::string& where) {
  if (!v.is_boolean()) fail(where, "expected true or false, found " + v.dump());
  return v.get<bool>();
}

std::string text(const json& v, const std::string& where) {
  if (!v.is_string()) fail(where, "expected a string, found " + type_name(v));
  return v.get<std::string>();
}

// Names become file names (images/<dataset>/<view>/<config>.png), so keep them tame.
std::string name_of(const json& object, const std::string& where) {
  if (!object.contains("name")) fail(where, "missing \"name\"");
  const std::string name = text(object["name"], where + ".name");
  if (name.empty()) fail(where + ".name", "must not be empty");
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
      fail(where + ".name", "'" + name + "' may only use letters, digits, '-', '_' and '.'");
  return name;
}

// Runs `parse`, turning a library argument error into a spec error at `where`.
template <typename F>
auto rethrown_at(const std::string& where, F&& parse) {
  try {
    return parse();
  } catch (const Error& e) {
    fail(where, e.what());
  }
}

using KeyApplier = std::function<void(const json&, RenderParams&, const std::string&)>;

// Spec key -> RenderParams field. The ranges are those of `dasray render`'s options.
const std::vector<std::pair<std::string, KeyApplier>>& config_keys() {
  static const std::vector<std::pair<std::string, KeyApplier>> keys = {
      {"mode", [](const json& v, RenderParams& p, const std::string& w) {
         p.mode = rethrown_at(w, [&] { return parse_render_mode(text(v, w)); });
       }},
      {"step", [](const json& v, RenderParams& p, const std::string& w) { p.step_voxels = number(v, w, 0.001, 64); }},
      {"filter", [](const json& v, RenderParams& p, const std::string& w) {
         p.filter = rethrown_at(w, [&] { return parse_filter(text(v, w)); });
       }},
      {"d1", [](const json& v, RenderParams& p, const std::string& w) { p.das.d1 = float(number(v, w, 0.001, 64)); }},
      {"d2", [](const json& v, RenderParams& p, const std::string& w) { p.das.d2 = float(number(v, w, 0.001, 64)); }},
      {"d_material",
       [](const json& v, RenderParams& p, const std::string& w) { p.das.d_material = float(number(v, w, 0, 64)); }},
      {"epsilon",
       [](const json& v, RenderParams& p, const std::string& w) { p.das.epsilon = float(number(v, w, 1e-6, 64)); }},
      {"max_iterations",
       [](const json& v, RenderParams& p, const std::string& w) { p.das.max_iterations = integer(v, w, 0, 64); }},
      {"das_rule", [](const json& v, RenderParams& p, const std::string& w) {
         p.das.rule = rethrown_at(w, [&] { return parse_das_rule(text(v, w), w); });
       }},
      {"das_tolerance",
       [](const json& v, RenderParams& p, const std::string& w) { p.das.tolerance = float(number(v, w, 1e-6, 1)); }},
      {"preintegrate", [](const json& v, RenderParams& p, const std::string& w) { p.preintegrate = boolean(v, w); }},
      {"step_gradient", [](const json& v, RenderParams& p, const std::string& w) {
         p.das.step_gradient = rethrown_at(w, [&] { return parse_filter(text(v, w)); });
       }},
      {"shade_from_table",
       [](const json& v, RenderParams& p, const std::string& w) { p.shade_from_table = boolean(v, w); }},
      {"enhance", [](const json& v, RenderParams& p, const std::string& w) { p.enhance = boolean(v, w); }},
      {"fuzzy_iterations",
       [](const json& v, RenderParams& p, const std::string& w) { p.fuzzy.iterations = integer(v, w, 0, 16); }},
      {"distance", [](const json& v, RenderParams& p, const std::string& w) {
         p.distance.fn = rethrown_at(w, [&] { return parse_distance_function(text(v, w)); });
       }},
      {"distance_k", [](const json& v, RenderParams& p, const std::string& w) { p.distance.k = number(v, w, 0, 1); }},
      {"distance_high",
       [](const json& v, RenderParams& p, const std::string& w) { p.distance.high = number(v, w, 0, 1); }},
      {"distance_low", [](const json& v, RenderParams& p, const std::string& w) { p.distance.low = number(v, w, 0, 1); }},
      {"early_termination",
       [](const json& v, RenderParams& p, const std::string& w) { p.early_termination = boolean(v, w); }},
      {"termination_opacity",
       [](const json& v, RenderParams& p, const std::string& w) { p.termination_opacity = number(v, w, 0.01, 1); }},
      {"jitter", [](const json& v, RenderParams& p, const std::string& w) { p.jitter = boolean(v, w); }},
      {"shading", [](const json& v, RenderParams& p, const std::string& w) { p.shading.enabled = boolean(v, w); }},
      {"isovalue", [](const json& v, RenderParams& p, const std::string& w) { p.isovalue = number(v, w, -1e30, 1e30); }},
      {"empty_space_skipping",
       [](const json& v, RenderParams& p, const std::string& w) { p.empty_space_skipping = boolean(v, w); }},
  };
  return keys;
}

std::string joined(const std::vector<std::string>& names) {
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

void reject_unknown_keys(const json& object, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [key, value] : object.items())
    if (!known.contains(key))
      fail(where, "unknown key \"" + key + "\", expected one of " +
                      joined(std::vector<std::string>(known.begin(), known.end())));
}

json object_at(const json& doc, const std::string& key, const std::string& where) {
  const json& v = doc.at(key);
  if (!v.is_object()) fail(where, "expected an object, found " + type_name(v));
  return v;
}

const json& array_at(const json& doc, const std::string& key, const std::string& where) {
  if (!doc.contains(key)) fail(where, "missing \"" + key + "\"");
  const json& v = doc.at(key);
  if (!v.is_array() || v.empty()) fail(where + "." + key, "expected a non-empty array");
  return v;
}

// Config objects: "name" plus any config key; `base` supplies the defaults.
BenchConfig parse_config(const json& object, RenderParams base, const std::string& where, bool named) {
  if (!object.is_object()) fail(where, "expected an object, found " + type_name(object));
  BenchConfig config;
  config.name = named ? name_of(object, where) : "reference";
  config.params = base;
  config.settings = json::object();
  for (const auto& [key, value] : object.items()) {
    if (key == "name" || key == "description") continue;
    const auto& keys = config_keys();
    const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.first == key; });
    if (it == keys.end())
      fail(where, "unknown key \"" + key + "\", expected name, description or one of " + joined(config_key_names()));
    it->second(value, config.params, where + "." + key);
    config.settings[key] = value;
  }
  return config;
}

std::filesystem::path resolve_path(const std::string& spelled, const std::filesystem::path& base_dir) {
  static const std::string kShared = "shared:";
  if (spelled.rfind(kShared, 0) == 0) {
    const std::filesystem::path shared = shared_data_dir(base_dir);
    return shared.empty() ? std::filesystem::path{} : shared / spelled.substr(kShared.size());
  }
  const std::filesystem::path path = spelled;
  return path.is_absolute() ? path : base_dir / path;
}

BenchDataset parse_dataset(const json& object, const std::filesystem::path& base_dir, const std::string& where) {
  if (!object.is_object()) fail(where, "expected an object, found " + type_name(object));
  reject_unknown_keys(object,
                      {"name", "path", "phantom", "phantom_size", "optional", "preset", "tf", "window", "level",
                       "isovalue", "table", "note"},
                      where);
  BenchDataset d;
  d.name = name_of(object, where);
  if (object.contains("path") == object.contains("phantom"))
    fail(where, "give exactly one of \"path\" and \"phantom\"");
  if (object.contains("path")) {
    const std::string spelled = text(object["path"], where + ".path");
    if (spelled.empty()) fail(where + ".path", "must not be empty");
    d.path = resolve_path(spelled, base_dir);
    d.spelled_path = spelled;
  } else {
    d.phantom = text(object["phantom"], where + ".phantom");
    if (d.phantom != "shepp-logan" && d.phantom != "marschner-lobb" && d.phantom != "sphere")
      fail(where + ".phantom", "'" + d.phantom + "': expected shepp-logan, marschner-lobb or sphere");
  }
  if (object.contains("phantom_size")) d.phantom_size = integer(object["phantom_size"], where + ".phantom_size", 2, 1024);
  if (object.contains("optional")) d.optional = boolean(object["optional"], where + ".optional");
  if (object.contains("preset")) d.tf.preset = text(object["preset"], where + ".preset");
  if (object.contains("tf")) d.tf.tf_file = resolve_path(text(object["tf"], where + ".tf"), base_dir).string();
  if (object.contains("window") != object.contains("level")) fail(where, "\"window\" and \"level\" go together");
  if (object.contains("window")) {
    d.tf.window = number(object["window"], where + ".window", 1e-9, 1e30);
    d.tf.level = number(object["level"], where + ".level", -1e30, 1e30);
  }
  if (object.contains("isovalue")) d.isovalue = number(object["isovalue"], where + ".isovalue", -1e30, 1e30);
  if (object.contains("table")) d.table = text(object["table"], where + ".table");
  if (object.contains("note")) d.note = text(object["note"], where + ".note");
  return d;
}

BenchView parse_view(const json& object, const std::string& where) {
  if (!object.is_object()) fail(where, "expected an object, found " + type_name(object));
  reject_unknown_keys(object, {"name", "view", "azimuth", "elevation", "zoom"}, where);
  BenchView v;
  v.name = name_of(object, where);
  if (object.contains("azimuth")) v.camera.azimuth_deg = number(object["azimuth"], where + ".azimuth", -360, 360);
  if (object.contains("elevation"))
    v.camera.elevation_deg = number(object["elevation"], where + ".elevation", -90, 90);
  if (object.contains("zoom")) v.camera.zoom = number(object["zoom"], where + ".zoom", 1e-3, 1e3);
  if (object.contains("view")) {
    const std::string preset = text(object["view"], where + ".view");
    rethrown_at(where + ".view", [&] { apply_view(preset, v.camera); return 0; });
  }
  return v;
}

template <typename T>
void require_unique_names(const std::vector<T>& items, const std::string& where) {
  std::set<std::string> seen;
  for (const T& item : items)
    if (!seen.insert(item.name).second) fail(where, "the name '" + item.name + "' appears twice");
}

}  // namespace

std::vector<std::string> config_key_names() {
  std::vector<std::string> names;
  for (const auto& [name, apply] : config_keys()) names.push_back(name);
  return names;
}

void apply_config_key(const std::string& key, const nlohmann::json& value, RenderParams& params,
                      const std::string& where) {
  const json object = {{key, value}};
  params = parse_config(object, params, where, false).params;
}

std::filesystem::path shared_data_dir(const std::filesystem::path& start) {
  const char* from_env = std::getenv("DASRAY_SHARED_DATA");
  if (from_env && *from_env) return from_env;
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::absolute(start, ec);
  for (; !dir.empty(); dir = dir.parent_path()) {
    if (std::filesystem::is_directory(dir / "shared" / "data", ec)) return dir / "shared" / "data";
    if (dir == dir.parent_path()) break;
  }
  return {};
}

BenchSpec parse_bench_spec(const nlohmann::json& doc, const std::filesystem::path& base_dir,
                           const std::string& source) {
  if (!doc.is_object()) fail(source, "expected a JSON object at the top level");
  reject_unknown_keys(doc,
                      {"description", "repeats", "warmup", "width", "height", "threads", "difference_gain",
                       "datasets", "views", "reference", "configs"},
                      source);
  BenchSpec spec;
  if (doc.contains("repeats")) spec.repeats = integer(doc["repeats"], source + ": repeats", 1, 1000);
  if (doc.contains("warmup")) spec.warmup = integer(doc["warmup"], source + ": warmup", 0, 100);
  if (doc.contains("width")) spec.width = integer(doc["width"], source + ": width", 1, 16384);
  if (doc.contains("height")) spec.height = integer(doc["height"], source + ": height", 1, 16384);
  if (doc.contains("threads")) spec.threads = integer(doc["threads"], source + ": threads", 0, 1024);
  if (doc.contains("difference_gain"))
    spec.difference_gain = number(doc["difference_gain"], source + ": difference_gain", 1e-3, 1e6);

  const json& datasets = array_at(doc, "datasets", source);
  for (std::size_t i = 0; i < datasets.size(); ++i)
    spec.datasets.push_back(parse_dataset(datasets[i], base_dir, source + ": datasets[" + std::to_string(i) + "]"));
  if (doc.contains("views")) {
    const json& views = array_at(doc, "views", source);
    for (std::size_t i = 0; i < views.size(); ++i)
      spec.views.push_back(parse_view(views[i], source + ": views[" + std::to_string(i) + "]"));
  } else {
    spec.views.push_back(BenchView{"default", CameraParams{}});
  }

  // The ground truth: fixed step 0.1 voxel, trilinear, every sample composited.
  RenderParams reference;
  reference.mode = RenderMode::fixed;
  reference.step_voxels = 0.1;
  reference.early_termination = false;
  spec.reference = doc.contains("reference")
                       ? parse_config(object_at(doc, "reference", source + ": reference"), reference,
                                      source + ": reference", false)
                       : BenchConfig{"reference", reference, json::object()};
  const json& configs = array_at(doc, "configs", source);
  for (std::size_t i = 0; i < configs.size(); ++i)
    spec.configs.push_back(parse_config(configs[i], RenderParams{}, source + ": configs[" + std::to_string(i) + "]", true));
  for (const BenchConfig& c : spec.configs)
    if (c.name == "reference") fail(source + ": configs", "the name 'reference' is kept for the reference render");

  require_unique_names(spec.datasets, source + ": datasets");
  require_unique_names(spec.views, source + ": views");
  require_unique_names(spec.configs, source + ": configs");
  return spec;
}

BenchSpec load_bench_spec(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::io, path.string() + ": cannot open the bench spec");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(ErrorKind::format, path.string() + ": not valid JSON (" + e.what() + ")");
  }
  BenchSpec spec = parse_bench_spec(doc, path.parent_path().empty() ? "." : path.parent_path(), path.string());
  spec.file = path;
  return spec;
}

BenchSpec default_bench_spec() {
  // Phantoms only, so the base folder does not matter.
  return parse_bench_spec(json::parse(kDefaultBenchSpec), ".", "built-in bench/specs/default.json");
}

}  // namespace dasray::cli
