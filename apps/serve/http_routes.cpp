#include "http_routes.h"

#include <mutex>

#include <nlohmann/json.hpp>

#include "access_policy.h"
#include "assets.h"
#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/transfer_function.h"
#include "dasray/volume_property.h"
#include "path_safety.h"
#include "protocol.h"
#include "server_context.h"

namespace dasray::serve {
namespace {

using nlohmann::json;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string decode(std::string_view s, bool plus_is_space) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex_value(s[i + 1]) >= 0 &&
        hex_value(s[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex_value(s[i + 1]) * 16 + hex_value(s[i + 2])));
      i += 2;
    } else {
      out.push_back(plus_is_space && s[i] == '+' ? ' ' : s[i]);
    }
  }
  return out;
}

Reply json_reply(int status, const json& body) { return {status, "application/json", body.dump()}; }
Reply refuse(int status, const std::string& message) { return json_reply(status, {{"error", message}}); }

json preset_json(const std::string& name, const TransferFunction& tf) {
  json points = json::array(), gradient = json::array();
  for (const TfPoint& p : tf.points()) points.push_back({p.value, p.color.r, p.color.g, p.color.b, p.color.a});
  for (const GradientOpacityPoint& g : tf.gradient_opacity()) gradient.push_back({g.magnitude, g.opacity});
  return {{"name", name}, {"lo", tf.value_lo()}, {"hi", tf.value_hi()}, {"points", points}, {"gradient_opacity", gradient}};
}

// The TF presets, then the clinical set (Slicer's; "group" CT/MR/other, with the blend mode the
// page switches to and whether it shades).
json presets_json(const Volume& volume) {
  json list = json::array();
  for (const std::string& name : preset_names()) list.push_back(preset_json(name, make_preset(name, volume)));
  for (const VolumeProperty& p : clinical_presets().presets) {
    json j = preset_json(p.name, p.tf);
    const std::string group = p.name.rfind("CT-", 0) == 0 ? "clinical CT" : p.name.rfind("MR-", 0) == 0 ? "clinical MR" : "clinical other";
    j.update({{"group", group}, {"clinical", true}, {"mode", std::string(render_mode_name(p.mode))},
              {"shaded", p.shading.enabled}});
    list.push_back(j);
  }
  return list;
}

// The presets of the scan being viewed, built once per scan: the percentile ones read the
// whole volume's histogram, and /api/info is on the way to the first picture.
json presets_of(const LoadedScan& scan) {
  static std::mutex mutex;
  static int id = -1;
  static json cached;
  std::lock_guard lock(mutex);
  if (id != scan.id) {
    cached = presets_json(scan.volume);
    id = scan.id;
  }
  return cached;
}

Reply info(ServerContext& ctx) {
  const auto scan = ctx.store().current();
  json j = protocol_info(ctx.options().view_defaults);
  j.update({{"scan", scan ? scan_info(*scan) : json(nullptr)},
            {"presets", scan ? presets_of(*scan) : json::array()},
            {"file_picker", ctx.options().root.has_value()}});
  j.update(ctx.load_state());
  return json_reply(200, j);
}

Reply scans(ServerContext& ctx) {
  if (!ctx.options().root) return refuse(404, "no --root was given: the file picker is off");
  json list = json::array();
  for (const ScanEntry& e : list_scans(*ctx.options().root))
    list.push_back({{"path", e.path}, {"kind", e.kind}, {"bytes", e.bytes}});
  return json_reply(200, {{"scans", list}});
}

}  // namespace

void warm_info(ServerContext& ctx) {
  if (const auto scan = ctx.store().current()) presets_of(*scan);
}

Target parse_target(std::string_view target) {
  Target t;
  const std::size_t q = target.find('?');
  t.path = decode(target.substr(0, q), false);
  if (q == std::string_view::npos) return t;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (!pair.empty())
      t.query[decode(pair.substr(0, eq), true)] = eq == std::string_view::npos ? "" : decode(pair.substr(eq + 1), true);
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return t;
}

bool token_ok(const Target& target, const std::string& required_token) {
  if (required_token.empty()) return true;
  const auto it = target.query.find("token");
  return it != target.query.end() && constant_time_equal(it->second, required_token);
}

Reply route(const std::string& method, const Target& target, ServerContext& ctx) {
  // The page's scripts and stylesheet need no token: the module imports inside app.js cannot
  // carry it (the page could not start off loopback), and they are the binary's own files, the
  // same for everyone, with nothing of a scan in them. The page itself and the API still do.
  const Asset* code = target.path == "/" || target.path == "/index.html" ? nullptr : find_asset(target.path);
  if (code && (method == "GET" || method == "HEAD")) return {200, std::string(code->content_type), std::string(code->bytes)};
  if (!token_ok(target, ctx.options().token))
    return refuse(403, "missing or wrong access token: open the URL the server printed (it ends in ?token=...)");
  if (method != "GET" && method != "HEAD") return refuse(405, "only GET is served");
  try {
    if (target.path == "/api/info") return info(ctx);
    if (target.path == "/api/scans") return scans(ctx);
    if (target.path == "/api/open") {
      const auto it = target.query.find("path");
      if (it == target.query.end()) return refuse(400, "/api/open needs ?path=");
      const auto as = target.query.find("as");
      const bool labels = as != target.query.end() && as->second == "labels";
      if (as != target.query.end() && !labels && as->second != "scan")
        return refuse(400, "/api/open 'as': expected scan or labels");
      if (labels) ctx.open_labels(it->second);
      else ctx.open(it->second);
      return json_reply(202, {{"loading", it->second}, {"as", labels ? "labels" : "scan"}});
    }
  } catch (const Error& e) {
    return refuse(400, e.what());
  }
  const Asset* asset = find_asset(target.path == "/" ? "/index.html" : target.path);
  if (!asset) return refuse(404, "no such page: " + target.path);
  return {200, std::string(asset->content_type), std::string(asset->bytes)};
}

}  // namespace dasray::serve
