// libFuzzer harness: the viewer's protocol (issue 14), everything a network client controls
// before a render starts. The input is one WebSocket text message: parse_client_message, then
// for a view the render parameters and transfer function it names (on a small volume), for an
// open the file-picker path resolved under a root holding a symlink that points out of it. The
// same bytes also go through the HTTP side: parse_target + token_ok as a request target, and
// check_access with the first line as Host and the rest as Origin.
#include <algorithm>
#include <filesystem>
#include <string>
#include <string_view>

#include "access_policy.h"
#include "dasray/error.h"
#include "dasray/phantom.h"
#include "fuzz_common.h"
#include "http_routes.h"
#include "path_safety.h"
#include "protocol.h"

namespace {

namespace fs = std::filesystem;

// A root with one scan and an escaping symlink, made once per process.
const fs::path& picker_root() {
  static const dasray::fuzz::TempFile scratch("root");
  static const fs::path root = [] {
    const fs::path r = scratch.path();
    fs::create_directories(r / "sub");
    const std::uint8_t bytes[] = {0};
    dasray::fuzz::TempFile::write(r / "sub" / "scan.nii", bytes, 1);
    std::error_code ec;
    fs::create_symlink("/etc", r / "out", ec);
    return r;
  }();
  return root;
}

void check_path_stays_inside(const std::string& relative) {
  const fs::path& root = picker_root();
  try {
    const fs::path resolved = dasray::serve::resolve_under_root(root, relative);
    // Whatever was accepted must lie under the canonical root: anything else is a finding.
    const fs::path canonical_root = fs::weakly_canonical(root);
    const auto [r, p] = std::mismatch(canonical_root.begin(), canonical_root.end(), resolved.begin(), resolved.end());
    if (r != canonical_root.end()) __builtin_trap();
  } catch (const dasray::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dasray::Volume volume = dasray::make_phantom("sphere", 8);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dasray::serve::ClientMessage m = dasray::serve::parse_client_message(text);
    if (m.type == "open") {
      check_path_stays_inside(m.open.path);
    } else {
      (void)dasray::serve::render_params_for(m.view, volume);  // with the orbit centre's fit
      (void)dasray::serve::transfer_function_for(m.view, volume, "");
    }
  } catch (const dasray::Error&) {
  }

  const dasray::serve::Target target = dasray::serve::parse_target(text);
  (void)dasray::serve::token_ok(target, "0123456789abcdef0123456789abcdef");
  const std::string_view all(text);
  const std::size_t newline = all.find('\n');
  const dasray::serve::AccessPolicy policy{"127.0.0.1", 8080, {"viewer.test"}};
  (void)dasray::serve::check_access(policy, all.substr(0, newline),
                                    newline == std::string_view::npos ? std::nullopt
                                                                      : std::optional(all.substr(newline + 1)));
  return 0;
}
