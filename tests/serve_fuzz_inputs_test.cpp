// The protocol fuzzer's seeds and kept inputs (fuzz/corpus/protocol, fuzz/regressions/protocol)
// replayed without the fuzzer: each message is parsed or refused with a dasray::Error (never
// another exception or a crash), and a file-picker path that is accepted stays under the root.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dasray/error.h"
#include "dasray/phantom.h"
#include "path_safety.h"
#include "protocol.h"

namespace fs = std::filesystem;
using namespace dasray;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(ProtocolFuzzInputs, EveryKeptInputIsParsedOrRefusedAndPathsStayInside) {
  const fs::path root = fs::temp_directory_path() / "dasray_protocol_inputs_root";
  fs::create_directories(root / "sub");
  std::ofstream(root / "sub" / "scan.nii") << "x";
  std::error_code ec;
  fs::create_symlink("/etc", root / "out", ec);
  const Volume volume = make_phantom("sphere", 8);
  const fs::path canonical_root = fs::canonical(root);
  int checked = 0, parsed = 0;
  for (const char* folder : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(DASRAY_SOURCE_DIR) / "fuzz" / folder / "protocol";
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().filename() == "NOTES.txt") continue;  // notes, not an input
      ++checked;
      try {
        const serve::ClientMessage m = serve::parse_client_message(slurp(entry.path()));
        ++parsed;
        if (m.type == "open") {
          try {
            const fs::path p = serve::resolve_under_root(root, m.open.path);
            EXPECT_EQ(std::mismatch(canonical_root.begin(), canonical_root.end(), p.begin(), p.end()).first,
                      canonical_root.end())
                << entry.path() << " resolved to " << p;
          } catch (const Error&) {
          }
        } else {
          (void)serve::render_params_for(m.view);
          (void)serve::transfer_function_for(m.view, volume, "");
        }
      } catch (const Error&) {
      }
    }
  }
  fs::remove_all(root);
  EXPECT_GT(checked, 5) << "fuzz/corpus/protocol is missing";
  EXPECT_GT(parsed, 0);
}
