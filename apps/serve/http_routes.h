#pragma once
// HTTP routing without the network: a request target in, status + body out, so the token
// check, the file picker and the API answers can be tested directly.
#include <map>
#include <string>
#include <string_view>

namespace dasray::serve {

class ServerContext;

struct Target {
  std::string path;                          // percent-decoded
  std::map<std::string, std::string> query;  // percent-decoded, '+' as space
};
// Splits "/a/b?x=1&y=%2F" into path and query; a malformed escape stays as written.
Target parse_target(std::string_view target);

// Whether the request carries the access token (always true when none is required). The
// token travels as ?token=..., on the page, every API call and the WebSocket upgrade.
bool token_ok(const Target& target, const std::string& required_token);

struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

// GET routes: /, the embedded assets, /api/info, /api/scans, /api/open?path=. Refusals are
// JSON {"error": "..."} with 400, 403 or 404; nothing here throws.
Reply route(const std::string& method, const Target& target, ServerContext& ctx);

// Builds what /api/info keeps for the current scan (its presets), so the first page's answer
// does not wait for it; `dasray serve` calls it once the scan is loaded.
void warm_info(ServerContext& ctx);

}  // namespace dasray::serve
