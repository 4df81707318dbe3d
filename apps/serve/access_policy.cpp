#include "access_policy.h"

#include <algorithm>
#include <cctype>

#include <boost/asio/ip/address.hpp>

namespace dasray::serve {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct HostPort {
  std::string name;  // lower case; an IPv6 literal keeps its brackets off: "::1"
  std::optional<unsigned> port;
  bool valid = false;
};

// "name", "name:port", "[v6]" or "[v6]:port".
HostPort split_host(std::string_view h) {
  HostPort out;
  std::string_view port_text;
  if (!h.empty() && h.front() == '[') {
    const std::size_t close = h.find(']');
    if (close == std::string_view::npos) return out;
    out.name = lower(h.substr(1, close - 1));
    const std::string_view rest = h.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':') return out;
      port_text = rest.substr(1);
      if (port_text.empty()) return out;
    }
  } else {
    const std::size_t colon = h.find(':');
    out.name = lower(h.substr(0, colon));
    if (colon != std::string_view::npos) {
      port_text = h.substr(colon + 1);
      if (port_text.empty()) return out;
    }
  }
  if (out.name.empty()) return out;
  if (!port_text.empty()) {
    if (port_text.size() > 5 || !std::all_of(port_text.begin(), port_text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return out;
    out.port = static_cast<unsigned>(std::stoul(std::string(port_text)));
  }
  out.valid = true;
  return out;
}

bool is_ip_literal(const std::string& name) {
  boost::system::error_code ec;
  boost::asio::ip::make_address(name, ec);
  return !ec;
}

bool is_wildcard(const std::string& address) { return address == "0.0.0.0" || address == "::"; }

AccessDecision refuse(std::string reason) { return {false, std::move(reason)}; }

}  // namespace

AccessDecision check_access(const AccessPolicy& policy, std::string_view host_header,
                            std::optional<std::string_view> origin, FetchMetadata fetch) {
  if (host_header.empty()) return refuse("no Host header");
  const HostPort host = split_host(host_header);
  if (!host.valid) return refuse("malformed Host '" + std::string(host_header) + "'");
  // No port means 80: a page on another port of this machine is another origin.
  if (host.port.value_or(80) != policy.port)
    return refuse("Host '" + std::string(host_header) + "' names another port (this server is on " +
                  std::to_string(policy.port) + ")");
  const bool named = host.name == lower(policy.bound_address) || host.name == "localhost" ||
                     std::any_of(policy.allowed_hosts.begin(), policy.allowed_hosts.end(),
                                 [&](const std::string& a) { return lower(a) == host.name; }) ||
                     // Bound to every interface: any address of the machine, but no other name
                     // (rebinding needs a name; an address literal cannot be rebound).
                     (is_wildcard(policy.bound_address) && is_ip_literal(host.name));
  if (!named)
    return refuse("Host '" + std::string(host_header) +
                  "' is not this server's address (DNS rebinding?); name it with --allow-host if it is yours");
  if (fetch.site) {
    const std::string site = lower(*fetch.site);
    const bool navigation = fetch.mode && lower(*fetch.mode) == "navigate";
    if ((site == "cross-site" || site == "same-site") && !navigation)
      return refuse("a " + site + " page's sub-resource request (Sec-Fetch-Site: " + std::string(*fetch.site) + ")");
  }
  if (!origin) return {};
  const std::string own = "http://" + lower(host_header);
  if (lower(*origin) != own)
    return refuse("Origin '" + std::string(*origin) + "' is not this server's (" + own + ")");
  return {};
}

bool constant_time_equal(std::string_view given, std::string_view expected) {
  // The length is not a secret (the token's is fixed); its bytes are.
  unsigned diff = given.size() == expected.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const char g = i < given.size() ? given[i] : '\0';
    diff |= static_cast<unsigned char>(g ^ expected[i]);
  }
  return diff == 0;
}

}  // namespace dasray::serve
