#include "server_context.h"

#include <chrono>
#include <cstdio>
#include <random>

#include "dasray/error.h"
#include "dasray/io.h"
#include "dasray/orientation.h"
#include "path_safety.h"

namespace dasray::serve {

bool needs_token(const std::string& host) { return !(host == "127.0.0.1" || host == "::1" || host == "localhost"); }

std::string random_token() {
  std::random_device rd;
  std::string token;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) token.push_back(hex[rd() & 15]);
  return token;
}

ServerContext::~ServerContext() {
  if (loader_.joinable()) loader_.join();
}

void ServerContext::open(const std::string& relative) {
  if (!options_.root) throw Error(ErrorKind::argument, "no --root was given: the file picker is off");
  const std::filesystem::path path = resolve_under_root(*options_.root, relative);
  if (!std::filesystem::exists(path)) throw Error(ErrorKind::argument, "'" + relative + "' does not exist");
  start_loading(relative, [path, relative](int id) {
    const auto start = std::chrono::steady_clock::now();
    Volume v = read_volume(path);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return prepare_scan(std::move(v), relative, id, ms);
  });
}

void ServerContext::open_labels(const std::string& relative) {
  if (!options_.root) throw Error(ErrorKind::argument, "no --root was given: the file picker is off");
  const std::filesystem::path path = resolve_under_root(*options_.root, relative);
  if (!std::filesystem::exists(path)) throw Error(ErrorKind::argument, "'" + relative + "' does not exist");
  const auto scan = store_.current();
  if (!scan) throw Error(ErrorKind::argument, "no scan to add labels to: open a scan first");
  start_loading(relative + " (labels)", [scan, path](int id) {
    ScanExtras extras;
    extras.labels = load_scan_labels(path, {}, scan->volume);
    return prepare_scan(scan->volume, scan->name, id, scan->load_ms, extras);
  });
}

void ServerContext::reorient(const OrientRequest& request) {
  const auto scan = store_.current();
  if (!scan) throw Error(ErrorKind::argument, "no scan to orient");
  start_loading(scan->name + " (reoriented)", [scan, request](int id) {
    Volume v = scan->volume;
    if (!request.code.empty()) set_orientation(v, request.code);
    for (const std::string& f : request.flips) flip_axis(v, parse_axis(f));
    ScanExtras extras;
    if (scan->labels) extras.labels = carry_labels(*scan->labels, v);
    return prepare_scan(std::move(v), scan->name, id, 0, extras);
  });
}

void ServerContext::start_loading(const std::string& what,
                                  std::function<std::shared_ptr<const LoadedScan>(int id)> load) {
  std::lock_guard lock(load_mutex_);
  if (!loading_.empty()) throw Error(ErrorKind::argument, "still loading '" + loading_ + "'");
  if (loader_.joinable()) loader_.join();  // finished: it cleared loading_
  loading_ = what;
  load_error_.clear();
  const int id = store_.next_id();
  loader_ = std::thread([this, what, id, load = std::move(load)] {
    std::string error;
    try {
      store_.set(load(id));
    } catch (const std::exception& e) {
      error = e.what();
      std::fprintf(stderr, "dasray serve: cannot open %s: %s\n", what.c_str(), e.what());
    }
    std::lock_guard lock(load_mutex_);
    loading_.clear();
    load_error_ = error;
  });
}

nlohmann::json ServerContext::load_state() const {
  std::lock_guard lock(load_mutex_);
  return {{"loading", loading_.empty() ? nlohmann::json(nullptr) : nlohmann::json(loading_)},
          {"load_error", load_error_.empty() ? nlohmann::json(nullptr) : nlohmann::json(load_error_)}};
}

}  // namespace dasray::serve
