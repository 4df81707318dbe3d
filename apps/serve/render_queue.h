#pragma once
// One render worker with a latest-wins slot per client. A client has at most one request
// waiting: a newer one replaces it, and also sets the cancel flag of that client's render in
// flight, so a flood of camera events costs one render at a time and constant memory. Clients
// are served round-robin, so four viewers share the worker fairly.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

namespace dasray::serve {

using ClientId = std::uint64_t;

class RenderQueue {
 public:
  // Runs one task on the worker thread; it must return soon after `cancel` reads true.
  using Task = std::function<void(const std::atomic<bool>& cancel)>;

  // `prefault_bytes`: heap the worker faults in before its first task (frame_memory.h).
  explicit RenderQueue(std::size_t prefault_bytes = 0);
  ~RenderQueue();  // stop()
  RenderQueue(const RenderQueue&) = delete;
  RenderQueue& operator=(const RenderQueue&) = delete;

  // Queues `task` for `client`, dropping the client's waiting task and cancelling its
  // running one. Ignored after stop().
  void submit(ClientId client, Task task);
  // Drops the client's waiting task and cancels its running one (it disconnected).
  void forget(ClientId client);
  // Cancels the running task, drops the waiting ones and joins the worker.
  void stop();

  std::size_t waiting() const;
  std::uint64_t replaced() const { return replaced_.load(); }  // tasks dropped unrun by a newer one

 private:
  void work();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<ClientId, Task> waiting_;
  ClientId running_client_ = 0;
  bool running_ = false, stopping_ = false;
  ClientId last_served_ = 0;
  std::atomic<bool> cancel_running_{false};
  std::atomic<std::uint64_t> replaced_{0};
  std::thread worker_;
};

}  // namespace dasray::serve
