#pragma once
// What every connection shares: the options, the scan being viewed, the render worker and
// the loader of the scan the file picker asks for.
#include <atomic>
#include <functional>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dasray/frame_memory.h"
#include "protocol.h"
#include "render_queue.h"
#include "scan_store.h"

namespace dasray::serve {

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;
  std::optional<std::filesystem::path> root;  // the file picker's folder
  std::string token;                          // empty: no token required (loopback bind)
  std::vector<std::string> allowed_hosts;     // --allow-host: more names the Host header may carry
  ViewRequest view_defaults;                  // what a view message leaves out (--mode, --d1, ...)
};

// Loopback addresses that need no token: the default 127.0.0.1 and ::1 (and "localhost").
// Any other bind, 127.0.0.2 included, must present the token.
bool needs_token(const std::string& host);
// 32 hex digits from std::random_device.
std::string random_token();

class ServerContext {
 public:
  explicit ServerContext(ServerOptions options) : options_(std::move(options)) {}
  ~ServerContext();  // joins the loader

  const ServerOptions& options() const { return options_; }
  ScanStore& store() { return store_; }
  RenderQueue& queue() { return queue_; }
  // The slice panes' worker: a slice never waits behind a 3D render (a scroll stays fast).
  RenderQueue& slice_queue() { return slice_queue_; }
  ClientId next_client() { return ++last_client_; }

  // Starts loading `relative` (under --root) on the loader thread; throws Error(argument) when
  // there is no --root, the path is refused, or a load is already running.
  void open(const std::string& relative);
  // Starts reading `relative` (under --root) as the current scan's label map, as --labels does
  // (the default palette); the scan is prepared again with it (as reorient does).
  // Throws as open() does, or when no scan is loaded.
  void open_labels(const std::string& relative);
  // Re-prepares the current scan with its direction set to `code` (empty: kept) and then the
  // index axes `flips` reversed, on the loader thread (its labels carried onto the new grid);
  // throws Error(argument) when no scan is loaded or a load is already running.
  void reorient(const OrientRequest& request);
  // {"loading": path or null, "load_error": message or null}
  nlohmann::json load_state() const;
  void stop() {
    queue_.stop();
    slice_queue_.stop();
  }

 private:
  ServerOptions options_;
  ScanStore store_;
  RenderQueue queue_{kStillFramePrefaultBytes}, slice_queue_;
  std::atomic<ClientId> last_client_{0};
  mutable std::mutex load_mutex_;
  std::string loading_, load_error_;
  std::thread loader_;
  // Runs `load` (which returns the scan to show) on the loader thread, named `what` meanwhile.
  void start_loading(const std::string& what, std::function<std::shared_ptr<const LoadedScan>(int id)> load);
};

}  // namespace dasray::serve
