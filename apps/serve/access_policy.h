#pragma once
// Who may talk to the viewer (issue 14). A web page the user opens in the same browser can
// reach a server on loopback: it may open a WebSocket to it (browsers do not apply the
// same-origin policy to WebSockets) and, through DNS rebinding (a name of the attacker's that
// first resolves to their site, then to 127.0.0.1), read its HTTP routes as if same-origin.
// Two header checks stop both, as Jupyter does:
//  - Host must name this server: the bound address, localhost, or a name given with
//    --allow-host (a rebinding page sends its own name as Host);
//  - Origin, when present (every browser request that could read a reply cross-origin carries
//    one, WebSocket upgrades always), must be this server's own origin, http://<Host>.
// A request without Origin (curl, scripts, the tests' own client) passes: it is not a web page
// acting on the user's behalf. Off loopback the access token is required on top of this.
// A browser sends no Origin on a plain GET of an image or script (an <img> of another site's
// page naming /api/first.jpg), so a third check reads the Fetch Metadata browsers send on
// every request: a sub-resource request from another site's page (Sec-Fetch-Site cross-site or
// same-site, e.g. a page of another port of localhost) is refused; a navigation (a link to
// the viewer) is not, since the page it opens is the user's own.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dasray::serve {

struct AccessPolicy {
  std::string bound_address;              // as bound: "127.0.0.1", "::1", "0.0.0.0", "10.0.0.5"
  unsigned short port = 0;                // the port actually bound
  std::vector<std::string> allowed_hosts; // --allow-host names (no port), compared case-blind
};

// The request's Sec-Fetch-Site and Sec-Fetch-Mode headers (nullopt when absent: older
// browsers and non-browser clients send none).
struct FetchMetadata {
  std::optional<std::string_view> site, mode;
};

struct AccessDecision {
  bool allowed = true;
  std::string reason;  // one line, set when refused
};

// The decision for one request, from its Host header (empty when absent), Origin header
// (nullopt when absent) and Fetch Metadata. Pure: no I/O, no state.
AccessDecision check_access(const AccessPolicy& policy, std::string_view host_header,
                            std::optional<std::string_view> origin, FetchMetadata fetch = {});

// Equality that looks at every byte of `expected` whatever differs (no early exit whose
// timing would tell an attacker how much of a guessed token was right).
bool constant_time_equal(std::string_view given, std::string_view expected);

}  // namespace dasray::serve
