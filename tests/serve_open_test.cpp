// The file picker's load path (ServerContext::open), which no other test reached: a scan under
// --root is read on the loader thread and becomes the current scan; a file that is not a volume
// leaves a load_error naming it and the old scan in place; a missing file is refused at once.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/phantom.h"
#include "server_context.h"
#include "test_support.h"

using namespace dasray;
using namespace dasray::serve;
namespace fs = std::filesystem;

namespace {

// Polls load_state() until nothing is loading (at most 60 s).
nlohmann::json wait_loaded(ServerContext& ctx) {
  for (int i = 0; i < 6000; ++i) {
    const nlohmann::json s = ctx.load_state();
    if (s["loading"].is_null()) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ADD_FAILURE() << "the load did not finish";
  return ctx.load_state();
}

}  // namespace

TEST(ServerOpen, LoadsAScanUnderRootAndReportsAFailedOne) {
  const fs::path root = test::temp_dir() / "open_root";
  fs::create_directories(root);
  write_nrrd(root / "sphere.nrrd", make_phantom("sphere", 24));
  std::ofstream(root / "broken.nrrd") << "NRRD0004\nnot a header\n";

  ServerOptions options;
  options.root = root;
  ServerContext ctx(options);
  EXPECT_EQ(ctx.store().current(), nullptr);

  ctx.open("sphere.nrrd");
  const nlohmann::json done = wait_loaded(ctx);
  EXPECT_TRUE(done["load_error"].is_null()) << done.dump();
  const auto scan = ctx.store().current();
  ASSERT_NE(scan, nullptr);
  EXPECT_EQ(scan->name, "sphere.nrrd");
  EXPECT_EQ(scan->volume.dims().x, 24);
  const int first_id = scan->id;

  ctx.open("broken.nrrd");
  const nlohmann::json failed = wait_loaded(ctx);
  ASSERT_TRUE(failed["load_error"].is_string()) << failed.dump();
  EXPECT_NE(failed["load_error"].get<std::string>().find("broken.nrrd"), std::string::npos) << failed.dump();
  EXPECT_EQ(ctx.store().current()->id, first_id);  // the failed load left the old scan

  EXPECT_THROW(ctx.open("missing.nrrd"), Error);
  fs::remove_all(root);
}

// A label map through the file picker (ServerContext::open_labels): read onto the current scan,
// which keeps its voxels; refused without a scan or for a missing file; a non-integer map leaves
// a load_error naming it.
TEST(ServerOpen, OpensALabelMapForTheCurrentScan) {
  const fs::path root = test::temp_dir() / "open_labels_root";
  fs::create_directories(root);
  write_nrrd(root / "box.nrrd", make_box({16, 12, 10}, {4, 3, 2}, {9, 8, 6}));
  Volume labels = make_box({16, 12, 10}, {4, 3, 2}, {9, 8, 6});
  write_nrrd(root / "labels.nrrd", labels);
  write_nrrd(root / "ramp.nrrd", make_ramp({16, 12, 10}, 0.25, {0.5, 0, 0}));  // not integer labels

  ServerOptions options;
  options.root = root;
  ServerContext ctx(options);
  EXPECT_THROW(ctx.open_labels("labels.nrrd"), Error);  // no scan yet
  ctx.open("box.nrrd");
  wait_loaded(ctx);
  const int scan_id = ctx.store().current()->id;

  ctx.open_labels("labels.nrrd");
  const nlohmann::json done = wait_loaded(ctx);
  EXPECT_TRUE(done["load_error"].is_null()) << done.dump();
  const auto scan = ctx.store().current();
  ASSERT_NE(scan->labels, nullptr);
  EXPECT_GT(scan->id, scan_id);  // frames tell the page the scan changed
  EXPECT_EQ(scan->name, "box.nrrd");
  EXPECT_EQ(scan->labels->present, std::vector<int>{1});
  EXPECT_EQ(scan->labels->on_scan_grid.value_at(5, 4, 3), 1);
  EXPECT_EQ(scan->labels->on_scan_grid.value_at(0, 0, 0), 0);

  ctx.open_labels("ramp.nrrd");
  const nlohmann::json failed = wait_loaded(ctx);
  ASSERT_TRUE(failed["load_error"].is_string()) << failed.dump();
  EXPECT_NE(failed["load_error"].get<std::string>().find("ramp.nrrd"), std::string::npos) << failed.dump();
  EXPECT_NE(ctx.store().current()->labels, nullptr);  // the good map stays

  EXPECT_THROW(ctx.open_labels("missing.nrrd"), Error);
  EXPECT_THROW(ctx.open_labels("../outside.nrrd"), Error);
  fs::remove_all(root);
}
