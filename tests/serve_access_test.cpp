// The viewer's Host/Origin checks and the token comparison (issue 14): a foreign page is
// refused, a non-browser client and the server's own page are let in, a rebinding name is
// refused unless --allow-host names it.
#include <gtest/gtest.h>

#include "access_policy.h"
#include "http_routes.h"

using namespace dasray::serve;

namespace {

AccessPolicy loopback(unsigned short port = 8080) { return {"127.0.0.1", port, {}}; }

}  // namespace

TEST(Access, ForeignOriginIsRefused) {
  const AccessDecision d = check_access(loopback(), "127.0.0.1:8080", "http://evil.example");
  EXPECT_FALSE(d.allowed);
  EXPECT_NE(d.reason.find("evil.example"), std::string::npos) << d.reason;
  // Near misses of the own origin: another port, another scheme, a suffix, "null".
  for (const char* o : {"http://127.0.0.1:8081", "https://127.0.0.1:8080", "http://127.0.0.1:8080.evil.example",
                        "http://127.0.0.1", "null", ""})
    EXPECT_FALSE(check_access(loopback(), "127.0.0.1:8080", std::string_view(o)).allowed) << o;
}

TEST(Access, NoOriginIsAcceptedOnLoopback) {
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", std::nullopt).allowed);
  EXPECT_TRUE(check_access(loopback(), "localhost:8080", std::nullopt).allowed);
  EXPECT_TRUE(check_access({"::1", 9000, {}}, "[::1]:9000", std::nullopt).allowed);
}

TEST(Access, OwnOriginIsAccepted) {
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", "http://127.0.0.1:8080").allowed);
  EXPECT_TRUE(check_access(loopback(), "LocalHost:8080", "http://localhost:8080").allowed);
  EXPECT_TRUE(check_access({"::1", 9000, {}}, "[::1]:9000", "http://[::1]:9000").allowed);
  EXPECT_TRUE(check_access(loopback(80), "127.0.0.1", "http://127.0.0.1").allowed);
}

TEST(Access, WrongHostIsRefused) {
  for (const char* h : {"evil.example:8080", "evil.example", "127.0.0.1:8081", "127.0.0.1", "localhost.evil.example:8080",
                        "127.0.0.2:8080", "", "127.0.0.1:", "127.0.0.1:80a", "[::1", "127.0.0.1:808080"}) {
    const AccessDecision d = check_access(loopback(), h, std::nullopt);
    EXPECT_FALSE(d.allowed) << h;
    EXPECT_FALSE(d.reason.empty()) << h;
  }
  // A rebinding page's own origin matches its Host, so the Host check alone must stop it.
  EXPECT_FALSE(check_access(loopback(), "evil.example:8080", "http://evil.example:8080").allowed);
}

TEST(Access, AllowHostLetsANamedHostIn) {
  const AccessPolicy named{"127.0.0.1", 8080, {"viewer.lan"}};
  EXPECT_TRUE(check_access(named, "viewer.lan:8080", std::nullopt).allowed);
  EXPECT_TRUE(check_access(named, "Viewer.LAN:8080", "http://viewer.lan:8080").allowed);
  EXPECT_FALSE(check_access(named, "viewer.lan:8080", "http://evil.example").allowed);
  EXPECT_FALSE(check_access(named, "other.lan:8080", std::nullopt).allowed);
  EXPECT_FALSE(check_access(loopback(), "viewer.lan:8080", std::nullopt).allowed);
}

TEST(Access, WildcardBindTakesAddressesButNotNames) {
  const AccessPolicy any{"0.0.0.0", 8080, {}};
  EXPECT_TRUE(check_access(any, "192.168.1.20:8080", "http://192.168.1.20:8080").allowed);
  EXPECT_FALSE(check_access(any, "evil.example:8080", std::nullopt).allowed);
}

TEST(Access, TokenComparisonFailsOnAOneCharacterChangeAnywhere) {
  const std::string token = "0123456789abcdef0123456789abcdef";
  EXPECT_TRUE(constant_time_equal(token, token));
  for (std::size_t i = 0; i < token.size(); ++i) {
    std::string wrong = token;
    wrong[i] = wrong[i] == 'x' ? 'y' : 'x';
    EXPECT_FALSE(constant_time_equal(wrong, token)) << "changed at " << i;
    EXPECT_FALSE(token_ok(parse_target("/?token=" + wrong), token)) << "changed at " << i;
  }
  EXPECT_FALSE(constant_time_equal(token.substr(0, 31), token));
  EXPECT_FALSE(constant_time_equal(token + "0", token));
  EXPECT_FALSE(constant_time_equal("", token));
  EXPECT_FALSE(token_ok(parse_target("/"), token));
  EXPECT_TRUE(token_ok(parse_target("/api/info?token=" + token), token));
  EXPECT_TRUE(token_ok(parse_target("/"), ""));  // loopback: none required
}

// An <img> or <script> of another site's page sends no Origin: the Fetch Metadata refuses it
// (another port of localhost is "same-site", another origin all the same); the server's own
// page, a typed address and a link followed to the viewer pass, and so do clients sending none.
TEST(Access, AnotherSitesSubresourceRequestIsRefused) {
  for (const char* site : {"cross-site", "same-site", "Cross-Site"})
    for (const char* mode : {"no-cors", "cors", "websocket"}) {
      const AccessDecision d = check_access(loopback(), "127.0.0.1:8080", std::nullopt, {site, mode});
      EXPECT_FALSE(d.allowed) << site << " " << mode;
      EXPECT_NE(d.reason.find("Sec-Fetch-Site"), std::string::npos) << d.reason;
    }
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", std::nullopt, {"cross-site", "navigate"}).allowed);
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", std::nullopt, {"same-origin", "no-cors"}).allowed);
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", std::nullopt, {"none", "navigate"}).allowed);
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", "http://127.0.0.1:8080", {"same-origin", "cors"}).allowed);
  EXPECT_TRUE(check_access(loopback(), "127.0.0.1:8080", std::nullopt, {std::nullopt, "no-cors"}).allowed);
  // The Host check still comes first.
  EXPECT_FALSE(check_access(loopback(), "evil.example:8080", std::nullopt, {"same-origin", "no-cors"}).allowed);
}
