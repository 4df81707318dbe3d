// The render queue and HTTP routing without the network: latest wins, a newer request cancels
// the one in flight, memory stays bounded under a flood; the token and file picker refusals.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "http_routes.h"
#include "render_queue.h"
#include "server_context.h"
#include "test_support.h"

using namespace dasray::serve;
using namespace std::chrono_literals;

TEST(RenderQueue, ANewerRequestCancelsTheOneInFlightAndReplacesTheWaitingOne) {
  RenderQueue queue;
  std::atomic<bool> started{false}, saw_cancel{false};
  std::atomic<int> last_run{-1}, runs{0};
  queue.submit(1, [&](const std::atomic<bool>& cancel) {
    started = true;
    while (!cancel.load()) std::this_thread::sleep_for(1ms);  // a render that only stops when cancelled
    saw_cancel = true;
    ++runs;
  });
  while (!started) std::this_thread::sleep_for(1ms);
  // A flood of 1000 newer requests: one waits at a time, and the last one is the one run.
  // The worker may pick up one flood request while the flood is still arriving (the cancelled
  // render ends at once); that one holds the worker until the flood is over, so at most one
  // request besides the last can run.
  std::atomic<bool> flood_done{false};
  for (int i = 0; i < 1000; ++i) {
    queue.submit(1, [&, i](const std::atomic<bool>&) {
      while (i != 999 && !flood_done) std::this_thread::sleep_for(1ms);
      last_run = i;
      ++runs;
    });
    EXPECT_LE(queue.waiting(), 1u);
  }
  flood_done = true;
  for (int t = 0; t < 5000 && last_run != 999; ++t) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(saw_cancel);
  EXPECT_EQ(last_run, 999);
  EXPECT_GE(runs, 2);
  EXPECT_LE(runs, 3);
  EXPECT_GE(queue.replaced(), 998u);
}

TEST(RenderQueue, ServesClientsRoundRobinAndForgetsDisconnectedOnes) {
  RenderQueue queue;
  std::mutex m;
  std::vector<ClientId> order;
  std::atomic<bool> release{false};
  queue.submit(9, [&](const std::atomic<bool>&) {
    while (!release) std::this_thread::sleep_for(1ms);
  });
  std::this_thread::sleep_for(20ms);
  for (ClientId c : {1, 2, 3, 4})
    queue.submit(c, [&, c](const std::atomic<bool>&) {
      std::lock_guard lock(m);
      order.push_back(c);
    });
  queue.forget(3);
  EXPECT_EQ(queue.waiting(), 3u);
  release = true;
  for (int t = 0; t < 5000 && queue.waiting() > 0; ++t) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(20ms);
  std::lock_guard lock(m);
  EXPECT_EQ(order, (std::vector<ClientId>{1, 2, 4}));
}

TEST(RenderQueue, StopCancelsTheRunningTask) {
  RenderQueue queue;
  std::atomic<bool> started{false};
  queue.submit(1, [&](const std::atomic<bool>& cancel) {
    started = true;
    while (!cancel.load()) std::this_thread::sleep_for(1ms);
  });
  while (!started) std::this_thread::sleep_for(1ms);
  queue.stop();  // returns only once the task saw the flag
  queue.submit(1, [](const std::atomic<bool>&) { FAIL() << "ran after stop"; });
}

TEST(Routes, TokenIsRequiredOffLoopbackAndCheckedExactly) {
  EXPECT_FALSE(needs_token("127.0.0.1"));
  EXPECT_FALSE(needs_token("::1"));
  EXPECT_TRUE(needs_token("127.0.0.2"));
  EXPECT_TRUE(needs_token("0.0.0.0"));
  const std::string token = random_token();
  EXPECT_EQ(token.size(), 32u);
  EXPECT_NE(token, random_token());
  ServerOptions options;
  options.token = token;
  ServerContext ctx(options);
  EXPECT_EQ(route("GET", parse_target("/"), ctx).status, 403);
  EXPECT_EQ(route("GET", parse_target("/api/info?token=" + token.substr(1)), ctx).status, 403);
  EXPECT_EQ(route("GET", parse_target("/api/info?token=" + token + "x"), ctx).status, 403);
  EXPECT_EQ(route("GET", parse_target("/api/info?token=" + token), ctx).status, 200);
  EXPECT_EQ(route("GET", parse_target("/?token=" + token), ctx).status, 200);
  EXPECT_EQ(route("GET", parse_target("/nothing?token=" + token), ctx).status, 404);
  // The page's own code loads without it (its module imports cannot carry the token), the page
  // and the API do not.
  EXPECT_EQ(route("GET", parse_target("/app.js"), ctx).status, 200);
  EXPECT_EQ(route("GET", parse_target("/view_state.js"), ctx).status, 200);
  EXPECT_EQ(route("GET", parse_target("/style.css"), ctx).status, 200);
  EXPECT_EQ(route("GET", parse_target("/index.html"), ctx).status, 403);
  EXPECT_EQ(route("GET", parse_target("/api/scans"), ctx).status, 403);
}

TEST(Routes, FilePickerRefusesTraversalWithAClearMessage) {
  const auto base = dasray::test::temp_dir();
  std::filesystem::create_directories(base / "root");
  std::ofstream(base / "root" / "a.nrrd") << "x";
  std::ofstream(base / "secret.nii") << "x";
  ServerOptions options;
  options.root = base / "root";
  ServerContext ctx(options);
  const Reply listing = route("GET", parse_target("/api/scans"), ctx);
  EXPECT_EQ(listing.status, 200);
  EXPECT_NE(listing.body.find("a.nrrd"), std::string::npos);
  EXPECT_EQ(listing.body.find("secret"), std::string::npos);
  for (const char* bad : {"/api/open?path=..%2Fsecret.nii", "/api/open?path=%2Fetc%2Fpasswd", "/api/open?path=../secret.nii"}) {
    const Reply r = route("GET", parse_target(bad), ctx);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_NE(r.body.find("refused"), std::string::npos) << r.body;
  }
  EXPECT_EQ(route("GET", parse_target("/api/open?path=missing.nii"), ctx).status, 400);
  EXPECT_EQ(route("GET", parse_target("/api/open"), ctx).status, 400);
  // A label map goes through the same guard; with no scan loaded it is refused, and "as" must
  // name scan or labels.
  for (const char* bad : {"/api/open?path=..%2Fsecret.nii&as=labels", "/api/open?path=../secret.nii&as=labels"}) {
    const Reply r = route("GET", parse_target(bad), ctx);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_NE(r.body.find("refused"), std::string::npos) << r.body;
  }
  const Reply no_scan = route("GET", parse_target("/api/open?path=a.nrrd&as=labels"), ctx);
  EXPECT_EQ(no_scan.status, 400);
  EXPECT_NE(no_scan.body.find("no scan"), std::string::npos) << no_scan.body;
  const Reply bad_as = route("GET", parse_target("/api/open?path=a.nrrd&as=mask"), ctx);
  EXPECT_EQ(bad_as.status, 400);
  EXPECT_NE(bad_as.body.find("'as'"), std::string::npos) << bad_as.body;
}

TEST(Routes, ParseTargetDecodesThePathAndQuery) {
  const Target t = parse_target("/a%20b?x=1&path=c%2Fd+e&flag&bad=%zz");
  EXPECT_EQ(t.path, "/a b");
  EXPECT_EQ(t.query.at("x"), "1");
  EXPECT_EQ(t.query.at("path"), "c/d e");
  EXPECT_EQ(t.query.at("flag"), "");
  EXPECT_EQ(t.query.at("bad"), "%zz");
}
